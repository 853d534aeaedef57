// SPDX-License-Identifier: MIT
// Same seed, same result, bit for bit: serial vs parallel, repeated runs, and shards merged.
#include <doctest/doctest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sil_support.hpp"
#include "sim/commands.hpp"

namespace {

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

int call(int (*command)(int, char**), std::vector<std::string> args) {
    std::vector<char*> argv;
    for (auto& a : args) {
        argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    return command(static_cast<int>(args.size()), argv.data());
}

std::string tempDir(const char* tag) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("earshot-sil-" + std::string(tag) + "-" +
                      std::to_string(std::hash<std::string>{}(tag) ^ static_cast<std::size_t>(::getpid())));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir.string();
}

}  // namespace

TEST_CASE("serial and parallel runs give identical JSON, and so does a repeat") {
    const sim::Scenario s = siltest::load("paper-s2.toml");
    const std::string serial = sim::toJson(siltest::study(s, 24, 99, 1));
    const std::string parallel = sim::toJson(siltest::study(s, 24, 99, 2));
    const std::string again = sim::toJson(siltest::study(s, 24, 99, 3));
    CHECK(serial == parallel);
    CHECK(serial == again);
    const std::string other = sim::toJson(siltest::study(s, 24, 100, 2));
    CHECK(serial != other);  // the seed matters
}

TEST_CASE("JSON round-trips every per-trial value exactly") {
    const sim::StudyResult r = siltest::study(siltest::load("paper-s1.toml"), 10, 5);
    const std::string text = sim::toJson(r);
    sim::StudyResult back;
    std::string error;
    REQUIRE(sim::fromJson(text, back, error));
    CHECK(sim::toJson(back) == text);
    CHECK(sim::markdownTables(back) == sim::markdownTables(r));
}

TEST_CASE("earshot-sim run --shard K/N then merge equals the single run, byte for byte") {
    const std::string dir = tempDir("shard");
    const std::string scenario = siltest::scenarioPath("paper-s2.toml");
    REQUIRE(call(sim::runCommand, {"run", scenario, "--trials", "17", "--seed", "3", "--detector", "paper", "--json",
                                   dir + "/single.json"}) == 0);
    for (int k = 1; k <= 3; ++k) {
        REQUIRE(call(sim::runCommand, {"run", scenario, "--trials", "17", "--seed", "3", "--detector", "paper",
                                       "--shard", std::to_string(k) + "/3", "--jobs", "1", "--json",
                                       dir + "/shard" + std::to_string(k) + ".json"}) == 0);
    }
    REQUIRE(call(sim::mergeCommand, {"merge", dir + "/shard3.json", dir + "/shard1.json", dir + "/shard2.json",
                                     "--json", dir + "/merged.json"}) == 0);
    const std::string single = slurp(dir + "/single.json");
    CHECK(!single.empty());
    CHECK(slurp(dir + "/merged.json") == single);
    // Incomplete or duplicated shard sets are refused.
    CHECK(call(sim::mergeCommand, {"merge", dir + "/shard1.json", dir + "/shard2.json"}) == 2);
    CHECK(call(sim::mergeCommand, {"merge", dir + "/shard1.json", dir + "/shard1.json", dir + "/shard3.json"}) == 2);
    std::filesystem::remove_all(dir);
}

TEST_CASE("--trace writes one CSV per trial and controller with the documented columns") {
    const std::string dir = tempDir("trace");
    REQUIRE(call(sim::runCommand, {"run", siltest::scenarioPath("paper-s1.toml"), "--trials", "2", "--controller",
                                   "nominal,elliptical", "--out", dir, "--trace"}) == 0);
    for (const char* name : {"trace_nominal_t0000.csv", "trace_nominal_t0001.csv", "trace_elliptical_t0000.csv",
                             "trace_elliptical_t0001.csv", "geometry.json", "risk.csv", "table.md"}) {
        CAPTURE(name);
        CHECK(std::filesystem::exists(dir + "/" + name));
    }
    CHECK_FALSE(std::filesystem::exists(dir + "/trace_circular_t0000.csv"));
    std::ifstream in(dir + "/trace_elliptical_t0000.csv");
    std::string header;
    std::string row;
    std::getline(in, header);
    std::getline(in, row);
    CHECK(header ==
          "t_s,x,y,v,theta,a_nom,omega_nom,a,omega,z,h1_0,h2_0,lg_a_0,lg_omega_0,rhs_0,h1_1,h2_1,lg_a_1,"
          "lg_omega_1,rhs_1");
    CHECK(std::count(row.begin(), row.end(), ',') == 19);
    std::filesystem::remove_all(dir);
}

TEST_CASE("bad flags fail with exit code 2 and write nothing") {
    const std::string dir = tempDir("flags");
    const std::string scenario = siltest::scenarioPath("paper-s1.toml");
    const std::string json = dir + "/out.json";
    CHECK(call(sim::runCommand, {"run", scenario, "--bogus", "--json", json}) == 2);
    CHECK(call(sim::runCommand, {"run", scenario, "--controller", "fancy", "--json", json}) == 2);
    CHECK(call(sim::runCommand, {"run", scenario, "--shard", "4/3", "--json", json}) == 2);
    CHECK(call(sim::runCommand, {"run", scenario, "--detector", "magic", "--json", json}) == 2);
    CHECK(call(sim::runCommand, {"run", scenario, "--trials", "0", "--json", json}) == 2);
    CHECK(call(sim::runCommand, {"run", scenario, "--trace", "--json", json}) == 2);
    CHECK(call(sim::runCommand, {"run", dir + "/missing.toml", "--json", json}) == 2);
    CHECK_FALSE(std::filesystem::exists(json));
    std::filesystem::remove_all(dir);
}
