// SPDX-License-Identifier: MIT
#pragma once
// Checked reading of TOML tables for the host's configuration files (scenarios, the node's
// config): unknown keys, wrong types, NaN and inf are errors of one line, "FILE:LINE: what is
// wrong", thrown as TomlFailure and caught by the file's parser.
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

#include <toml++/toml.h>

#include "sim/scenario.hpp"

namespace sim {

struct TomlFailure {
    std::string message;
};

class TomlReader {
public:
    explicit TomlReader(std::string path) : path_(std::move(path)) {}

    [[noreturn]] void fail(const toml::node* node, const std::string& what) const {
        std::string where = path_;
        if (node != nullptr && node->source().begin.line > 0) {
            where += ":" + std::to_string(node->source().begin.line);
        }
        // One line even when the message quotes a value holding a line break.
        std::string message = where + ": " + what;
        for (char& c : message) {
            if (c == '\n' || c == '\r') c = ' ';
        }
        throw TomlFailure{message};
    }

    void allowOnly(const toml::table& table, std::initializer_list<std::string_view> keys,
                   const std::string& prefix) const {
        for (auto&& [key, value] : table) {
            bool known = false;
            for (const auto k : keys) {
                known = known || key.str() == k;
            }
            if (!known) {
                std::string list;
                for (const auto k : keys) {
                    list += (list.empty() ? "" : ", ") + std::string(k);
                }
                fail(&value, "unknown key '" + prefix + std::string(key.str()) + "' (allowed: " + list + ")");
            }
        }
    }

    static std::string typeName(const toml::node& n) {
        switch (n.type()) {
            case toml::node_type::table: return "a table";
            case toml::node_type::array: return "an array";
            case toml::node_type::string: return "a string";
            case toml::node_type::integer: return "an integer";
            case toml::node_type::floating_point: return "a float";
            case toml::node_type::boolean: return "a boolean";
            default: return "a date/time";
        }
    }

    double number(const toml::node& n, const std::string& name) const {
        if (const auto* f = n.as_floating_point()) {
            // TOML allows nan and inf; no scenario quantity may be either (found by fuzz_scenario).
            if (!std::isfinite(f->get())) {
                fail(&n, "'" + name + "' must be a finite number, not " + std::to_string(f->get()));
            }
            return f->get();
        }
        if (const auto* i = n.as_integer()) {
            return static_cast<double>(i->get());
        }
        fail(&n, "'" + name + "' must be a number, not " + typeName(n));
    }

    double number(const toml::table& t, std::string_view key, double fallback, const std::string& prefix) const {
        const toml::node* n = t.get(key);
        return n == nullptr ? fallback : number(*n, prefix + std::string(key));
    }

    /// The value of key `key` of TOML type T (std::int64_t or bool), or fallback when the key is absent.
    template <class T>
    T scalar(const toml::table& t, std::string_view key, T fallback, const std::string& prefix,
             const char* what) const {
        const toml::node* n = t.get(key);
        if (n == nullptr) {
            return fallback;
        }
        if (const auto* v = n->as<T>()) {
            return v->get();
        }
        fail(n, "'" + prefix + std::string(key) + "' must be " + what + ", not " + typeName(*n));
    }

    long long integer(const toml::table& t, std::string_view key, long long fallback, const std::string& prefix) const {
        return scalar<std::int64_t>(t, key, fallback, prefix, "an integer");
    }

    bool boolean(const toml::table& t, std::string_view key, bool fallback, const std::string& prefix) const {
        return scalar<bool>(t, key, fallback, prefix, "true or false");
    }

    const toml::node* optionalString(const toml::table& t, std::string_view key, std::string& out,
                                     const std::string& prefix) const {
        const toml::node* n = t.get(key);
        if (n == nullptr) {
            return nullptr;
        }
        if (const auto* s = n->as_string()) {
            out = s->get();
            return n;
        }
        fail(n, "'" + prefix + std::string(key) + "' must be a string, not " + typeName(*n));
    }

    Point point(const toml::node& n, const std::string& name) const {
        const auto* a = n.as_array();
        if (a == nullptr || a->size() != 2) {
            fail(&n, "'" + name + "' must be a point [x, y] in metres");
        }
        return Point{number(*a->get(0), name + "[0]"), number(*a->get(1), name + "[1]")};
    }

    Point point(const toml::table& t, std::string_view key, Point fallback, const std::string& prefix,
                bool required = false) const {
        const toml::node* n = t.get(key);
        if (n == nullptr) {
            if (required) {
                fail(&t, "missing key '" + prefix + std::string(key) + "'");
            }
            return fallback;
        }
        return point(*n, prefix + std::string(key));
    }

    const toml::table* table(const toml::table& root, std::string_view key) const {
        const toml::node* n = root.get(key);
        if (n == nullptr) {
            return nullptr;
        }
        if (const auto* t = n->as_table()) {
            return t;
        }
        fail(n, "'" + std::string(key) + "' must be a table ([" + std::string(key) + "]), not " + typeName(*n));
    }

    const toml::array* arrayOfTables(const toml::table& root, std::string_view key) const {
        const toml::node* n = root.get(key);
        if (n == nullptr) {
            return nullptr;
        }
        const auto* a = n->as_array();
        if (a == nullptr || !a->is_array_of_tables()) {
            fail(n, "'" + std::string(key) + "' must be an array of tables ([[" + std::string(key) + "]])");
        }
        return a;
    }

    void require(bool ok, const toml::node* n, const std::string& what) const {
        if (!ok) {
            fail(n, what);
        }
    }

    const std::string& path() const { return path_; }

private:
    std::string path_;
};

}  // namespace sim
