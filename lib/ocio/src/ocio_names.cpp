#include "ocio_names.h"

#include <algorithm>
#include <cctype>
#include <numeric>

namespace parvo::detail {

namespace {

std::string folded(const std::string& s) {  // lower case, letters and digits only
    std::string out;
    for (unsigned char c : s)
        if (std::isalnum(c)) out += char(std::tolower(c));
    return out;
}

std::size_t distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    std::iota(row.begin(), row.end(), std::size_t(0));
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diag = up;
        }
    }
    return row[b.size()];
}

std::string quoted_list(const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "'" : ", '") + n + "'";
    return out;
}

}  // namespace

std::string close_matches(const std::string& name, const std::vector<std::string>& known) {
    const std::string key = folded(name);
    std::vector<std::pair<std::size_t, std::string>> scored;
    for (const auto& k : known) {
        const std::string f = folded(k);
        // A name containing the other (case and punctuation aside) is as close as one edit.
        const bool inside = !key.empty() && !f.empty() && (f.find(key) != f.npos || key.find(f) != key.npos);
        scored.emplace_back(inside ? 1 : distance(key, f), k);
    }
    std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<std::string> close;
    const std::size_t limit = std::max<std::size_t>(2, key.size() / 3);
    for (const auto& [d, k] : scored)
        if (d <= limit && close.size() < 4) close.push_back(k);
    if (!close.empty()) return "; close: " + quoted_list(close);
    return "; known: " + quoted_list(known);
}

}  // namespace parvo::detail
