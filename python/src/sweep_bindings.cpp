// SPDX-License-Identifier: MIT
// earshot._earshot.sweep: the safety sweeps of earshot-sweep (sweep::runSweep over random fields,
// sweep::runSites over random sites), returning the JSON text their --json writes.
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "bindings.hpp"
#include "sim/controllers.hpp"
#include "sites.hpp"
#include "sweep.hpp"

namespace earshot_py {
namespace {

std::vector<int> controllersOf(const std::string& list) {
    std::vector<int> out;
    std::string error;
    if (!sim::parseControllers(list, out, error)) raiseValue("controllers: " + error);
    return out;
}

std::string fields(long trials, std::uint64_t seed, const std::string& controllers, int maxObstacles,
                   const std::string& risk, int jobs, const std::vector<std::uint64_t>& replay) {
    sweep::SweepOptions o;
    if (trials < 1 || trials > 100000000L) raiseValue("trials must be in 1..100000000");
    if (jobs < 0 || jobs > 64) raiseValue("jobs must be in 0..64");
    if (maxObstacles < 1 || maxObstacles > 64) raiseValue("max_obstacles must be in 1..64");
    if (risk != "switching" && risk != "off" && risk != "on") {
        raiseValue("risk must be switching, off or on, got '" + risk + "'");
    }
    o.trials = trials;
    o.seed = seed;
    o.jobs = jobs;
    o.controllers = controllersOf(controllers);
    o.field.maxObstacles = maxObstacles;
    o.field.risk = risk == "off"  ? sweep::FieldOptions::Risk::Off
                   : risk == "on" ? sweep::FieldOptions::Risk::On
                                  : sweep::FieldOptions::Risk::Switching;
    o.replaySeeds = replay;
    if (!replay.empty()) o.trials = static_cast<long>(replay.size());
    std::vector<sweep::ControllerTotals> totals;
    {
        const py::gil_scoped_release release;
        totals = sweep::runSweep(o);
    }
    return sweep::totalsJson(o, totals);
}

std::string sites(long count, std::uint64_t seed, const std::string& controllers, const std::string& risk,
                  int maxInteriorWalls, double cellM, double clearanceM, int worst, int jobs,
                  const std::vector<std::uint64_t>& replay) {
    sweep::SitesOptions o;
    if (count < 1 || count > 100000000L) raiseValue("sites must be in 1..100000000");
    if (jobs < 0 || jobs > 64) raiseValue("jobs must be in 0..64");
    if (maxInteriorWalls < 0 || maxInteriorWalls > 2) raiseValue("max_interior_walls must be in 0..2");
    if (!(cellM >= 0.005 && cellM <= 0.5)) raiseValue("cell_m must be in 0.005..0.5");
    if (!(clearanceM >= 0.0 && clearanceM <= 1.0)) raiseValue("clearance_m must be in 0..1");
    if (worst < 0 || worst > 1000) raiseValue("worst must be in 0..1000");
    if (risk != "mixed" && risk != "switching" && risk != "off" && risk != "on") {
        raiseValue("risk must be mixed, off, on or switching, got '" + risk + "'");
    }
    o.sites = count;
    o.seed = seed;
    o.jobs = jobs;
    o.controllers = controllersOf(controllers);
    o.site.risk = risk == "off"         ? sweep::SiteOptions::Risk::Off
                  : risk == "on"        ? sweep::SiteOptions::Risk::On
                  : risk == "switching" ? sweep::SiteOptions::Risk::Switching
                                        : sweep::SiteOptions::Risk::Mixed;
    o.site.maxInteriorWalls = maxInteriorWalls;
    o.site.cellM = cellM;
    o.site.clearanceM = clearanceM;
    o.worstFailures = worst;
    o.progress = false;
    o.replaySeeds = replay;
    if (!replay.empty()) o.sites = static_cast<long>(replay.size());
    sweep::SitesReport report;
    {
        const py::gil_scoped_release release;
        report = sweep::runSites(o);
    }
    return sweep::sitesJson(o, report);
}

}  // namespace

void bindSweep(py::module_& m) {
    py::module_ sub = m.def_submodule("sweep", "The safety sweeps (earshot-sweep)");
    sub.def("fields", &fields, py::arg("trials"), py::arg("seed"), py::arg("controllers"), py::arg("max_obstacles"),
            py::arg("risk"), py::arg("jobs"), py::arg("replay"), "earshot-sweep's totals as its JSON text");
    sub.def("sites", &sites, py::arg("sites"), py::arg("seed"), py::arg("controllers"), py::arg("risk"),
            py::arg("max_interior_walls"), py::arg("cell_m"), py::arg("clearance_m"), py::arg("worst"), py::arg("jobs"),
            py::arg("replay"), "earshot-sweep sites' report as its JSON text");
}

}  // namespace earshot_py
