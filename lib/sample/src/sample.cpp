// The lookup methods, each a short function over float linear RGBA levels.
#include <parvo/sample.h>

#include "sample_internal.h"

#include <algorithm>
#include <cmath>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace parvo {

namespace {

const float kBlack[4] = {0, 0, 0, 0};

// Texel at integer-valued (x, y), any magnitude, through the wrap modes.
inline const float* fetch(const TexLevel& L, const Wrap& w, float x, float y) {
    const int xi = wrap_coord(x, L.width, w.s), yi = wrap_coord(y, L.height, w.t);
    return xi < 0 || yi < 0 ? kBlack : L.texel(xi, yi);
}

// a + t·(b − a): exact when a == b, so constant textures stay exact through every blend.
// One SSE operation per step for the four channels (same IEEE results as the scalar loop).
#if defined(__SSE2__)
struct F4 {
    __m128 v;
    static F4 load(const float* p) { return {_mm_loadu_ps(p)}; }
    void store(float* p) const { _mm_storeu_ps(p, v); }
};
inline F4 lerp(F4 a, F4 b, float t) { return {_mm_add_ps(a.v, _mm_mul_ps(_mm_set1_ps(t), _mm_sub_ps(b.v, a.v)))}; }
#else
struct F4 {
    float v[4];
    static F4 load(const float* p) { return {{p[0], p[1], p[2], p[3]}}; }
    void store(float* p) const { std::copy(v, v + 4, p); }
};
inline F4 lerp(F4 a, F4 b, float t) {
    for (int c = 0; c < 4; ++c) a.v[c] = a.v[c] + t * (b.v[c] - a.v[c]);
    return a;
}
#endif
inline void lerp4(const float* a, const float* b, float t, float* out) {
    lerp(F4::load(a), F4::load(b), t).store(out);
}

void nearest(const TexLevel& L, const Wrap& w, float u, float v, float out[4]) {
    const float x = std::floor(u * float(L.width)), y = std::floor(v * float(L.height));
    const bool inside = x >= 0 && y >= 0 && x < float(L.width) && y < float(L.height);
    const float* p = inside ? L.texel(int(x), int(y)) : fetch(L, w, x, y);
    std::copy(p, p + 4, out);
}

// The four texels around (u, v) (centres at (i + 0.5)/width), weighted by the fractions.
void bilinear(const TexLevel& L, const Wrap& w, float u, float v, float out[4]) {
    const float x = u * float(L.width) - 0.5f, y = v * float(L.height) - 0.5f;
    float fx, fy;
    const float *p00, *p10, *p01, *p11;
    if (x >= 0 && y >= 0 && x < float(L.width - 1) && y < float(L.height - 1)) {  // no wrap: floor = trunc
        const int x0 = int(x), y0 = int(y);
        fx = x - float(x0), fy = y - float(y0);
        p00 = L.texel(x0, y0);
        p10 = p00 + 4;
        p01 = p00 + std::size_t(L.width) * 4;
        p11 = p01 + 4;
    } else {
        const float x0 = std::floor(x), y0 = std::floor(y);
        fx = x - x0, fy = y - y0;
        p00 = fetch(L, w, x0, y0), p10 = fetch(L, w, x0 + 1, y0);
        p01 = fetch(L, w, x0, y0 + 1), p11 = fetch(L, w, x0 + 1, y0 + 1);
    }
    lerp(lerp(F4::load(p00), F4::load(p10), fx), lerp(F4::load(p01), F4::load(p11), fx), fy).store(out);
}

// λ and levels count from the full chain's level 0 (Texture::first_level() and full size), so
// a file without its finest levels computes the same λ, fraction and level as the full file.
inline int coarsest(const Texture& t) { return t.first_level() + t.levels() - 1; }

float mip_lod(const Texture& t, const SampleOptions& o, const Derivs& d) {
    const float rho = footprint_texels(d, float(t.full_width()), float(t.full_height()), o.lod.formula);
    return select_lod(rho, coarsest(t), o.lod, t.first_level());
}

// Williams: bilinear in the two levels around λ, blended by its fraction.
void trilinear(const Texture& t, float u, float v, float lod, float out[4]) {
    const int l0 = int(lod);
    const float f = lod - float(l0);
    const int k = l0 - t.first_level();
    bilinear(t.level(k), t.wrap(), u, v, out);
    if (f > 0 && k + 1 < t.levels()) {
        float b[4];
        bilinear(t.level(k + 1), t.wrap(), u, v, b);
        lerp4(out, b, f, out);
    }
}

// RIP map: levels chosen separately along u (λu) and v (λv), bilinear between four of them.
void ripmap(const Texture& t, const SampleOptions& o, float u, float v, const Derivs& d, float out[4]) {
    const RipLod r = select_rip_lod(d, float(t.width()), float(t.height()), t.rip_nx() - 1, t.rip_ny() - 1, o.lod);
    const int x0 = int(r.u), y0 = int(r.v);
    const int x1 = std::min(x0 + 1, t.rip_nx() - 1), y1 = std::min(y0 + 1, t.rip_ny() - 1);
    const float fx = r.u - float(x0), fy = r.v - float(y0);
    auto row = [&](int ly, float* res) {
        bilinear(t.rip(x0, ly), t.wrap(), u, v, res);
        if (fx > 0) {
            float b[4];
            bilinear(t.rip(x1, ly), t.wrap(), u, v, b);
            lerp4(res, b, fx, res);
        }
    };
    row(y0, out);
    if (fy > 0) {
        float b[4];
        row(y1, b);
        lerp4(out, b, fy, out);
    }
}

// N trilinear probes spread evenly along the major axis of the footprint, averaged.
void aniso(const Texture& t, const SampleOptions& o, float u, float v, const Derivs& d, float out[4]) {
    const AnisoFootprint a = aniso_footprint(d, float(t.full_width()), float(t.full_height()), coarsest(t), o.max_aniso,
                                             o.lod, t.first_level());
    for (int i = 0; i < a.probes; ++i) {
        const float k = (float(i) + 0.5f) / float(a.probes) - 0.5f;
        float p[4];
        trilinear(t, u + k * a.du, v + k * a.dv, a.lod, i == 0 ? out : p);
        if (i > 0) lerp4(out, p, 1.f / float(i + 1), out);  // running mean
    }
}

// Heckbert's EWA in one level: Σ g(Q/F)·texel / Σ g(Q/F) over the texels inside the ellipse
// Q(s, t) = A s² + B s t + C t² < F spanned by the axes a, b (level texels), widened by one
// texel for reconstruction (the +1 terms). F = A·C − B²/4 written without cancellation.
// Each row visits only the texels between the ellipse's two crossings of it.
void ewa_level(const TexLevel& L, const Wrap& w, const std::vector<float>& g, float u, float v, double ax,
               double ay, double bx, double by, float out[4]) {
    const double s = double(u) * L.width - 0.5, t = double(v) * L.height - 0.5;
    const double A = ay * ay + by * by + 1, B = -2 * (ax * ay + bx * by), C = ax * ax + bx * bx + 1;
    const double cross = ax * by - ay * bx, F = cross * cross + ax * ax + ay * ay + bx * bx + by * by + 1;
    const double hs = std::min(std::sqrt(C), L.width + 2.0), ht = std::min(std::sqrt(A), L.height + 2.0);
    const double s0 = std::ceil(s - hs), s1 = std::floor(s + hs), t0 = std::ceil(t - ht), t1 = std::floor(t + ht);
    // Texel columns wrapped once per lookup (a footprint crossing the edge is the rule, not the
    // exception, on coarse levels of periodic textures).
    constexpr int kMaxCols = 512;
    int cols[kMaxCols];
    const bool inside = s0 >= 0 && t0 >= 0 && s1 < L.width && t1 < L.height;
    const bool listed = !inside && s1 - s0 < kMaxCols;
    if (listed)
        for (int k = 0; k <= int(s1 - s0); ++k) cols[k] = wrap_coord(s0 + k, L.width, w.s);
    auto column = [&](double is) {
        return inside ? int(is) : listed ? cols[int(is - s0)] : wrap_coord(is, L.width, w.s);
    };
    // Sums relative to the centre texel: exact for constants, no overflow for ±1e38 texels.
    const float* centre = fetch(L, w, float(std::round(s)), float(std::round(t)));
    const double n = double(g.size()), inv_f = 1.0 / F, inv_a = 1.0 / A;
    double acc[4] = {0, 0, 0, 0}, wsum = 0;
    for (double it = t0; it <= t1; ++it) {
        const double tt = it - t, disc = F * (A - tt * tt);  // Q(s, tt) = F: s = mid ± half
        if (disc <= 0) continue;
        const int yi = inside ? int(it) : wrap_coord(it, L.height, w.t);
        const float* row = yi >= 0 ? L.texel(0, yi) : nullptr;
        const double mid = s - 0.5 * B * tt * inv_a, half = std::sqrt(disc) * inv_a;
        const double is_end = std::min(s1, std::floor(mid + half));
        double is = std::max(s0, std::ceil(mid - half)), ss = is - s;
        // Q/F along the row, stepped: Q(ss + 1) = Q(ss) + A(2 ss + 1) + B tt.
        double r2 = (A * ss * ss + B * ss * tt + C * tt * tt) * inv_f, dr2 = (A * (2 * ss + 1) + B * tt) * inv_f;
        const double ddr2 = 2 * A * inv_f;
        for (; is <= is_end; ++is, r2 += dr2, dr2 += ddr2) {
            if (!(r2 < 1)) continue;  // rounding at the crossings
            const double wt = g[std::size_t(std::max(0.0, std::min(r2 * n, n - 1)))];
            const int xi = column(is);
            const float* p = row && xi >= 0 ? row + std::size_t(xi) * 4 : kBlack;
            for (int c = 0; c < 4; ++c) acc[c] += wt * (double(p[c]) - double(centre[c]));
            wsum += wt;
        }
    }
    for (int c = 0; c < 4; ++c) out[c] = float(double(centre[c]) + acc[c] / wsum);
}

// EWA at the two levels around log2(minor / 2), the eccentricity capped at max_aniso. The minor
// axis then spans two or more texels, so the box prefilter of the coarser texels adds little
// blur on top of the Gaussian.
void ewa(const Texture& t, const SampleOptions& o, const std::vector<float>& g, float u, float v, const Derivs& d,
         float out[4]) {
    const double w0 = t.full_width(), h0 = t.full_height();
    double ax = d.dudx * w0, ay = d.dvdx * h0, bx = d.dudy * w0, by = d.dvdy * h0;  // level-0 texels
    if (!std::isfinite(ax + ay + bx + by)) return bilinear(t.level(t.levels() - 1), t.wrap(), u, v, out);
    if (ax * ax + ay * ay < bx * bx + by * by) std::swap(ax, bx), std::swap(ay, by);
    const double major = std::hypot(ax, ay), cap = o.max_aniso;
    double minor = std::hypot(bx, by);
    if (minor * cap < major) {  // too eccentric: widen the minor axis so the cost stays bounded
        if (minor > 0) bx *= major / (minor * cap), by *= major / (minor * cap);
        else bx = -ay / cap, by = ax / cap;
        minor = major / cap;
    }
    const float lod = select_lod(float(minor / 2), coarsest(t), o.lod, t.first_level());
    const int l0 = int(lod) - t.first_level();
    const float f = lod - float(int(lod));
    auto at = [&](int k, float* res) {
        const TexLevel& L = t.level(k);
        const double sx = L.width / w0, sy = L.height / h0;
        ewa_level(L, t.wrap(), g, u, v, ax * sx, ay * sy, bx * sx, by * sy, res);
    };
    at(l0, out);
    if (f > 0 && l0 + 1 < t.levels()) {
        float b[4];
        at(l0 + 1, b);
        lerp4(out, b, f, out);
    }
}

// One axis of the footprint's bounding box in texels: the pixel square maps to the
// parallelogram centre ± d1/2 ± d2/2, so the half-width is (|d1| + |d2|)/2, at least half a
// texel (a one-texel box over box-reconstructed texels is bilinear interpolation). A
// non-finite width covers the texture once.
inline void box_span(float u, float d1, float d2, int n, double& lo, double& hi) {
    const double c = double(u) * n, half = 0.5 * (std::abs(double(d1)) + std::abs(double(d2))) * n;
    if (!std::isfinite(half)) lo = 0, hi = n;
    else lo = c - std::clamp(half, 0.5, 0x1p30), hi = c + std::clamp(half, 0.5, 0x1p30);
}

// Crow: the exact mean of the box-reconstructed level 0 over the bounding box, from the table.
void sat_box(const detail::SatTable& t, const Texture& tex, float u, float v, const Derivs& d, float out[4]) {
    double x0, x1, y0, y1;
    box_span(u, d.dudx, d.dudy, tex.width(), x0, x1);
    box_span(v, d.dvdx, d.dvdy, tex.height(), y0, y1);
    t.lookup([&](const Sat& s, double* avg) { s.box_average(x0, y0, x1, y1, tex.wrap(), avg); }, out);
}

// Heckbert's repeated integration: a separable tent, the box of width h convolved with itself.
// Its variance 2h²/12 matches the pixel footprint's along each axis, (d1² + d2²)/12 in texels²,
// and is at least a one-texel box's (h >= 1/√2); non-finite widths take the widest tent.
inline double tent_width(float d1, float d2, int n, int widest) {
    const double h = std::sqrt(0.5 * (double(d1) * d1 + double(d2) * d2)) * n;
    return std::isfinite(h) ? std::clamp(h, std::sqrt(0.5), double(widest)) : double(widest);
}

void sat_tent(const detail::SatTable& t, const Texture& tex, float u, float v, const Derivs& d, float out[4]) {
    const int widest = std::max(tex.width(), tex.height());
    const Vec2 c{double(u) * tex.width(), double(v) * tex.height()};
    const Vec2 h{tent_width(d.dudx, d.dudy, tex.width(), widest), tent_width(d.dvdx, d.dvdy, tex.height(), widest)};
    t.lookup([&](const Sat& s, double* avg) { s.bspline_average(2, c, h, tex.wrap(), avg); }, out);
}

// Periodic and mirror coordinates folded into [0, 1] once, so lookups take the no-wrap path.
// A mirrored copy also mirrors the footprint.
inline void fold(float& u, WrapMode m, float& d1, float& d2) {
    if (m == WrapMode::periodic) {
        u -= std::floor(u);
    } else if (m == WrapMode::mirror) {
        u -= 2.f * std::floor(u * 0.5f);
        if (u > 1.f) u = 2.f - u, d1 = -d1, d2 = -d2;
    }
}

}  // namespace

Sampler::Sampler(const Texture& tex, const SampleOptions& opt) : tex_(&tex), opt_(opt) {
    if (tex.levels() == 0) throw Error("empty texture");
    if (opt.method == Method::ripmap && !tex.has_rip())
        throw UsageError("ripmap lookups need RIP levels (a RIP-map file, or TextureOptions::rip when loading)");
    if (opt.max_aniso < 1 || opt.max_aniso > 64) throw UsageError("max_aniso must be in [1, 64]");
    if (!(opt.ewa_alpha > 0) || !std::isfinite(opt.ewa_alpha)) throw UsageError("ewa_alpha must be positive");
    if (!std::isfinite(opt.lod.bias) || std::isnan(opt.lod.min_lod) || std::isnan(opt.lod.max_lod))
        throw UsageError("LOD bias and clamps must be numbers");
    if (opt.method == Method::sat_tent && (tex.wrap().s == WrapMode::mirror || tex.wrap().t == WrapMode::mirror))
        throw UsageError("sat-tent lookups need black, clamp or periodic wrap, not mirror (sat has all four)");
    if (sat_order(opt.method)) sat_ = &tex.sat_table(sat_order(opt.method));  // built here on first use
    const int n = 256;
    gauss_.resize(n);
    for (int i = 0; i < n; ++i) {
        const double r2 = (i + 0.5) / n;
        gauss_[std::size_t(i)] = float(std::exp(-opt.ewa_alpha * r2) - std::exp(-double(opt.ewa_alpha)));
    }
}

void Sampler::operator()(float u, float v, const Derivs& d0, float out[4]) const {
    const Texture& t = *tex_;
    if (!std::isfinite(u) || !std::isfinite(v)) {
        std::copy(t.mean().begin(), t.mean().end(), out);
        return;
    }
    Derivs d = d0;
    fold(u, t.wrap().s, d.dudx, d.dudy);
    fold(v, t.wrap().t, d.dvdx, d.dvdy);
    switch (opt_.method) {
        case Method::nearest: return nearest(t.level(0), t.wrap(), u, v, out);
        case Method::bilinear: return bilinear(t.level(0), t.wrap(), u, v, out);
        case Method::mip_nearest: {
            const int k = std::min(int(mip_lod(t, opt_, d) + 0.5f), coarsest(t));
            return bilinear(t.level(k - t.first_level()), t.wrap(), u, v, out);
        }
        case Method::trilinear: return trilinear(t, u, v, mip_lod(t, opt_, d), out);
        case Method::ripmap: return ripmap(t, opt_, u, v, d, out);
        case Method::aniso: return aniso(t, opt_, u, v, d, out);
        case Method::ewa: return ewa(t, opt_, gauss_, u, v, d, out);
        case Method::sat: return sat_box(*sat_, t, u, v, d, out);
        case Method::sat_tent: return sat_tent(*sat_, t, u, v, d, out);
    }
}

}  // namespace parvo
