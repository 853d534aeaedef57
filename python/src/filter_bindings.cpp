// SPDX-License-Identifier: MIT
// earshot.FilterParams, earshot.SafetyFilter and its StepInfo: safety::SafetyFilter::step (and,
// optionally, the product's DeadlockResolver choosing the steering target, as the filter stage
// of the control loop does), called on arrays read in place.
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <string>

#include "bindings.hpp"
#include "earshot/safety/deadlock_resolver.hpp"
#include "earshot/safety/safety_filter.hpp"

namespace earshot_py {
namespace {

namespace safety = earshot::safety;
using earshot::Vec2f;

const char* modeName(safety::BarrierMode m) {
    switch (m) {
        case safety::BarrierMode::Nominal: return "nominal";
        case safety::BarrierMode::Circular: return "circular";
        case safety::BarrierMode::Elliptical: return "elliptical";
    }
    return "unknown";
}

safety::BarrierMode modeOf(const std::string& name) {
    if (name == "nominal") return safety::BarrierMode::Nominal;
    if (name == "circular") return safety::BarrierMode::Circular;
    if (name == "elliptical") return safety::BarrierMode::Elliptical;
    raiseValue("mode must be nominal, circular or elliptical, got '" + name + "'");
}

const char* statusName(safety::FilterStatus s) {
    switch (s) {
        case safety::FilterStatus::Ok: return "ok";
        case safety::FilterStatus::Infeasible: return "infeasible";
        case safety::FilterStatus::InvalidInput: return "invalid_input";
    }
    return "unknown";
}

const char* relaxationName(safety::Relaxation r) {
    switch (r) {
        case safety::Relaxation::None: return "none";
        case safety::Relaxation::InflationScaled: return "inflation_scaled";
        case safety::Relaxation::RowsDropped: return "rows_dropped";
        case safety::Relaxation::PhysicalFallback: return "physical_fallback";
        case safety::Relaxation::PhysicalCircles: return "physical_circles";
    }
    return "unknown";
}

}  // namespace

const char* qpStatusName(earshot::qp::Status s);

namespace {

/// What one step reported: a copy of the filter's outputs (arrays are made when asked for).
struct StepInfo {
    safety::FilterOutputs out;
    bool fallbackEngaged = false;
    bool escaping = false;
    bool steerOverride = false;
    Vec2f steerTarget = Vec2f::Zero();
};

using BarrierList = earshot::Vector<safety::BarrierReport, safety::kMaxObstacles>;
using WallList = earshot::Vector<safety::BarrierReport, safety::kMaxWalls>;

template <class List, class Get>
py::array_t<double> column(const List& list, Get get) {
    py::array_t<double> a(list.size());
    double* p = a.mutable_data();
    for (int i = 0; i < list.size(); ++i) p[i] = static_cast<double>(get(list[i]));
    return a;
}

template <class List, class Get>
py::array_t<double> pairs(const List& list, Get get) {
    py::array_t<double> a({list.size(), 2});
    double* p = a.mutable_data();
    for (int i = 0; i < list.size(); ++i) {
        const Vec2f v = get(list[i]);
        p[2 * i] = static_cast<double>(v.x());
        p[2 * i + 1] = static_cast<double>(v.y());
    }
    return a;
}

/// The barrier reports of a list as a dict of arrays (one entry per obstacle or wall).
template <class List>
py::dict reports(const List& list) {
    using R = safety::BarrierReport;
    py::dict d;
    d["h1"] = column(list, [](const R& r) { return r.h1; });
    d["h2"] = column(list, [](const R& r) { return r.h2; });
    d["lg_h2"] = pairs(list, [](const R& r) { return r.lgH2; });
    d["rhs"] = column(list, [](const R& r) { return r.rhs; });
    d["semi_major_m"] = column(list, [](const R& r) { return r.semiMajorM; });
    d["semi_minor_m"] = column(list, [](const R& r) { return r.semiMinorM; });
    d["phi_rad"] = column(list, [](const R& r) { return r.phiRad; });
    d["grad_h1"] = pairs(list, [](const R& r) { return r.gradH1; });
    py::array_t<bool> dropped(list.size());
    for (int i = 0; i < list.size(); ++i) dropped.mutable_data()[i] = list[i].dropped;
    d["dropped"] = dropped;
    return d;
}

py::array_t<double> vec2(const Vec2f& v) {
    py::array_t<double> a(2);
    double* p = a.mutable_data();
    p[0] = static_cast<double>(v.x());
    p[1] = static_cast<double>(v.y());
    return a;
}

std::string text(py::handle v, const char* name) {
    if (!PyUnicode_Check(v.ptr())) raiseValue(std::string(name) + " must be a string");
    return v.cast<std::string>();
}

bool truth(py::handle v, const char* name) {
    const std::string type = Py_TYPE(v.ptr())->tp_name;
    if (PyBool_Check(v.ptr()) || PyLong_Check(v.ptr()) || type == "numpy.bool_") {
        const int t = PyObject_IsTrue(v.ptr());
        if (t >= 0) return t == 1;
        PyErr_Clear();
    }
    raiseValue(std::string(name) + " must be True or False");
}

/// The Python-side filter: the product's filter and resolver, the World it is given each step
/// (rewritten in place) and the last outputs (the resolver reads them).
class Filter {
public:
    Filter(const safety::FilterParams& params, std::uint32_t periodUs, bool resolve, float reachM)
        : params_(params),
          period_(periodUs),
          resolve_(resolve),
          reachM_(reachM),
          filter_(std::make_unique<safety::SafetyFilter>(params, period_)),
          resolver_(safety::DeadlockParams{}, period_) {
        safety::resetOutputs(outputs_, period_.seconds());
    }

    py::tuple step(py::handle state, py::handle target, py::handle obstacles, py::handle walls, py::handle z,
                   py::handle riskRate, py::handle steerTarget, py::handle stopAtGoalArg) {
        const bool stopAtGoal = truth(stopAtGoalArg, "stop_at_goal");
        const FloatMatrix s(state, "state", 4);
        const FloatMatrix g(target, "target", 2);
        const FloatMatrix obs(obstacles, "obstacles", 3, 4, safety::kMaxObstacles);
        const FloatMatrix wl(walls, "walls", 4, 5, safety::kMaxWalls);
        safety::FilterInputs& in = inputs_;
        in.state = earshot::UnicycleState{s.at(0), s.at(1), s.at(2), s.at(3)};
        in.goal = Vec2f(g.at(0), g.at(1));
        in.risk = finiteFloat(z, "z");
        in.riskRate = riskRate.is_none() ? 0.0f : finiteFloat(riskRate, "risk_rate");
        in.stopAtGoal = stopAtGoal;
        in.steerOverride = false;
        if (!steerTarget.is_none()) {
            const FloatMatrix st(steerTarget, "steer_target", 2);
            in.steerOverride = true;
            in.steerTarget = Vec2f(st.at(0), st.at(1));
        }
        world_.obstacles.resize(obs.rows());
        for (int i = 0; i < obs.rows(); ++i) {
            safety::Obstacle& o = world_.obstacles[i];
            o.center = Vec2f(obs.at(i, 0), obs.at(i, 1));
            o.radiusM = obs.at(i, 2);
            o.dBaseM = obs.cols() > 3 ? obs.at(i, 3) : 0.0f;
        }
        world_.walls.resize(wl.rows());
        for (int i = 0; i < wl.rows(); ++i) {
            safety::Wall& w = world_.walls[i];
            w.a = Vec2f(wl.at(i, 0), wl.at(i, 1));
            w.b = Vec2f(wl.at(i, 2), wl.at(i, 3));
            w.clearanceM = wl.cols() > 4 ? wl.at(i, 4) : safety::Wall{}.clearanceM;
        }
        if (resolve_ && !in.steerOverride) {
            // As the control loop's filter stage: last step's reports pick the escape.
            in.steerTarget = resolver_.update(world_, in, outputs_, reachM_);
            in.steerOverride = resolver_.escaping();
            in.stopAtGoal = stopAtGoal && !in.steerOverride;
        }
        filter_->step(world_, in, outputs_);
        // An info object nobody else holds any more is filled again instead of made anew (a step
        // costs about a microsecond; making it was a fifth of that). Two are kept, since in
        // `u, info = f.step(...)` the previous one is still held while the next step runs. An
        // object still referenced elsewhere is never touched; its fields are not writable.
        py::object& infoObject = free(infos_);
        if (!infoObject) infoObject = py::cast(std::make_unique<StepInfo>());
        StepInfo& info = infoObject.cast<StepInfo&>();
        info.out = outputs_;
        info.fallbackEngaged = filter_->fallbackEngaged();
        info.escaping = resolve_ && resolver_.escaping();
        info.steerOverride = in.steerOverride;
        info.steerTarget = in.steerTarget;
        // u is a new array each step: a caller may resize, retype or freeze the one it was given.
        py::array_t<double> uObject(2);
        double* u = uObject.mutable_data();
        u[0] = static_cast<double>(outputs_.u.x());
        u[1] = static_cast<double>(outputs_.u.y());
        return py::make_tuple(std::move(uObject), infoObject);
    }

    void reset() {
        filter_ = std::make_unique<safety::SafetyFilter>(params_, period_);
        resolver_.reset();
        safety::resetOutputs(outputs_, period_.seconds());
    }

    [[nodiscard]] const safety::FilterParams& params() const { return params_; }
    [[nodiscard]] const safety::SafetyFilter& filter() const { return *filter_; }
    [[nodiscard]] std::uint32_t periodUs() const { return period_.us(); }
    [[nodiscard]] bool resolving() const { return resolve_; }
    [[nodiscard]] std::uint32_t escapes() const { return resolver_.escapes(); }

private:
    safety::FilterParams params_;
    earshot::ControlPeriod period_;
    bool resolve_;
    float reachM_;
    std::unique_ptr<safety::SafetyFilter> filter_;
    safety::DeadlockResolver resolver_;
    safety::World world_;
    safety::FilterInputs inputs_{};
    safety::FilterOutputs outputs_;
    py::object infos_[2];

    /// A slot whose object only this filter holds (or an empty slot); else the first slot,
    /// emptied (its object stays with whoever holds it).
    static py::object& free(py::object (&slots)[2]) {
        for (py::object& o : slots) {
            if (!o || Py_REFCNT(o.ptr()) == 1) return o;
        }
        slots[0] = py::object();
        return slots[0];
    }
};

template <class Getter, class Setter>
void floatParam(py::class_<safety::FilterParams>& c, const char* name, Getter get, Setter set, const char* doc) {
    c.def_property(
        name, [get](const safety::FilterParams& p) { return static_cast<double>(get(p)); },
        [set, name](safety::FilterParams& p, py::handle v) { set(p, finiteFloat(v, name)); }, doc);
}

}  // namespace

void bindFilter(py::module_& m) {
    using P = safety::FilterParams;
    py::class_<P> paramsClass(
        m, "FilterParams", "The safety filter's parameters (safety::FilterParams); keyword arguments set any of them.");
    paramsClass.def(py::init([](const py::kwargs& kwargs) {
                        auto p = std::make_unique<P>();
                        py::object self = py::cast(p.get(), py::return_value_policy::reference);
                        for (const auto& item : kwargs) {
                            const std::string key = py::str(item.first);
                            // Only the properties defined below (a data descriptor of the class
                            // itself), never other attributes of the type such as `mro`.
                            PyObject* own = reinterpret_cast<PyTypeObject*>(py::type::of(self).ptr())->tp_dict;
                            const auto attr =
                                py::reinterpret_borrow<py::object>(PyDict_GetItemString(own, key.c_str()));
                            if (!attr || !PyObject_TypeCheck(attr.ptr(), &PyProperty_Type)) {
                                raiseValue("FilterParams: unknown parameter '" + key + "'");
                            }
                            py::setattr(self, key.c_str(), item.second);
                        }
                        return p;
                    }),
                    "FilterParams(**kwargs): the product defaults, with the given parameters set.");
    paramsClass.def_property(
        "mode", [](const P& p) { return std::string(modeName(p.mode)); },
        [](P& p, py::handle v) { p.mode = modeOf(text(v, "mode")); }, "'nominal', 'circular' or 'elliptical'");
    floatParam(
        paramsClass, "c1", [](const P& p) { return p.c1; }, [](P& p, float v) { p.c1 = v; }, "CBF gain c1");
    floatParam(
        paramsClass, "c2", [](const P& p) { return p.c2; }, [](P& p, float v) { p.c2 = v; }, "CBF gain c2");
    floatParam(
        paramsClass, "aspect", [](const P& p) { return p.aspect; }, [](P& p, float v) { p.aspect = v; },
        "ellipse major/minor ratio (>= 1)");
    floatParam(
        paramsClass, "k1", [](const P& p) { return p.nominal.k1; }, [](P& p, float v) { p.nominal.k1 = v; },
        "nominal speed gain [1/s]");
    floatParam(
        paramsClass, "k2", [](const P& p) { return p.nominal.k2; }, [](P& p, float v) { p.nominal.k2 = v; },
        "nominal heading gain [1/s]");
    floatParam(
        paramsClass, "v_des_mps", [](const P& p) { return p.nominal.vDesMps; },
        [](P& p, float v) { p.nominal.vDesMps = v; }, "desired forward speed [m/s]");
    floatParam(
        paramsClass, "a_max", [](const P& p) { return p.nominal.aMax; }, [](P& p, float v) { p.nominal.aMax = v; },
        "|a| bound [m/s^2]");
    floatParam(
        paramsClass, "omega_max", [](const P& p) { return p.nominal.omegaMax; },
        [](P& p, float v) { p.nominal.omegaMax = v; }, "|omega| bound [rad/s]");
    paramsClass.def_property(
        "law",
        [](const P& p) {
            return std::string(p.nominal.law == earshot::control::NominalLaw::Scheduled ? "scheduled" : "paper");
        },
        [](P& p, py::handle value) {
            const std::string v = text(value, "law");
            if (v != "paper" && v != "scheduled") raiseValue("law must be paper or scheduled, got '" + v + "'");
            p.nominal.law =
                v == "scheduled" ? earshot::control::NominalLaw::Scheduled : earshot::control::NominalLaw::Paper;
        },
        "nominal law: 'paper' or 'scheduled'");
    paramsClass.def_property(
        "qp_weight",
        [](const P& p) {
            return py::make_tuple(static_cast<double>(p.qpWeight.x()), static_cast<double>(p.qpWeight.y()));
        },
        [](P& p, py::handle v) {
            const FloatMatrix w(v, "qp_weight", 2);
            p.qpWeight = Vec2f(w.at(0), w.at(1));
        },
        "diag(W) of the QP cost, (w_a, w_omega)");
    floatParam(
        paramsClass, "feasibility", [](const P& p) { return p.tolerances.feasibility; },
        [](P& p, float v) { p.tolerances.feasibility = v; }, "QP feasibility tolerance");
    floatParam(
        paramsClass, "zero_norm", [](const P& p) { return p.tolerances.zeroNorm; },
        [](P& p, float v) { p.tolerances.zeroNorm = v; }, "QP zero-row tolerance");
    floatParam(
        paramsClass, "parallel", [](const P& p) { return p.tolerances.parallel; },
        [](P& p, float v) { p.tolerances.parallel = v; }, "QP parallel-row tolerance");
    paramsClass.def_property(
        "relax", [](const P& p) { return p.relax; }, [](P& p, py::handle v) { p.relax = truth(v, "relax"); },
        "the never-infeasible relaxation chain (beyond the paper)");
    floatParam(
        paramsClass, "recovery_speed_mps", [](const P& p) { return p.recoverySpeedMps; },
        [](P& p, float v) { p.recoverySpeedMps = v; }, "with relax: speed of the recovery from inside a barrier");
    floatParam(
        paramsClass, "goal_clearance_m", [](const P& p) { return p.goalClearanceM; },
        [](P& p, float v) { p.goalClearanceM = v; }, "ellipses end this far before the waypoint (0: the paper)");
    floatParam(
        paramsClass, "hold_margin_m", [](const P& p) { return p.holdMarginM; },
        [](P& p, float v) { p.holdMarginM = v; }, "fixed margin added to every obstacle (0: the paper)");
    floatParam(
        paramsClass, "major_cap_m", [](const P& p) { return p.majorCapM; }, [](P& p, float v) { p.majorCapM = v; },
        "major semi-axis at most this beyond the minor one (0: the paper)");
    paramsClass.def("__repr__", [](const P& p) {
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "FilterParams(mode='%s', c1=%g, c2=%g, aspect=%g, k1=%g, k2=%g, v_des_mps=%g, a_max=%g, "
                      "omega_max=%g, relax=%s)",
                      modeName(p.mode), static_cast<double>(p.c1), static_cast<double>(p.c2),
                      static_cast<double>(p.aspect), static_cast<double>(p.nominal.k1),
                      static_cast<double>(p.nominal.k2), static_cast<double>(p.nominal.vDesMps),
                      static_cast<double>(p.nominal.aMax), static_cast<double>(p.nominal.omegaMax),
                      p.relax ? "True" : "False");
        return std::string(buf);
    });

    py::class_<StepInfo>(m, "StepInfo", "What one SafetyFilter.step reported (a snapshot; arrays made on access).")
        .def_property_readonly(
            "status", [](const StepInfo& i) { return statusName(i.out.status); },
            "'ok', 'infeasible' or 'invalid_input'")
        .def_property_readonly(
            "qp_status", [](const StepInfo& i) { return qpStatusName(i.out.qpStatus); },
            "the QP's status: 'optimal', 'infeasible' or 'invalid_input'")
        .def_property_readonly(
            "relaxation", [](const StepInfo& i) { return relaxationName(i.out.relaxation); },
            "which level of the relaxation chain produced u")
        .def_property_readonly(
            "u", [](const StepInfo& i) { return vec2(i.out.u); }, "the command [a, omega]")
        .def_property_readonly(
            "u_nom", [](const StepInfo& i) { return vec2(i.out.uNom); }, "the nominal command")
        .def_property_readonly("inflation_scale",
                               [](const StepInfo& i) { return static_cast<double>(i.out.inflationScale); })
        .def_property_readonly(
            "recovering", [](const StepInfo& i) { return i.out.recovering; },
            "u_nom replaced by the recovery command (robot inside a barrier)")
        .def_property_readonly(
            "fallback_engaged", [](const StepInfo& i) { return i.fallbackEngaged; },
            "commanded by the paper modes' physical fallback")
        .def_property_readonly(
            "escaping", [](const StepInfo& i) { return i.escaping; },
            "the deadlock resolver is steering to an escape sub-goal")
        .def_property_readonly("steer_override", [](const StepInfo& i) { return i.steerOverride; })
        .def_property_readonly("steer_target", [](const StepInfo& i) { return vec2(i.steerTarget); })
        .def_property_readonly("v_command_mps",
                               [](const StepInfo& i) { return static_cast<double>(i.out.vCommandMps); })
        .def_property_readonly("dt_s", [](const StepInfo& i) { return static_cast<double>(i.out.dtS); })
        .def_property_readonly(
            "h1", [](const StepInfo& i) { return column(i.out.barriers, [](const auto& r) { return r.h1; }); },
            "h1 of every obstacle barrier")
        .def_property_readonly(
            "h2", [](const StepInfo& i) { return column(i.out.barriers, [](const auto& r) { return r.h2; }); },
            "h2 of every obstacle barrier")
        .def_property_readonly(
            "rows",
            [](const StepInfo& i) {
                return py::make_tuple(pairs(i.out.barriers, [](const auto& r) { return r.lgH2; }),
                                      column(i.out.barriers, [](const auto& r) { return r.rhs; }));
            },
            "the obstacle rows (lg_h2 (n, 2), rhs (n,)): lg_h2 . u >= rhs")
        .def_property_readonly(
            "obstacles", [](const StepInfo& i) { return reports(i.out.barriers); },
            "every obstacle barrier's report, as a dict of arrays")
        .def_property_readonly(
            "walls", [](const StepInfo& i) { return reports(i.out.walls); },
            "every wall barrier's report, as a dict of arrays")
        .def("__repr__", [](const StepInfo& i) {
            return std::string("StepInfo(status='") + statusName(i.out.status) + "', relaxation='" +
                   relaxationName(i.out.relaxation) + "', obstacles=" + std::to_string(i.out.barriers.size()) +
                   ", walls=" + std::to_string(i.out.walls.size()) + ")";
        });

    py::class_<Filter>(m, "SafetyFilter", "The product's SafetyFilter (safety::SafetyFilter::step), one tick per step.")
        .def(py::init([](py::object params, py::handle periodUs, py::handle resolve, py::handle reachM) {
                 safety::FilterParams p;
                 if (py::isinstance<P>(params)) {
                     p = params.cast<P>();
                 } else if (py::isinstance<py::dict>(params)) {
                     for (const auto& item : params.cast<py::dict>()) {
                         if (!PyUnicode_Check(item.first.ptr())) raiseValue("params: keys must be strings");
                     }
                     p = py::module_::import("earshot._earshot")
                             .attr("FilterParams")(**params.cast<py::dict>())
                             .cast<P>();
                 } else if (!params.is_none()) {
                     raiseValue("params must be a FilterParams, a dict or None");
                 }
                 const long long us = integerArg(periodUs, "period_us", 1000, 10000000);
                 const float reach = finiteFloat(reachM, "reach_m");
                 return std::make_unique<Filter>(p, static_cast<std::uint32_t>(us), truth(resolve, "resolve_deadlocks"),
                                                 reach);
             }),
             py::arg("params") = py::none(), py::kw_only(), py::arg("period_us") = 100000,
             py::arg("resolve_deadlocks") = false, py::arg("reach_m") = 0.25)
        .def("step", &Filter::step, py::arg("state"), py::arg("target"), py::arg("obstacles") = py::none(),
             py::arg("walls") = py::none(), py::arg("z") = 0.0, py::kw_only(), py::arg("risk_rate") = py::none(),
             py::arg("steer_target") = py::none(), py::arg("stop_at_goal") = false,
             "step(state, target, obstacles, walls, z) -> (u, info). state [x, y, v, theta], target [x, y], "
             "obstacles (n, 4) [x, y, radius, d_base] (or (n, 3)), walls (m, 5) [ax, ay, bx, by, clearance] (or "
             "(m, 4)), z the risk in [0, 1]. u is [a, omega] (float64 copies of the float32 command).")
        .def("reset", &Filter::reset, "a new filter with the same parameters (counters, latch and resolver cleared)")
        .def_property_readonly("params", [](const Filter& f) { return f.params(); })
        .def_property_readonly("period_us", &Filter::periodUs)
        .def_property_readonly("dt_s",
                               [](const Filter& f) { return static_cast<double>(f.filter().period().seconds()); })
        .def_property_readonly("resolve_deadlocks", &Filter::resolving)
        .def_property_readonly("escapes", &Filter::escapes, "escapes the deadlock resolver has started")
        .def_property_readonly("fallback_engaged", [](const Filter& f) { return f.filter().fallbackEngaged(); })
        .def_property_readonly("faults", [](const Filter& f) {
            const safety::FilterFaults& x = f.filter().faults();
            py::dict d;
            d["invalid_input"] = x.invalidInput;
            d["infeasible"] = x.infeasible;
            d["dropped_rows"] = x.droppedRows;
            d["inflation_scaled"] = x.inflationScaled;
            d["recovering"] = x.recovering;
            d["physical_fallback"] = x.physicalFallback;
            return d;
        });
    m.attr("MAX_OBSTACLES") = safety::kMaxObstacles;
    m.attr("MAX_WALLS") = safety::kMaxWalls;
}

}  // namespace earshot_py
