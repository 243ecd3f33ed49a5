// parvo/filter.h — reconstruction/prefilter kernels, polyphase resampling weights, wrap modes. (layer: core)
//
// A kernel is a function of distance in *output* texels, with its support radius:
//   parvo::Kernel k = parvo::kernel(parvo::Filter::lanczos3);   // k.radius == 3
// Resampling n input texels to m output texels (any ratio, odd sizes included) gives each
// input texel its true weight: the box is integrated over each texel's footprint (an exact
// area average, fractional texels included); other kernels are sampled at texel centres and
// normalized (integrating them would blur by a texel per cascade step):
//   parvo::Weights w = parvo::resample_weights(n, m, k, parvo::WrapMode::clamp);
//   out[i] = Σ_j w.weight[i][j] * in[w.index[i][j]]
//
// Typical use: Filter::box for exact block means, lanczos3 or kaiser for sharp textures.
// Pitfalls: kernels with negative lobes (lanczos3, mitchell, kaiser) overshoot on HDR edges; the
// pyramid builder clamps to the local input range unless asked not to.
#pragma once
#include <algorithm>
#include <cmath>
#include <parvo/enums.h>

#include <vector>

namespace parvo {

enum class Filter { box, triangle, lanczos3, kaiser, mitchell, bspline, gaussian };
template <> struct EnumNames<Filter> {
    static constexpr std::string_view what = "filter";
    static constexpr std::pair<Filter, std::string_view> names[] = {
        {Filter::box, "box"},         {Filter::triangle, "triangle"}, {Filter::lanczos3, "lanczos3"},
        {Filter::kaiser, "kaiser"},   {Filter::mitchell, "mitchell"}, {Filter::bspline, "bspline"},
        {Filter::gaussian, "gaussian"}};
};

// What lies beyond an edge. Names match OIIO's `wrapmodes` metadata.
enum class WrapMode { black, clamp, periodic, mirror };
template <> struct EnumNames<WrapMode> {
    static constexpr std::string_view what = "wrap mode";
    static constexpr std::pair<WrapMode, std::string_view> names[] = {
        {WrapMode::black, "black"}, {WrapMode::clamp, "clamp"}, {WrapMode::periodic, "periodic"},
        {WrapMode::mirror, "mirror"}};
};

struct Wrap {
    WrapMode s = WrapMode::clamp, t = WrapMode::clamp;
};
// "clamp", "periodic,clamp": one mode for both axes or one per axis.
Wrap parse_wrap(const std::string& text);
std::string to_string(const Wrap& w);  // "clamp,clamp" (OIIO wrapmodes form)

// Index i mapped into [0, n) by the wrap mode; -1 for black outside.
int wrap_index(int i, int n, WrapMode m);

// The texel index a floating-point coordinate i (texel units, floor taken) maps to: periodic
// and mirror reduce i first so huge coordinates keep their place, the others clamp it just
// outside [0, n); NaN reads texel 0.
template <class T>
inline int wrap_coord(T i, int n, WrapMode m) {
    if (std::isnan(i)) i = 0;
    if (m == WrapMode::periodic || m == WrapMode::mirror) {
        const T p = m == WrapMode::periodic ? T(n) : T(2) * T(n);
        i -= p * std::floor(i / p);
    } else {
        i = std::clamp(i, T(-2), T(n) + T(1));
    }
    return wrap_index(int(i), n, m);
}

// Tables of level 0 over the channels that vary: lookup channel k is summed channel src[k]
// (an index into the concatenated outputs of `sats`), or the constant value[k] where src[k] < 0
// (an opaque alpha, grey's copies of R). Order-2 tables are fixed point, one unit per table, so
// channels of very different magnitudes get tables of their own.

struct Kernel {
    Filter filter = Filter::box;
    double radius = 0.5;  // support in output texels: k(x) == 0 for |x| >= radius
    double operator()(double x) const;
};
Kernel kernel(Filter f);

struct Weights {
    int taps = 0;                 // entries per output texel
    std::vector<int> index;       // m * taps input indices, already wrapped (-1 = black)
    std::vector<float> weight;    // m * taps weights, summing to 1 per output texel
    std::vector<double> weight_d; // the same in double, for reference computations
};
Weights resample_weights(int n, int m, const Kernel& k, WrapMode wrap);

}  // namespace parvo
