// Colour ramps: stop parsing, presets and the three interpolations.
#include <parvo/ramp.h>

#include "noise_internal.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace parvo {

namespace {

struct Preset {
    const char* name;
    const char* stops;
};
constexpr Preset kPresets[] = {
    {"marble", "0:2a303b,0.03:4f5766,0.1:9a9ca3,0.3:d9d6d0,0.6:efece6,1:f8f7f3"},
    {"wood", "0:5a3217,0.3:8a5a2e,0.65:b98450,1:d6a66a"},
    {"grey", "0:000000,1:ffffff"},
    {"fire", "0:000000,0.3:6e0a00,0.55:e04800,0.8:ffc030,1:fffbe0"},
};

float hex_channel(const std::string& h, int i) { return float(std::strtol(h.substr(2 * i, 2).c_str(), nullptr, 16)) / 255.0f; }

}  // namespace

std::vector<std::string> ramp_presets() {
    std::vector<std::string> v;
    for (const auto& p : kPresets) v.emplace_back(p.name);
    return v;
}

ColorRamp parse_ramp(const std::string& text, RampInterp interp) {
    std::string spec = text;
    for (const auto& p : kPresets)
        if (text == p.name) spec = p.stops;
    ColorRamp r;
    r.interp = interp;
    std::size_t pos = 0;
    while (pos <= spec.size()) {
        const std::size_t end = std::min(spec.find(',', pos), spec.size());
        const std::string item = spec.substr(pos, end - pos);
        const std::size_t colon = item.find(':');
        auto bad = [&](const std::string& why) {
            std::string presets;
            for (const auto& n : ramp_presets()) presets += (presets.empty() ? "" : ", ") + n;
            throw UsageError(fmt::format("ramp '{}': stop '{}' {} (stops are T:RRGGBB separated by commas, "
                                         "or a preset: {})", text, item, why, presets));
        };
        if (colon == std::string::npos) bad("has no ':'");
        RampStop st;
        char* e = nullptr;
        const std::string t = item.substr(0, colon);
        st.t = std::strtod(t.c_str(), &e);
        if (t.empty() || *e || !(st.t >= 0 && st.t <= 1)) bad("has a position outside [0, 1]");
        std::string hex = item.substr(colon + 1);
        if (!hex.empty() && hex[0] == '#') hex.erase(0, 1);
        if (hex.size() != 6 || hex.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
            bad("needs a colour of six hex digits");
        for (int c = 0; c < 3; ++c) st.rgb[c] = hex_channel(hex, c);
        if (!r.stops.empty() && !(st.t > r.stops.back().t)) bad("is not after the previous stop");
        r.stops.push_back(st);
        pos = end + 1;
    }
    if (r.stops.size() < 2) throw UsageError(fmt::format("ramp '{}' needs at least two stops", text));
    return r;
}

namespace {

// The stops with a reflected phantom at each end (control points -1 and n), per channel, and
// the per-channel range (the clamp against spline overshoot).
struct Prepared {
    std::vector<double> t, c;  // t: n positions; c: (n + 2) × 3 control values
    double lo[3], hi[3];
    explicit Prepared(const ColorRamp& r) {
        const std::size_t n = r.stops.size();
        c.resize((n + 2) * 3);
        for (std::size_t k = 0; k < n; ++k) {
            t.push_back(r.stops[k].t);
            for (int ch = 0; ch < 3; ++ch) c[(k + 1) * 3 + std::size_t(ch)] = r.stops[k].rgb[ch];
        }
        for (int ch = 0; ch < 3; ++ch) {
            const std::size_t a = std::min<std::size_t>(1, n - 1), b = n >= 2 ? n - 2 : 0;
            c[std::size_t(ch)] = 2.0 * r.stops[0].rgb[ch] - r.stops[a].rgb[ch];
            c[(n + 1) * 3 + std::size_t(ch)] = 2.0 * r.stops[n - 1].rgb[ch] - r.stops[b].rgb[ch];
            lo[ch] = hi[ch] = r.stops[0].rgb[ch];
            for (const auto& s : r.stops) lo[ch] = std::min(lo[ch], double(s.rgb[ch])), hi[ch] = std::max(hi[ch], double(s.rgb[ch]));
        }
    }
};

// Weights of control points i-1..i+2 at local parameter u.
inline __attribute__((always_inline)) void basis(RampInterp in, double u, double w[4]) {
    const double u2 = u * u, u3 = u2 * u;
    switch (in) {
        case RampInterp::linear: w[0] = 0, w[1] = 1 - u, w[2] = u, w[3] = 0; return;
        case RampInterp::catmull_rom:
            w[0] = 0.5 * (-u + 2 * u2 - u3), w[1] = 0.5 * (2 - 5 * u2 + 3 * u3);
            w[2] = 0.5 * (u + 4 * u2 - 3 * u3), w[3] = 0.5 * (u3 - u2);
            return;
        case RampInterp::bspline:
            w[0] = (1 - u) * (1 - u) * (1 - u) / 6, w[1] = (3 * u3 - 6 * u2 + 4) / 6;
            w[2] = (-3 * u3 + 3 * u2 + 3 * u + 1) / 6, w[3] = u3 / 6;
            return;
    }
}

void eval_ramp(const Prepared& p, RampInterp in, float v, float rgb[3]) {
    const int n = int(p.t.size());
    const double x = std::isnan(v) ? 0.0 : double(v);
    int i = 0;
    while (i + 2 < n && x >= p.t[std::size_t(i) + 1]) ++i;
    const double t0 = p.t[std::size_t(i)], t1 = p.t[std::size_t(std::min(i + 1, n - 1))];
    const double u = n == 1 ? 0.0 : std::clamp((x - t0) / (t1 - t0), 0.0, 1.0);
    double w[4] = {0, 0, 0, 0};
    basis(in, u, w);
    const double* c = p.c.data() + std::size_t(i) * 3;  // control point i-1
    for (int ch = 0; ch < 3; ++ch) {
        const double out = w[0] * c[ch] + w[1] * c[3 + ch] + w[2] * c[6 + ch] + w[3] * c[9 + ch];
        rgb[ch] = float(std::clamp(out, p.lo[ch], p.hi[ch]));
    }
}

// eval_ramp over many values, in a form that vectorizes (hoisted interpolation, the segment
// found by counting the stops at or below x, which is the while loop's answer for increasing
// stops, lookups by index): the same operations, so the same bits. Needs two or more stops.
template <RampInterp In>
inline __attribute__((always_inline)) void apply_body(const Prepared& p, const float* __restrict v, std::size_t n,
                                                      float* __restrict rgb) {
    constexpr std::size_t kBlock = 256;
    const int ns = int(p.t.size());
    const double* __restrict t = p.t.data();
    const double* __restrict c = p.c.data();
    const double lo0 = p.lo[0], lo1 = p.lo[1], lo2 = p.lo[2], hi0 = p.hi[0], hi1 = p.hi[1], hi2 = p.hi[2];
    alignas(64) double xs[kBlock];
    alignas(64) std::int64_t seg[kBlock];  // 64-bit like the doubles: one vector width
    alignas(64) double ch[3][kBlock];
    for (std::size_t b = 0; b < n; b += kBlock) {
        const std::size_t m = std::min(kBlock, n - b);
        for (std::size_t q = 0; q < m; ++q) xs[q] = v[b + q] != v[b + q] ? 0.0 : double(v[b + q]), seg[q] = 0;
        for (int k = 1; k + 1 < ns; ++k)
            for (std::size_t q = 0; q < m; ++q) seg[q] += xs[q] >= t[k] ? 1 : 0;
        float* __restrict o = rgb + 3 * b;
        for (std::size_t q = 0; q < m; ++q) {
            const std::int64_t i = seg[q];
            const double x = xs[q], t0 = t[i], t1 = t[i + 1];  // i <= ns - 2
            const double u = std::clamp((x - t0) / (t1 - t0), 0.0, 1.0);
            double w[4];
            basis(In, u, w);
            const double* ci = c + 3 * i;
            const double r = w[0] * ci[0] + w[1] * ci[3] + w[2] * ci[6] + w[3] * ci[9];
            const double g = w[0] * ci[1] + w[1] * ci[4] + w[2] * ci[7] + w[3] * ci[10];
            const double bl = w[0] * ci[2] + w[1] * ci[5] + w[2] * ci[8] + w[3] * ci[11];
            ch[0][q] = std::clamp(r, lo0, hi0), ch[1][q] = std::clamp(g, lo1, hi1), ch[2][q] = std::clamp(bl, lo2, hi2);
        }
        for (std::size_t q = 0; q < m; ++q)  // interleaving apart: the loop above stays vectorized
            o[3 * q] = float(ch[0][q]), o[3 * q + 1] = float(ch[1][q]), o[3 * q + 2] = float(ch[2][q]);
    }
}

#define PARVO_RAMP_DISPATCH(name, attr)                                                              \
    attr void name(const Prepared& p, RampInterp in, const float* v, std::size_t n, float* rgb) {      \
        switch (in) {                                                                                 \
            case RampInterp::linear: return apply_body<RampInterp::linear>(p, v, n, rgb);             \
            case RampInterp::catmull_rom: return apply_body<RampInterp::catmull_rom>(p, v, n, rgb);   \
            case RampInterp::bspline: return apply_body<RampInterp::bspline>(p, v, n, rgb);           \
        }                                                                                             \
    }
#if defined(__x86_64__)
PARVO_RAMP_DISPATCH(apply_avx512, __attribute__((target("avx512f,avx512dq,avx512vl,avx512bw"))))
PARVO_RAMP_DISPATCH(apply_avx2, __attribute__((target("avx2"))))
#endif
PARVO_RAMP_DISPATCH(apply_base, )
#undef PARVO_RAMP_DISPATCH

}  // namespace

void ColorRamp::eval(float v, float rgb[3]) const { apply(&v, 1, rgb); }

void ColorRamp::apply(const float* v, std::size_t n, float* rgb) const {
    if (stops.empty()) {
        for (std::size_t q = 0; q < n; ++q) rgb[3 * q] = rgb[3 * q + 1] = rgb[3 * q + 2] = v[q];
        return;
    }
    const Prepared p(*this);
    if (stops.size() < 2) {
        for (std::size_t q = 0; q < n; ++q) eval_ramp(p, interp, v[q], rgb + 3 * q);
        return;
    }
    switch (detail::simd_level()) {
#if defined(__x86_64__)
        case 2: return apply_avx512(p, interp, v, n, rgb);
        case 1: return apply_avx2(p, interp, v, n, rgb);
#endif
        default: return apply_base(p, interp, v, n, rgb);
    }
}

}  // namespace parvo
