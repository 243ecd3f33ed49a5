// The unsharp mask of PyramidOptions::sharpen (pyramid.h: sharpen_level), in float for the levels
// and in double for the reference they are measured against: the same operations in the same order.
#include <parvo/pyramid.h>

#include <parvo/color.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace parvo {

namespace {

// OIIO's gaussian of width 3 sampled at -1, 0, 1 (exp(-2 (x / 1.5)^2)), normalised.
// G∗v is taken as v + k·((l − v) + (r − v)) per axis: a constant stays exactly itself.
constexpr double kSide = 0.41111229050718745;  // exp(-8/9)
constexpr double kEdge = kSide / (1 + 2 * kSide);

WrapMode mask_mode(WrapMode m) { return m == WrapMode::black ? WrapMode::clamp : m; }

template <class T>
void sharpen(T* px, int w, int h, const ImageSpec& spec, const PyramidOptions& opt) {
    const int nc = spec.channels;
    const std::size_t n = std::size_t(w) * nc;
    const T a = T(opt.sharpen), edge = T(kEdge);
    const T top = T(std::numeric_limits<float>::max());
    const bool hc = opt.highlight_compress;
    const WrapMode ms = mask_mode(opt.wrap.s), mt = mask_mode(opt.wrap.t);
    std::vector<int> left(static_cast<std::size_t>(w)), right(static_cast<std::size_t>(w));
    for (int x = 0; x < w; ++x) left[x] = wrap_index(x - 1, w, ms), right[x] = wrap_index(x + 1, w, ms);
    // The horizontal pass of G, unfilled: every entry is written below, and a zero fill was a serial
    // pass (with its page faults) over a level-sized buffer.
    std::vector<T, NoFill<T>> across(n * std::size_t(h));
    tbb::parallel_for(0, h, [&](int y) {
        T* row = px + std::size_t(y) * n;
        if (hc) range_row(spec, row, w, false);
        T* out = across.data() + std::size_t(y) * n;
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) {
                const T v = row[std::size_t(x) * nc + c];
                out[std::size_t(x) * nc + c] =
                    v + edge * ((row[std::size_t(left[x]) * nc + c] - v) + (row[std::size_t(right[x]) * nc + c] - v));
            }
    });
    tbb::parallel_for(0, h, [&](int y) {
        const T* up = across.data() + std::size_t(wrap_index(y - 1, h, mt)) * n;
        const T* here = across.data() + std::size_t(y) * n;
        const T* down = across.data() + std::size_t(wrap_index(y + 1, h, mt)) * n;
        T* row = px + std::size_t(y) * n;
        for (std::size_t i = 0; i < n; ++i) {
            const T blurred = here[i] + edge * ((up[i] - here[i]) + (down[i] - here[i]));
            row[i] = std::clamp(row[i] + a * (row[i] - blurred), -top, top);
        }
        if (!hc) return;
        range_row(spec, row, w, true);
        for (std::size_t i = 0; i < n; ++i) row[i] = std::max(row[i], T(0));
    });
}

}  // namespace

void sharpen_level(float* px, int w, int h, const ImageSpec& spec, const PyramidOptions& opt) {
    if (opt.sharpen > 0 && w > 0 && h > 0) sharpen(px, w, h, spec, opt);
}

void sharpen_level(double* px, int w, int h, const ImageSpec& spec, const PyramidOptions& opt) {
    if (opt.sharpen > 0 && w > 0 && h > 0) sharpen(px, w, h, spec, opt);
}

}  // namespace parvo
