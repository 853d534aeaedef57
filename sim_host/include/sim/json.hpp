// SPDX-License-Identifier: MIT
#pragma once
// A small JSON reader for the simulator's own summaries (earshot-sim merge). Numbers keep their
// source text so that integers up to 2^64 and %.17g doubles round-trip exactly.
#include <memory>
#include <string>
#include <vector>

namespace sim::json {

struct Value {
    enum class Type { Null, Bool, Number, String, Array, Object } type = Type::Null;
    bool boolean = false;
    std::string text;  ///< number source text, or the decoded string
    std::vector<Value> items;         ///< array elements, or object member values
    std::vector<std::string> keys;    ///< object member keys (keys[i] names items[i])

    [[nodiscard]] const Value* find(const std::string& key) const;
    [[nodiscard]] double number() const;
};

/// Parses a whole document. False with "line N: what" in error.
[[nodiscard]] bool parse(const std::string& text, Value& out, std::string& error);

/// JSON string literal with escapes.
[[nodiscard]] std::string quote(const std::string& s);

}  // namespace sim::json
