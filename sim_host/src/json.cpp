// SPDX-License-Identifier: MIT
#include "sim/json.hpp"

#include <cstdio>
#include <cstdlib>

namespace sim::json {
namespace {

class Parser {
public:
    explicit Parser(const std::string& text) : s_(text) {}

    bool document(Value& out, std::string& error) {
        if (!value(out, 0)) {
            error = "line " + std::to_string(line_) + ": " + error_;
            return false;
        }
        skip();
        if (pos_ != s_.size()) {
            error = "line " + std::to_string(line_) + ": unexpected text after the document";
            return false;
        }
        return true;
    }

private:
    void skip() {
        while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r')) {
            line_ += s_[pos_] == '\n' ? 1 : 0;
            ++pos_;
        }
    }
    bool fail(const std::string& what) {
        error_ = what;
        return false;
    }
    bool literal(const char* word) {
        std::size_t n = 0;
        while (word[n] != '\0') {
            ++n;
        }
        if (s_.compare(pos_, n, word) != 0) {
            return fail(std::string("expected '") + word + "'");
        }
        pos_ += n;
        return true;
    }
    bool string(std::string& out) {
        ++pos_;  // opening quote
        while (pos_ < s_.size() && s_[pos_] != '"') {
            char ch = s_[pos_++];
            if (ch == '\\') {
                if (pos_ >= s_.size()) {
                    return fail("unterminated string");
                }
                const char e = s_[pos_++];
                switch (e) {
                    case 'n': ch = '\n'; break;
                    case 't': ch = '\t'; break;
                    case 'r': ch = '\r'; break;
                    case 'b': ch = '\b'; break;
                    case 'f': ch = '\f'; break;
                    case 'u': {
                        if (pos_ + 4 > s_.size()) {
                            return fail("bad \\u escape");
                        }
                        const unsigned long code = std::strtoul(s_.substr(pos_, 4).c_str(), nullptr, 16);
                        pos_ += 4;
                        ch = code < 0x80 ? static_cast<char>(code) : '?';
                        break;
                    }
                    default: ch = e; break;
                }
            }
            out.push_back(ch);
        }
        if (pos_ >= s_.size()) {
            return fail("unterminated string");
        }
        ++pos_;
        return true;
    }
    bool value(Value& v, int depth) {
        if (depth > 64) {
            return fail("nesting too deep");
        }
        skip();
        if (pos_ >= s_.size()) {
            return fail("unexpected end of input");
        }
        const char ch = s_[pos_];
        if (ch == '{') {
            v.type = Value::Type::Object;
            ++pos_;
            skip();
            if (pos_ < s_.size() && s_[pos_] == '}') {
                ++pos_;
                return true;
            }
            for (;;) {
                skip();
                if (pos_ >= s_.size() || s_[pos_] != '"') {
                    return fail("expected a key string");
                }
                std::string key;
                if (!string(key)) {
                    return false;
                }
                skip();
                if (pos_ >= s_.size() || s_[pos_] != ':') {
                    return fail("expected ':'");
                }
                ++pos_;
                Value member;
                if (!value(member, depth + 1)) {
                    return false;
                }
                v.keys.push_back(std::move(key));
                v.items.push_back(std::move(member));
                skip();
                if (pos_ < s_.size() && s_[pos_] == ',') {
                    ++pos_;
                    continue;
                }
                if (pos_ < s_.size() && s_[pos_] == '}') {
                    ++pos_;
                    return true;
                }
                return fail("expected ',' or '}'");
            }
        }
        if (ch == '[') {
            v.type = Value::Type::Array;
            ++pos_;
            skip();
            if (pos_ < s_.size() && s_[pos_] == ']') {
                ++pos_;
                return true;
            }
            for (;;) {
                Value item;
                if (!value(item, depth + 1)) {
                    return false;
                }
                v.items.push_back(std::move(item));
                skip();
                if (pos_ < s_.size() && s_[pos_] == ',') {
                    ++pos_;
                    continue;
                }
                if (pos_ < s_.size() && s_[pos_] == ']') {
                    ++pos_;
                    return true;
                }
                return fail("expected ',' or ']'");
            }
        }
        if (ch == '"') {
            v.type = Value::Type::String;
            return string(v.text);
        }
        if (ch == 't') {
            v.type = Value::Type::Bool;
            v.boolean = true;
            return literal("true");
        }
        if (ch == 'f') {
            v.type = Value::Type::Bool;
            return literal("false");
        }
        if (ch == 'n') {
            v.type = Value::Type::Null;
            return literal("null");
        }
        const std::size_t begin = pos_;
        while (pos_ < s_.size() && (std::string("+-0123456789.eE").find(s_[pos_]) != std::string::npos)) {
            ++pos_;
        }
        if (pos_ == begin) {
            return fail(std::string("unexpected character '") + ch + "'");
        }
        v.type = Value::Type::Number;
        v.text = s_.substr(begin, pos_ - begin);
        char* end = nullptr;
        (void)std::strtod(v.text.c_str(), &end);
        if (end == nullptr || *end != '\0') {
            return fail("bad number '" + v.text + "'");
        }
        return true;
    }

    const std::string& s_;
    std::size_t pos_ = 0;
    int line_ = 1;
    std::string error_;
};

}  // namespace

const Value* Value::find(const std::string& key) const {
    if (type != Type::Object) {
        return nullptr;
    }
    for (std::size_t i = 0; i < keys.size(); ++i) {
        if (keys[i] == key) {
            return &items[i];
        }
    }
    return nullptr;
}

double Value::number() const { return std::strtod(text.c_str(), nullptr); }

bool parse(const std::string& text, Value& out, std::string& error) {
    Parser p(text);
    out = Value{};
    return p.document(out, error);
}

std::string quote(const std::string& s) {
    std::string out = "\"";
    for (const char ch : s) {
        switch (ch) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\t': out += "\\t"; break;
            case '\r': out += "\\r"; break;
            default:
                if (static_cast<unsigned char>(ch) < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(ch));
                    out += buf;
                } else {
                    out += ch;
                }
        }
    }
    return out + "\"";
}

}  // namespace sim::json
