// SPDX-License-Identifier: MIT
#include "sim/json.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace sim::json {

bool parse(const std::string& text, Json& out, std::string& error) {
    try {
        out = Json::parse(text);
    } catch (const Json::parse_error& e) {
        // what() is "[json.exception.parse_error.N] parse error at line L, column C: ..."
        const std::string what = e.what();
        const std::size_t at = what.find("at line ");
        error = at == std::string::npos ? what : what.substr(at + 3);
        return false;
    }
    return true;
}

std::string text(const Json& document) {
    // Invalid UTF-8 (a file name, say) becomes U+FFFD rather than an exception.
    return document.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

double rounded(double v, int digits) {
    if (!std::isfinite(v)) {
        return v;
    }
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return std::strtod(buf, nullptr);
}

}  // namespace sim::json
