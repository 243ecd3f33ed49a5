// Solid patterns: the octave plan, band-limited sums, marble and wood.
#include <parvo/solid.h>

#include "noise_internal.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace parvo {

namespace {

constexpr std::size_t kChunk = 256;
constexpr double kMaxFrequency = 1099511627776.0;  // 2^40 cells per unit

bool finite(double v) { return v - v == 0; }
bool finite(Vec3 v) { return finite(v.x) && finite(v.y) && finite(v.z); }

// Octave amplitudes are summed with |n| (turbulence, marble) or n (fbm, wood).
bool uses_abs(Pattern p) { return p == Pattern::turbulence || p == Pattern::marble; }

// Lattice coordinates of one axis: (p - origin)·f + offset.
inline __attribute__((always_inline)) void to_lattice(const double* __restrict p, double origin, double f, double offset, std::size_t m,
                double* __restrict out) {
    for (std::size_t q = 0; q < m; ++q) out[q] = (p[q] - origin) * f + offset;
}

}  // namespace

double sin_turns(double t) { return detail::sin_turns_inline(t); }

double cos_turns(double t) { return sin_turns(t + 0.25); }

SolidSampler::SolidSampler(const Solid& s) : s_(s) {
    auto bad = [](const std::string& m) { throw UsageError(m); };
    if (!finite(s.frequency) || s.frequency <= 0 || s.frequency > kMaxFrequency)
        bad(fmt::format("frequency {} must be in (0, 2^40]", s.frequency));
    if (!finite(s.lacunarity) || s.lacunarity <= 1 || s.lacunarity > 16)
        bad(fmt::format("lacunarity {} must be in (1, 16]", s.lacunarity));
    if (!finite(s.gain) || s.gain <= 0 || s.gain > 4) bad(fmt::format("gain {} must be in (0, 4]", s.gain));
    if (s.octaves < 0 || s.octaves > kMaxOctaves)
        bad(fmt::format("octaves {} must be in 1..{} (or auto)", s.octaves, kMaxOctaves));
    if (s.octaves == 0 && !s.clamp) bad("automatic octaves need band-limiting (clamp on, or give a count)");
    if (!finite(s.stripes) || s.stripes < 0) bad(fmt::format("stripes {} must be finite and >= 0", s.stripes));
    if (!finite(s.amplitude)) bad("amplitude must be finite");
    if (!finite(s.axis) || length(s.axis) == 0) bad("axis must be a finite, non-zero vector");
    if (!finite(s.center) || !finite(s.tile.origin)) bad("centre and tile origin must be finite");
    for (int a = 0; a < 3; ++a)
        if (!finite(s.tile.size[a]) || s.tile.size[a] < 0) bad("tile sizes must be finite and >= 0");
    const bool tiled = s.tile.size.x > 0 || s.tile.size.y > 0 || s.tile.size.z > 0;
    if (tiled && s.pattern == Pattern::wood) bad("wood cannot tile: its rings are not periodic");
    axis_ = normalize(s.axis);

    const int planned = s.pattern == Pattern::noise ? 1 : (s.octaves == 0 ? kMaxOctaves : s.octaves);
    double f = s.frequency, amp = 1, sum = 0;
    for (int i = 0; i < planned; ++i, f *= s.lacunarity, amp *= s.gain) {
        if (f > kMaxFrequency) {
            if (s.octaves == 0) break;  // auto: the plan just ends here
            bad(fmt::format("octave {} would have {:.3g} cells per unit (over 2^40): use fewer octaves or a "
                            "lower frequency", i + 1, f));
        }
        const std::uint64_t seed = octave_seed(s.seed, i);
        // A fractional lattice offset per octave: no plane is a lattice plane of every octave
        // (slices at z = 0 would show the lattice), and octaves are not all zero at the origin.
        Octave o{{f, f, f}, {0, 0, 0}, Lattice{seed, {0, 0, 0}}, amp};
        for (int a = 0; a < 3; ++a) o.offset[a] = double(octave_seed(seed, a + 1) >> 11) * 0x1p-53;
        for (int a = 0; a < 3; ++a) {
            const double size = s.tile.size[a];
            if (size <= 0) continue;
            const double cells = std::max(1.0, std::floor(f * size + 0.5));
            if (cells > 4e18) bad("tile too large for its frequency");
            o.lattice.period[a] = std::int64_t(cells);
            o.f[a] = cells / size;
        }
        oct_.push_back(o);
        sum += amp;
    }
    norm_ = 1.0 / sum;
    mean_abs_ = noise_range(s.noise).mean_abs;
    k_ = s.stripes * axis_;
    for (int a = 0; a < 3; ++a)
        if (s.tile.size[a] > 0) k_[a] = std::floor(k_[a] * s.tile.size[a] + 0.5) / s.tile.size[a];
}

Bands SolidSampler::bands(double footprint) const {
    Bands b;
    b.requested = s_.pattern == Pattern::noise ? 1 : s_.octaves;
    for (const auto& o : oct_) {
        const double w = octave_weight(std::max({o.f[0], o.f[1], o.f[2]}), footprint);
        if (w > 0) ++b.below_nyquist;
        if (w > 0 || !s_.clamp) {
            ++b.used;
            b.last_weight = s_.clamp ? w : 1.0;
        }
    }
    if (b.used == 0) b.last_weight = 0;
    b.stripe_weight = s_.clamp ? octave_weight(length(k_), footprint) : 1.0;
    return b;
}

namespace {

#define PARVO_SOLID_INLINE inline __attribute__((always_inline))

// What values() reads of a sampler, so that its loops can be compiled per instruction set.
struct Sums {
    const Solid* solid;
    const std::vector<SolidSampler::Octave>* oct;
    double norm, mean;
    Vec3 k, axis;
};

PARVO_SOLID_INLINE void values_body(const Sums& c, const double* x, const double* y, const double* z, std::size_t n,
                                    double footprint, float* out, const double* footprints) {
    const Solid& sol = *c.solid;
    alignas(64) double xs[kChunk], ys[kChunk], zs[kChunk], sum[kChunk], w[kChunk];
    alignas(64) float nv[kChunk];
    const bool abs_sum = uses_abs(sol.pattern);
    const Vec3 o = sol.tile.origin;
    const double mean = c.mean;
    for (std::size_t s0 = 0; s0 < n; s0 += kChunk) {
        const std::size_t m = std::min(kChunk, n - s0);
        const double *px = x + s0, *py = y + s0, *pz = z + s0, *fp = footprints ? footprints + s0 : nullptr;
        // One footprint for the chunk (planes, volumes) keeps the weights scalar.
        double f0 = fp ? fp[0] : footprint;
        bool uniform = true;
        if (fp)
            for (std::size_t q = 0; q < m; ++q) uniform &= fp[q] == f0;
        const bool per_point = sol.clamp && !uniform;
        std::fill(sum, sum + m, 0.0);
        for (const SolidSampler::Octave& oc : *c.oct) {
            const double fmax = std::max({oc.f[0], oc.f[1], oc.f[2]});
            double wmax = !sol.clamp ? 1.0 : detail::octave_weight_inline(fmax, f0);
            if (per_point) {
                wmax = 0;
                for (std::size_t q = 0; q < m; ++q) wmax = std::max(wmax, w[q] = detail::octave_weight_inline(fmax, fp[q]));
            }
            const double amp = oc.amp;
            if (wmax == 0) {  // the whole chunk is past Nyquist: only the mean of |n| remains
                if (abs_sum)
                    for (std::size_t q = 0; q < m; ++q) sum[q] += amp * mean;
                continue;
            }
            to_lattice(px, o.x, oc.f[0], oc.offset[0], m, xs);
            to_lattice(py, o.y, oc.f[1], oc.offset[1], m, ys);
            to_lattice(pz, o.z, oc.f[2], oc.offset[2], m, zs);
            noise(sol.noise, oc.lattice, xs, ys, zs, m, nv);
            if (per_point && abs_sum)
                for (std::size_t q = 0; q < m; ++q) sum[q] += amp * (w[q] * std::fabs(double(nv[q])) + (1.0 - w[q]) * mean);
            else if (per_point)
                for (std::size_t q = 0; q < m; ++q) sum[q] += amp * (w[q] * double(nv[q]));
            else if (abs_sum)
                for (std::size_t q = 0; q < m; ++q) sum[q] += amp * (wmax * std::fabs(double(nv[q])) + (1.0 - wmax) * mean);
            else
                for (std::size_t q = 0; q < m; ++q) sum[q] += amp * (wmax * double(nv[q]));
        }
        float* dst = out + s0;
        const double stripe_f = sol.pattern == Pattern::marble ? length(c.k) : sol.stripes;
        const double stripe0 = sol.clamp ? detail::octave_weight_inline(stripe_f, f0) : 1.0;
        if (per_point)
            for (std::size_t q = 0; q < m; ++q) w[q] = detail::octave_weight_inline(stripe_f, fp[q]);
        else
            std::fill(w, w + m, stripe0);
        switch (sol.pattern) {
            case Pattern::noise:
            case Pattern::fbm:
                for (std::size_t q = 0; q < m; ++q) dst[q] = float(0.5 + 0.5 * c.norm * sum[q]);
                break;
            case Pattern::turbulence:
                for (std::size_t q = 0; q < m; ++q) dst[q] = float(c.norm * sum[q]);
                break;
            case Pattern::marble: {
                const double disp = sol.stripes * sol.amplitude;
                for (std::size_t q = 0; q < m; ++q) {
                    const double along = c.k.x * (px[q] - o.x) + c.k.y * (py[q] - o.y) + c.k.z * (pz[q] - o.z);
                    dst[q] = float(0.5 + 0.5 * w[q] * detail::sin_turns_inline(along + disp * sum[q]));
                }
                break;
            }
            case Pattern::wood: {
                const double disp = sol.amplitude * c.norm;
                for (std::size_t q = 0; q < m; ++q) {
                    const Vec3 d{px[q] - sol.center.x, py[q] - sol.center.y, pz[q] - sol.center.z};
                    const double r = length(d - dot(d, c.axis) * c.axis);
                    dst[q] = float(0.5 + 0.5 * w[q] * detail::sin_turns_inline(sol.stripes * (r + disp * sum[q])));
                }
                break;
            }
        }
        for (std::size_t q = 0; q < m; ++q)
            dst[q] = finite(px[q]) && finite(py[q]) && finite(pz[q]) ? dst[q] : std::numeric_limits<float>::quiet_NaN();
    }
}


// The double loops compiled for AVX-512, AVX2 and baseline, as the noise kernels (the same IEEE
// operations in the same order, so the same bits).
#define PARVO_SOLID_DISPATCH(name, attr)                                                                   \
    attr void name(const Sums& c, const double* x, const double* y, const double* z, std::size_t n, double f, \
                   float* out, const double* fp) {                                                         \
        values_body(c, x, y, z, n, f, out, fp);                                                           \
    }
#if defined(__x86_64__)
PARVO_SOLID_DISPATCH(values_avx512, __attribute__((target("avx512f,avx512dq,avx512vl,avx512bw"))))
PARVO_SOLID_DISPATCH(values_avx2, __attribute__((target("avx2"))))
#endif
PARVO_SOLID_DISPATCH(values_base, )
#undef PARVO_SOLID_DISPATCH

}  // namespace

void SolidSampler::values(const double* x, const double* y, const double* z, std::size_t n, double footprint,
                          float* out, const double* footprints) const {
    const Sums c{&s_, &oct_, norm_, mean_abs_, k_, axis_};
    switch (detail::simd_level()) {
#if defined(__x86_64__)
        case 2: return values_avx512(c, x, y, z, n, footprint, out, footprints);
        case 1: return values_avx2(c, x, y, z, n, footprint, out, footprints);
#endif
        default: return values_base(c, x, y, z, n, footprint, out, footprints);
    }
}

float SolidSampler::value(Vec3 p, double footprint) const {
    float v;
    values(&p.x, &p.y, &p.z, 1, footprint, &v);
    return v;
}

double SolidSampler::reference(Vec3 p, double footprint) const {
    if (!finite(p)) return std::numeric_limits<double>::quiet_NaN();
    const bool abs_sum = uses_abs(s_.pattern);
    const Vec3 o = s_.tile.origin;
    double sum = 0;
    for (const Octave& oc : oct_) {
        const double fmax = std::max({oc.f[0], oc.f[1], oc.f[2]});
        const double w = s_.clamp ? octave_weight(fmax, footprint) : 1.0;
        const double n = w > 0 ? noise_reference(s_.noise, oc.lattice, (p.x - o.x) * oc.f[0] + oc.offset[0],
                                                 (p.y - o.y) * oc.f[1] + oc.offset[1],
                                                 (p.z - o.z) * oc.f[2] + oc.offset[2])
                               : 0.0;
        sum += abs_sum ? oc.amp * (w * std::fabs(n) + (1.0 - w) * mean_abs_) : oc.amp * w * n;
    }
    switch (s_.pattern) {
        case Pattern::noise:
        case Pattern::fbm: return 0.5 + 0.5 * norm_ * sum;
        case Pattern::turbulence: return norm_ * sum;
        case Pattern::marble: {
            const double stripe = s_.clamp ? octave_weight(length(k_), footprint) : 1.0;
            return 0.5 + 0.5 * stripe * sin_turns(dot(k_, p - o) + s_.stripes * s_.amplitude * sum);
        }
        case Pattern::wood: {
            const Vec3 d = p - s_.center;
            const double r = length(d - dot(d, axis_) * axis_);
            const double stripe = s_.clamp ? octave_weight(s_.stripes, footprint) : 1.0;
            return 0.5 + 0.5 * stripe * sin_turns(s_.stripes * (r + s_.amplitude * norm_ * sum));
        }
    }
    return 0;
}

}  // namespace parvo
