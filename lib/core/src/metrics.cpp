// Error of a result against a reference (metrics.h).
#include <parvo/error.h>
#include <parvo/metrics.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace parvo {

namespace {
struct Acc {
    double sq = 0, abs = 0, max = 0;
    std::size_t n = 0, bad = 0;
    void add(double a, double b) {
        if (!std::isfinite(a) || !std::isfinite(b)) {
            if (!(std::isinf(a) && a == b)) ++bad;  // equal infinities agree
            return;
        }
        const double d = std::abs(a - b);
        sq += d * d;
        abs += d;
        max = std::max(max, d);
        ++n;
    }
    ErrorStats stats(double peak) const {
        ErrorStats e;
        e.samples = n;
        e.nonfinite = bad;
        e.rmse = n ? std::sqrt(sq / double(n)) : 0.0;
        e.mean_abs = n ? abs / double(n) : 0.0;
        e.max_abs = max;
        e.psnr = e.rmse > 0 ? 20.0 * std::log10(peak / e.rmse) : std::numeric_limits<double>::infinity();
        return e;
    }
};
}  // namespace

ErrorStats compare(const Image& a, const Image& b, double peak) {
    if (a.width() != b.width() || a.height() != b.height() || a.channels() != b.channels())
        throw Error("cannot compare images of different sizes");
    Acc acc;
    std::vector<double> ra(std::size_t(a.width()) * a.channels()), rb(ra.size());
    for (int y = 0; y < a.height(); ++y) {
        a.get_row(y, ra.data());
        b.get_row(y, rb.data());
        for (std::size_t i = 0; i < ra.size(); ++i) acc.add(ra[i], rb[i]);
    }
    return acc.stats(peak);
}

ErrorStats compare(const float* a, const double* b, std::size_t n, double peak) {
    Acc acc;
    for (std::size_t i = 0; i < n; ++i) acc.add(a[i], b[i]);
    return acc.stats(peak);
}

}  // namespace parvo
