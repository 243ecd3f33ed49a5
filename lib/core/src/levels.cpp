// MIP chain sizes (levels.h).
#include <parvo/levels.h>

#include <algorithm>

namespace parvo {

int level_size(int n, int level, Rounding r) {
    if (level <= 0) return n;
    if (level >= 31) return 1;
    const long long d = 1LL << level;
    const long long s = r == Rounding::down ? n / d : (n + d - 1) / d;
    return int(std::max(1LL, s));
}

std::vector<std::pair<int, int>> mip_sizes(int w, int h, Rounding r) {
    std::vector<std::pair<int, int>> out;
    for (int k = 0;; ++k) {
        out.emplace_back(level_size(w, k, r), level_size(h, k, r));
        if (out.back().first == 1 && out.back().second == 1) break;
    }
    return out;
}

}  // namespace parvo
