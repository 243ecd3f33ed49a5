// Non-finite census and repair: the one implementation pyramid, sat and normal share.
#include <parvo/repair.h>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace parvo {

NonFinite find_nonfinite(const Image& img) {
    NonFinite nf;
    if (is_integer(img.storage())) return nf;
    std::vector<double> row(std::size_t(img.width()) * img.channels());  // float rows would turn doubles > 3.4e38 into inf
    for (int y = 0; y < img.height(); ++y) {
        img.get_row(y, row.data());
        for (std::size_t i = 0; i < row.size(); ++i)
            if (!std::isfinite(row[i])) {
                if (nf.count++ == 0) {
                    nf.x = int(i / img.channels());
                    nf.y = y;
                    nf.c = int(i % img.channels());
                }
            }
    }
    return nf;
}

std::string describe(const NonFinite& nf, const Image& img) { return describe(nf, img.spec()); }

std::string describe(const NonFinite& nf, const ImageSpec& spec) {
    const auto& names = spec.channel_names;
    const std::string ch = nf.c >= 0 && std::size_t(nf.c) < names.size() ? names[std::size_t(nf.c)] : std::to_string(nf.c);
    return fmt::format("{} non-finite value{} (first at x={}, y={}, channel {})", nf.count, nf.count == 1 ? "" : "s",
                       nf.x, nf.y, ch);
}

namespace {

// The mean of the finite values among the 3×3 neighbours of (x, y) in channel ch; 0 if none.
double box3(const Image& img, int x, int y, int ch, std::vector<double>& row) {
    const int w = img.width(), h = img.height(), c = img.channels();
    double s = 0;
    int n = 0;
    for (int yy = std::max(0, y - 1); yy <= std::min(h - 1, y + 1); ++yy) {
        img.get_row(yy, row.data());
        for (int xx = std::max(0, x - 1); xx <= std::min(w - 1, x + 1); ++xx) {
            const double u = row[std::size_t(xx) * c + ch];
            if (std::isfinite(u)) s += u, ++n;
        }
    }
    return n ? s / n : 0.0;
}

}  // namespace

Image repair_nonfinite(const Image& img, FixNan mode, std::size_t& count) {
    count = 0;
    if (mode == FixNan::none || is_integer(img.storage())) return img;
    Image out = img;
    const int w = img.width(), h = img.height(), c = img.channels();
    std::vector<std::size_t> fixed_in_row(std::size_t(h), 0);
    tbb::parallel_for(0, h, [&](int y) {
        std::vector<double> row(std::size_t(w) * c), fixed, around(row.size());
        img.get_row(y, row.data());
        for (std::size_t i = 0; i < row.size(); ++i) {
            if (std::isfinite(row[i])) continue;
            if (fixed.empty()) fixed = row;
            fixed[i] = mode == FixNan::box3 ? box3(img, int(i / c), y, int(i % c), around) : 0.0;
            ++fixed_in_row[std::size_t(y)];
        }
        if (fixed.empty()) return;
        if (img.storage() == DataType::float64) {
            std::memcpy(out.row<double>(y), fixed.data(), fixed.size() * sizeof(double));
        } else {
            const std::vector<float> f(fixed.begin(), fixed.end());
            out.set_row(y, f.data());
        }
    });
    for (std::size_t n : fixed_in_row) count += n;
    return out;
}

}  // namespace parvo
