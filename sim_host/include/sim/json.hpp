// SPDX-License-Identifier: MIT
#pragma once
// JSON on the host (nlohmann-json): documents keep their members in insertion order, so what is
// written reads in the order it was built and what is read keeps the order of the file.
#include <string>

#include <nlohmann/json.hpp>

namespace sim::json {

using Json = nlohmann::ordered_json;

/// Parses a whole document. False with "line L, column C: what" in error.
[[nodiscard]] bool parse(const std::string& text, Json& out, std::string& error);

/// The text of a document as the tools write it: two-space indent, a newline at the end.
/// Doubles print with the fewest digits that read back to the same value; NaN and inf as null.
[[nodiscard]] std::string text(const Json& document);

/// A finite double as a number, anything else as null.
[[nodiscard]] Json number(double v);

/// v rounded to `digits` significant decimal digits, for fields whose documented precision is
/// below a double's (the value printf("%.*g") would print).
[[nodiscard]] double rounded(double v, int digits);

}  // namespace sim::json
