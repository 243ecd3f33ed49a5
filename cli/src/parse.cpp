#include <parvo_cli/parse.h>

#include <parvo/error.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace parvo::cli {

namespace {

// The items of `text` split at `sep`, each parsed whole by `parse` (false: bad item).
template <class T, class Parse, class Message>
std::vector<T> split(const std::string& text, char sep, Parse parse, Message bad_item) {
    std::vector<T> v;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, sep);) {
        T value{};
        std::size_t pos = 0;
        bool ok = false;
        try {
            ok = parse(item, value, pos) && pos == item.size();
        } catch (...) {
        }
        if (!ok) throw UsageError(bad_item(printable(item)));
        v.push_back(value);
    }
    if (!text.empty() && text.back() == sep) throw UsageError(bad_item(""));
    return v;
}

}  // namespace

std::vector<double> parse_numbers(const std::string& what, const std::string& text, std::size_t lo, std::size_t hi) {
    const auto v = split<double>(
        text, ',', [](const std::string& s, double& d, std::size_t& pos) { return std::isfinite(d = std::stod(s, &pos)); },
        [&](const std::string& item) { return what + " '" + printable(text) + "': '" + item + "' is not a finite number"; });
    if (v.size() < lo || v.size() > hi)
        throw UsageError(fmt::format("{} '{}' needs {} comma-separated numbers", what, printable(text),
                                     lo == hi ? std::to_string(lo) : fmt::format("{} to {}", lo, hi)));
    return v;
}

Vec3 parse_vec3(const std::string& what, const std::string& text) {
    const auto v = parse_numbers(what, text, 3, 3);
    return {v[0], v[1], v[2]};
}

std::vector<int> parse_dims(const std::string& what, const std::string& text, std::size_t max_dims, int lo, int hi) {
    static const char* const forms[] = {"W", "W or WxH", "W, WxH or WxHxD"};
    const std::string bad = fmt::format("{} '{}' must be {} with sides {}..{}", what, printable(text),
                                        forms[std::min<std::size_t>(max_dims, 3) - 1], lo, hi);
    auto d = split<int>(
        text, 'x', [lo, hi](const std::string& s, int& n, std::size_t& pos) { return (n = std::stoi(s, &pos)) >= lo && n <= hi; },
        [&](const std::string& item) { return bad + " (not '" + item + "')"; });
    if (d.empty() || d.size() > max_dims) throw UsageError(bad);
    return d;
}

}  // namespace parvo::cli
