// parvo/error.h — the two kinds of failure the library reports. (layer: core)
//
// The library never prints and never exits. It throws:
//   parvo::Error        a runtime failure (unreadable file, non-finite pixels, overflow, out of
//                       memory budget). what() is "FILE: reason" when a file is involved.
//                       Tools print "tool: error: <what()>" and exit 1.
//   parvo::UsageError   a bad option value (unknown enum name, NaN, out of range, conflicting
//                       settings). Tools print the message (it lists valid choices) and exit 2.
#pragma once
#include <stdexcept>
#include <string>
#include <string_view>

namespace parvo {

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& reason) : std::runtime_error(reason) {}
    Error(const std::string& file, const std::string& reason)
        : std::runtime_error(file.empty() ? reason : file + ": " + reason), file_(file) {}
    const std::string& file() const { return file_; }

private:
    std::string file_;
};

class UsageError : public std::invalid_argument {
public:
    explicit UsageError(const std::string& msg) : std::invalid_argument(msg) {}
};

// Text from outside (an option value, a name in a file) made safe to quote in a message: control
// bytes and NULs as \xNN (a NUL would cut what() short), at most `max` characters.
inline std::string printable(std::string_view s, std::size_t max = 64) {
    static const char hex[] = "0123456789abcdef";
    std::string out;
    for (unsigned char c : s) {
        if (out.size() >= max) return out + "...";
        if (c >= 0x20 && c != 0x7f) {
            out += char(c);
        } else {
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    return out;
}

}  // namespace parvo
