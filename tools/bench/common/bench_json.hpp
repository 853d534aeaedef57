// SPDX-License-Identifier: MIT
#pragma once
// The JSON the benchmarks write (nlohmann-json, members in insertion order).
#include <string>

#include <nlohmann/json.hpp>

#include "bench_clock.hpp"

namespace bench {

using Json = nlohmann::ordered_json;

/// Two-space indent and a final newline; doubles with the fewest digits that read back exactly.
inline std::string jsonText(const Json& doc) { return doc.dump(2, ' ', false, Json::error_handler_t::replace) + "\n"; }

/// Order statistics of a timing, in nanoseconds.
inline Json summaryJson(const Summary& s) {
    return Json{{"count", s.count},  {"min_ns", s.min}, {"median_ns", s.median}, {"p99_ns", s.p99},
                {"p999_ns", s.p999}, {"max_ns", s.max}, {"mean_ns", s.mean}};
}

}  // namespace bench
