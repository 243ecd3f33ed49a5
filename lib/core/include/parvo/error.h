// parvo/error.h — the two kinds of failure the library reports. (layer: core)
//
// The library never prints and never exits. It throws:
//   parvo::Error        a runtime failure (unreadable file, non-finite pixels, overflow, out of
//                       memory budget). what() is "FILE: reason" when a file is involved.
//                       Tools print "tool: error: <what()>" and exit 1.
//   parvo::UsageError   a bad option value (unknown enum name, NaN, out of range, conflicting
//                       settings). Tools print the message (it lists valid choices) and exit 2.
//
// Either may carry a Remedy: what setting would get past the failure, named in the library's
// terms. The library never names an option; a front end that has one for the remedy adds it
// (cli::run appends " (--max-memory)" for Remedy::memory_cap). Wrapping an error with its file
// keeps the remedy: throw Error(file, e) (and names the file once).
#pragma once
#include <stdexcept>
#include <string>
#include <string_view>

namespace parvo {

enum class Remedy {
    none,
    memory_cap,        // a higher cap (or a lower one, to refuse before allocating)
    repair_nonfinite,  // a repair mode (FixNan::black, box3)
    float64_table,     // SatStorage::float64
    texture_table,     // a table of texture values (SatOptions::texture_values)
    table_colorspace,  // a table made in the texture's colour space
    table_order2,      // a texture-value table of order 2
    partial_chain,     // a file form that holds a partial MIP chain
};

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& reason, Remedy r = Remedy::none) : std::runtime_error(reason), remedy_(r) {}
    Error(const std::string& file, const std::string& reason, Remedy r = Remedy::none)
        : std::runtime_error(file.empty() ? reason : file + ": " + reason), file_(file), remedy_(r) {}
    // An error that names its file already is not named again ("a.png: a.png: ...").
    Error(const std::string& file, const Error& inner)
        : std::runtime_error(file.empty() || inner.file() == file ? inner.what() : file + ": " + inner.what()),
          file_(file.empty() ? inner.file() : file), remedy_(inner.remedy()) {}
    const std::string& file() const { return file_; }
    Remedy remedy() const { return remedy_; }

private:
    std::string file_;
    Remedy remedy_ = Remedy::none;
};

class UsageError : public std::invalid_argument {
public:
    explicit UsageError(const std::string& msg, Remedy r = Remedy::none) : std::invalid_argument(msg), remedy_(r) {}
    Remedy remedy() const { return remedy_; }

private:
    Remedy remedy_ = Remedy::none;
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
