// Lattice noise kernels. Every type is a Cell: `setup` hashes the lattice points a cell needs,
// `eval` interpolates at a fraction. The batch driver splits coordinates into int64 cell and
// double fraction, finds runs of points in one cell and calls setup once per run.
#include <parvo/noise.h>

#include "noise_internal.h"

#include <atomic>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace parvo {
namespace detail {

namespace {

#define PARVO_INLINE inline __attribute__((always_inline))
#define PARVO_LAMBDA_INLINE __attribute__((always_inline))

// Points per chunk: the split arrays stay in L1.
constexpr std::size_t kChunk = 128;
// Widest vector in floats (AVX-512): corner fills store whole blocks of this many lanes.
constexpr std::size_t kLanes = 16;

// Beyond 2^62 the int64 cast is undefined; clamp (every double there is an integer anyway).
constexpr double kMaxCoord = 4611686018427387904.0;

// Cell index and fraction, exact: f = x - floor(x) is representable for every double x.
inline void split(double x, std::int64_t& i, double& f) {
    const double c = x > -kMaxCoord ? (x < kMaxCoord ? x : kMaxCoord) : -kMaxCoord;
    std::int64_t t = std::int64_t(c);
    t -= c < double(t) ? 1 : 0;
    i = t;
    f = c - double(t);
}

inline std::int64_t wrap(std::int64_t i, std::int64_t p) {
    if (p <= 0) return i;
    const std::int64_t r = i % p;
    return r < 0 ? r + p : r;
}

// Per-axis hash terms of lattice coordinate n (wrapped when periodic).
inline std::uint64_t axis_term(std::int64_t n, std::int64_t period, std::uint64_t k) {
    return std::uint64_t(wrap(n, period)) * k;
}

template <class T> PARVO_INLINE T lerp(T t, T a, T b) { return a + t * (b - a); }

// A cell's lattice data for N×N×N points starting at offset Cell::lo, kept between runs: a
// move by one cell along one axis (the usual step along a row) hashes only the new face.
template <class Cell>
struct Block {
    static constexpr int N = Cell::N;
    Cell cell;
    std::int64_t i = 0, j = 0, k = 0;
    bool valid = false;
    std::uint64_t term[3][N];  // per-axis hash terms of the block's lattice lines

    void set(const Lattice& L, int a, int b, int c) {
        cell.set(a + N * (b + N * c), fmix64(L.seed + term[0][a] + term[1][b] + term[2][c]));
    }
    PARVO_INLINE void go(const Lattice& L, std::int64_t ni, std::int64_t nj, std::int64_t nk) {
        static constexpr std::uint64_t mul[3] = {kHashX, kHashY, kHashZ};
        // Wrapping differences (cells reach ±2^62): only 0 and ±1 matter, and those are exact.
        auto step = [](std::int64_t a, std::int64_t b) { return std::int64_t(std::uint64_t(a) - std::uint64_t(b)); };
        const std::int64_t d[3] = {step(ni, i), step(nj, j), step(nk, k)};
        const int moved = int(d[0] != 0) + int(d[1] != 0) + int(d[2] != 0);
        i = ni, j = nj, k = nk;
        const std::int64_t at[3] = {ni, nj, nk};
        if (valid && moved == 1) {
            const int axis = d[0] != 0 ? 0 : (d[1] != 0 ? 1 : 2);
            if (d[axis] == 1 || d[axis] == -1) {
                const int dir = int(d[axis]), first = dir > 0 ? 0 : N - 1, last = N - 1 - first;
                for (int t = first; t != last; t += dir) term[axis][t] = term[axis][t + dir];
                term[axis][last] = axis_term(at[axis] + Cell::lo + last, L.period[axis], mul[axis]);
                return shift(L, axis, dir);
            }
        }
        for (int a = 0; a < 3; ++a)
            for (int t = 0; t < N; ++t) term[a][t] = axis_term(at[a] + Cell::lo + t, L.period[a], mul[a]);
        for (int c = 0; c < N; ++c)
            for (int b = 0; b < N; ++b)
                for (int a = 0; a < N; ++a) set(L, a, b, c);
        valid = true;
    }
    // Moves the block by `dir` cells along `axis`: N-1 of N layers are kept, one is hashed.
    void shift(const Lattice& L, int axis, int dir) {
        const int stride = axis == 0 ? 1 : (axis == 1 ? N : N * N);
        const int first = dir > 0 ? 0 : N - 1, last = N - 1 - first;
        const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
        for (int u = 0; u < N; ++u)
            for (int v = 0; v < N; ++v) {
                int at[3] = {0, 0, 0};
                at[o1] = u, at[o2] = v;
                const int base = at[0] + N * (at[1] + N * at[2]);
                for (int t = first; t != last; t += dir) cell.move(base + t * stride, base + (t + dir) * stride);
                at[axis] = last;
                set(L, at[0], at[1], at[2]);
            }
    }
};

// --- trilinear value noise -------------------------------------------------------------------
struct LinearCell {
    static constexpr NoiseType type = NoiseType::trilinear;
    static constexpr int N = 2, lo = 0;
    static constexpr double shift = 0.0;  // cells are [i, i+1)
    using Corner = float;                 // what a lattice point contributes
    Corner k[8];
    PARVO_INLINE static Corner of(std::uint64_t h) { return lattice_value(h); }
    void set(int c, std::uint64_t h) { k[c] = of(h); }
    void move(int to, int from) { k[to] = k[from]; }
    // `v(c)` gives corner c's value: the cell's own, or per point when points are gathered.
    template <class T, class V> PARVO_INLINE static T interp(V v, T x, T y, T z) {
        const T x00 = lerp<T>(x, v(0), v(1)), x10 = lerp<T>(x, v(2), v(3));
        const T x01 = lerp<T>(x, v(4), v(5)), x11 = lerp<T>(x, v(6), v(7));
        return lerp<T>(z, lerp<T>(y, x00, x10), lerp<T>(y, x01, x11));
    }
    template <class T> PARVO_INLINE T eval(T x, T y, T z) const {
        return interp<T>([this](int c) PARVO_LAMBDA_INLINE { return k[c]; }, x, y, z);
    }
};

// Σ_abc wx[a]·wy[b]·wz[c]·v[a + N(b + Nc)], summed along x, then y, then z (a fixed order).
template <int N, class T> PARVO_INLINE T tensor(const float* v, const T* wx, const T* wy, const T* wz) {
    T acc = 0;
    for (int c = 0; c < N; ++c) {
        T plane = 0;
        for (int b = 0; b < N; ++b) {
            const float* r = v + N * (b + N * c);
            T row = wx[0] * r[0];
            for (int a = 1; a < N; ++a) row += wx[a] * r[a];
            plane += wy[b] * row;
        }
        acc += wz[c] * plane;
    }
    return acc;
}

// Value noise with a separable spline over N×N×N lattice values: the cell holds the values,
// Derived::weights(t, w) gives the spline's N weights at fraction t.
template <class Derived, int Points, int Low>
struct SplineCell {
    static constexpr int N = Points, lo = Low;
    using Corner = float;
    float v[N * N * N];
    void set(int c, std::uint64_t h) { v[c] = lattice_value(h); }
    void move(int to, int from) { v[to] = v[from]; }
    template <class T> PARVO_INLINE T eval(T x, T y, T z) const {
        T wx[N], wy[N], wz[N];
        Derived::weights(x, wx), Derived::weights(y, wy), Derived::weights(z, wz);
        return tensor<N, T>(v, wx, wy, wz);
    }
};

// --- triquadratic value noise: uniform quadratic B-spline, centred on lattice points --------
struct QuadraticCell : SplineCell<QuadraticCell, 3, -1> {
    static constexpr NoiseType type = NoiseType::triquadratic;
    static constexpr double shift = 0.5;  // cells are [i - 1/2, i + 1/2): fraction in [-1/2, 1/2)
    template <class T> PARVO_INLINE static void weights(T t, T w[3]) {
        const T a = T(0.5) - t, b = T(0.5) + t;
        w[0] = T(0.5) * a * a;
        w[1] = T(0.75) - t * t;
        w[2] = T(0.5) * b * b;
    }
};

// --- tricubic value noise: Catmull-Rom over 4×4×4 ------------------------------------------
struct CubicCell : SplineCell<CubicCell, 4, -1> {
    static constexpr NoiseType type = NoiseType::tricubic;
    static constexpr double shift = 0.0;
    template <class T> PARVO_INLINE static void weights(T t, T w[4]) {
        const T t2 = t * t, t3 = t2 * t;
        w[0] = T(0.5) * (T(2) * t2 - t3 - t);
        w[1] = T(0.5) * (T(3) * t3 - T(5) * t2 + T(2));
        w[2] = T(0.5) * (T(4) * t2 + t - T(3) * t3);
        w[3] = T(0.5) * (t3 - t2);
    }
};

// --- gradient noise (Perlin 2002) ----------------------------------------------------------
// The 12 edge midpoints of a cube, as Perlin's select form (no table, so it vectorises with
// a gradient index per point): index g < 4: (±1,±1,0), g < 8: (±1,0,±1), else (0,±1,±1);
// bit 0 negates the first component, bit 1 the second.
struct GradientCell {
    static constexpr NoiseType type = NoiseType::gradient;
    static constexpr int N = 2, lo = 0;
    static constexpr double shift = 0.0;
    using Corner = std::int32_t;  // gradient index 0..11
    Corner k[8];
    PARVO_INLINE static Corner of(std::uint64_t h) { return gradient_index(h); }
    void set(int c, std::uint64_t h) { k[c] = of(h); }
    void move(int to, int from) { k[to] = k[from]; }
    template <class T> PARVO_INLINE static T fade(T t) { return t * t * t * (t * (t * T(6) - T(15)) + T(10)); }
    template <class T> PARVO_INLINE static T grad(std::int32_t g, T x, T y, T z) {
        const T u = g < 8 ? x : y, v = g < 4 ? y : z;
        return ((g & 1) ? -u : u) + ((g & 2) ? -v : v);
    }
    template <class T, class G> PARVO_INLINE static T interp(G g, T x, T y, T z) {
        const T u = fade(x), v = fade(y), w = fade(z);
        const T x1 = x - T(1), y1 = y - T(1), z1 = z - T(1);
        const T n000 = grad(g(0), x, y, z), n100 = grad(g(1), x1, y, z);
        const T n010 = grad(g(2), x, y1, z), n110 = grad(g(3), x1, y1, z);
        const T n001 = grad(g(4), x, y, z1), n101 = grad(g(5), x1, y, z1);
        const T n011 = grad(g(6), x, y1, z1), n111 = grad(g(7), x1, y1, z1);
        const T a = lerp(v, lerp(u, n000, n100), lerp(u, n010, n110));
        const T b = lerp(v, lerp(u, n001, n101), lerp(u, n011, n111));
        return lerp(w, a, b);
    }
    template <class T> PARVO_INLINE T eval(T x, T y, T z) const {
        return interp<T>([this](int c) PARVO_LAMBDA_INLINE { return k[c]; }, x, y, z);
    }
};

// Cells whose 8 corners can be copied to every point, so that short runs (fine octaves,
// scattered points) are interpolated in one vector loop over the chunk instead of run by run.
template <class Cell> constexpr bool kGathers = Cell::N == 2;

// Fast split of a chunk whose coordinates are all finite and below 2^51: floor by the
// round-to-nearest trick (x + 1.5·2^52 - 1.5·2^52), all in double SIMD. Returns false
// (nothing written) when some coordinate is out of that range.
inline bool split_fast(const double* x, std::size_t m, double shift, double* cell, float* frac) {
    constexpr double kRound = 6755399441055744.0, kFast = 2251799813685248.0;  // 1.5·2^52, 2^51
    double bad = 0;  // written so that it vectorises: a select, no early exit
    for (std::size_t q = 0; q < m; ++q) bad = std::fabs(x[q] + shift) < kFast ? bad : 1.0;  // NaN too
    if (bad != 0) return false;
    for (std::size_t q = 0; q < m; ++q) {
        const double v = x[q] + shift;
        double t = (v + kRound) - kRound;
        t -= t > v ? 1.0 : 0.0;
        cell[q] = t;
        frac[q] = float((v - t) - shift);
    }
    return true;
}

// Integer value of a cell from split_fast (|t| <= 2^51) as uint64, in SIMD: t + 1.5·2^52 has
// t in its low mantissa bits.
PARVO_INLINE std::uint64_t cell_bits(double t) {
    constexpr double kRound = 6755399441055744.0;
    return std::bit_cast<std::uint64_t>(t + kRound) - std::bit_cast<std::uint64_t>(kRound);
}

// The 8 corners of every point's cell, hashed per point in one vector loop (as Block::set
// without periods: (i+1)·K = i·K + K and the sum's order does not matter modulo 2^64). For
// points in different cells this is cheaper than walking the block point by point.
template <class Cell>
PARVO_INLINE void hash_corners(std::uint64_t seed, const double* __restrict ci, const double* __restrict cj,
                               const double* __restrict ck, std::size_t m,
                               typename Cell::Corner (*__restrict corner)[kChunk + kLanes]) {
    for (std::size_t q = 0; q < m; ++q) {
        const std::uint64_t x0 = cell_bits(ci[q]) * kHashX, y0 = cell_bits(cj[q]) * kHashY + seed;
        const std::uint64_t z0 = cell_bits(ck[q]) * kHashZ;
        const std::uint64_t x1 = x0 + kHashX, y1 = y0 + kHashY, z1 = z0 + kHashZ;
        const std::uint64_t b00 = y0 + z0, b10 = y1 + z0, b01 = y0 + z1, b11 = y1 + z1;
        corner[0][q] = Cell::of(fmix64(x0 + b00)), corner[1][q] = Cell::of(fmix64(x1 + b00));
        corner[2][q] = Cell::of(fmix64(x0 + b10)), corner[3][q] = Cell::of(fmix64(x1 + b10));
        corner[4][q] = Cell::of(fmix64(x0 + b01)), corner[5][q] = Cell::of(fmix64(x1 + b01));
        corner[6][q] = Cell::of(fmix64(x0 + b11)), corner[7][q] = Cell::of(fmix64(x1 + b11));
    }
}

inline void mark_nonfinite(const double* x, const double* y, const double* z, std::size_t m, float* o) {
    for (std::size_t q = 0; q < m; ++q)
        if (!(x[q] - x[q] == 0 && y[q] - y[q] == 0 && z[q] - z[q] == 0)) o[q] = std::numeric_limits<float>::quiet_NaN();
}

inline void split_slow(const double* x, std::size_t m, double shift, double* cell, float* frac) {
    for (std::size_t q = 0; q < m; ++q) {
        std::int64_t i;
        double f;
        split(x[q] + shift, i, f);
        cell[q] = double(i);  // exact: |i| <= 2^62 and only compared, then cast back
        frac[q] = float(f - shift);
    }
}

template <class Cell>
PARVO_INLINE void batch(const Lattice& L, const double* xs, const double* ys, const double* zs, std::size_t n,
                        float* out) {
    const float scale = float(1.0 / kRawBound[int(Cell::type)]);
    // Cells with one lane block in front: index -1 holds NaN, so change[0] = 1 comes out of the
    // same full-width compare as the rest.
    alignas(64) double cells[3][kLanes + kChunk];
    double *ci = cells[0] + kLanes, *cj = cells[1] + kLanes, *ck = cells[2] + kLanes;
    ci[-1] = cj[-1] = ck[-1] = std::numeric_limits<double>::quiet_NaN();
    alignas(64) float fx[kChunk], fy[kChunk], fz[kChunk];
    alignas(64) unsigned char change[kChunk];
    alignas(64) typename Cell::Corner corner[8][kChunk + kLanes];  // gathered corners (kGathers cells)
    Block<Cell> block;
    for (std::size_t s = 0; s < n; s += kChunk) {
        const std::size_t m = std::min(kChunk, n - s);
        const double *x = xs + s, *y = ys + s, *z = zs + s;
        const bool fast = split_fast(x, m, Cell::shift, ci, fx) && split_fast(y, m, Cell::shift, cj, fy) &&
                          split_fast(z, m, Cell::shift, ck, fz);
        if (!fast) {
            split_slow(x, m, Cell::shift, ci, fx), split_slow(y, m, Cell::shift, cj, fy);
            split_slow(z, m, Cell::shift, ck, fz);
        }
        // Where the cell changes: a vectorised compare, then memchr finds each run's end.
        // A signed index: q - 1 at q = 0 must be -1, not an unsigned offset that wraps (UBSan).
        for (std::ptrdiff_t q = 0; q < std::ptrdiff_t(m); ++q)
            change[q] = (ci[q] != ci[q - 1]) | (cj[q] != cj[q - 1]) | (ck[q] != ck[q - 1]);
        float* o = out + s;
        auto run_end = [&](std::size_t q) {
            std::size_t e = q + 1;
            if (e < m && !change[e]) {  // a run: find its end (scattered points skip this)
                const void* next = std::memchr(change + e, 1, m - e);
                e = next ? std::size_t(static_cast<const unsigned char*>(next) - change) : m;
            }
            return e;
        };
        auto to_cell = [&](std::size_t q) PARVO_LAMBDA_INLINE {
            const auto i = std::int64_t(ci[q]), j = std::int64_t(cj[q]), k = std::int64_t(ck[q]);
            if (!block.valid || i != block.i || j != block.j || k != block.k) block.go(L, i, j, k);
        };
        if constexpr (kGathers<Cell>) {
            // Every point gets its cell's 8 corners, then one vector loop interpolates the chunk
            // (runs of a few points would otherwise end in scalar remainder loops).
            std::size_t runs = 0;
            for (std::size_t q = 0; q < m; ++q) runs += change[q];
            const bool plain = L.period[0] <= 0 && L.period[1] <= 0 && L.period[2] <= 0;
            if (runs * 4 > m && fast && plain) {  // mostly distinct cells: hash per point
                hash_corners<Cell>(L.seed, ci, cj, ck, m, corner);
            } else {
                for (std::size_t q = 0; q < m;) {
                    const std::size_t e = run_end(q);
                    to_cell(q);
                    // Whole lane blocks: the overrun past e is overwritten by the next run.
                    for (std::size_t r = q; r < e; r += kLanes)
                        for (int c = 0; c < 8; ++c)
                            for (std::size_t l = 0; l < kLanes; ++l) corner[c][r + l] = block.cell.k[c];
                    q = e;
                }
            }
            for (std::size_t q = 0; q < m; ++q)
                o[q] = Cell::template interp<float>([&](int c) PARVO_LAMBDA_INLINE { return corner[c][q]; }, fx[q], fy[q], fz[q]) * scale;
        } else {
            for (std::size_t q = 0; q < m;) {
                const std::size_t e = run_end(q);
                to_cell(q);
                const Cell& c = block.cell;
                for (std::size_t r = q; r < e; ++r) o[r] = c.template eval<float>(fx[r], fy[r], fz[r]) * scale;
                q = e;
            }
        }
        if (!fast) mark_nonfinite(x, y, z, m, o);
    }
}

template <class Cell> double reference(const Lattice& L, double x, double y, double z) {
    if (!(x - x == 0 && y - y == 0 && z - z == 0)) return std::numeric_limits<double>::quiet_NaN();
    std::int64_t i, j, k;
    double fx, fy, fz;
    split(x + Cell::shift, i, fx), split(y + Cell::shift, j, fy), split(z + Cell::shift, k, fz);
    Block<Cell> block;
    block.go(L, i, j, k);
    return block.cell.template eval<double>(fx - Cell::shift, fy - Cell::shift, fz - Cell::shift) /
           kRawBound[int(Cell::type)];
}

// The same kernels compiled three times: for AVX-512 (16 floats a step, native 64-bit
// multiplies for the hashes), AVX2 (8) and baseline x86-64. All run the same IEEE operations in
// the same order (no FMA: -ffp-contract=off), so they give the same bits; tests compare them.
#define PARVO_NOISE_DISPATCH(name, attr)                                                             \
    attr void name(NoiseType t, const Lattice& L, const double* x, const double* y, const double* z, \
                   std::size_t n, float* out) {                                                      \
        switch (t) {                                                                                 \
            case NoiseType::trilinear: return batch<LinearCell>(L, x, y, z, n, out);                 \
            case NoiseType::triquadratic: return batch<QuadraticCell>(L, x, y, z, n, out);           \
            case NoiseType::tricubic: return batch<CubicCell>(L, x, y, z, n, out);                   \
            case NoiseType::gradient: return batch<GradientCell>(L, x, y, z, n, out);                \
        }                                                                                            \
    }
#if defined(__x86_64__)
PARVO_NOISE_DISPATCH(batch_avx512, __attribute__((target("avx512f,avx512dq,avx512vl,avx512bw"))))
PARVO_NOISE_DISPATCH(batch_avx2, __attribute__((target("avx2"))))
#endif
// Elsewhere (arm64) only the baseline, which the compiler vectorises for NEON.
PARVO_NOISE_DISPATCH(batch_base, )
#undef PARVO_NOISE_DISPATCH

// PARVO_NO_SIMD and PARVO_NO_AVX512 force the narrower paths (tests).
#if defined(__x86_64__)
bool avx2_available() {
    static const bool yes = __builtin_cpu_supports("avx2") && !std::getenv("PARVO_NO_SIMD");
    return yes;
}

bool avx512_available() {
    static const bool yes = avx2_available() && __builtin_cpu_supports("avx512f") &&
                            __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
                            __builtin_cpu_supports("avx512bw") && !std::getenv("PARVO_NO_AVX512");
    return yes;
}
#else
bool avx2_available() { return false; }
bool avx512_available() { return false; }
#endif

}  // namespace

std::atomic<bool> g_simd{true};

int simd_level() {
    if (!g_simd.load(std::memory_order_relaxed)) return 0;
    return avx512_available() ? 2 : avx2_available() ? 1 : 0;
}

}  // namespace detail

bool noise_simd(bool allow) {
    const bool was = detail::g_simd.exchange(allow) && detail::avx2_available();
    return was;
}

void noise(NoiseType type, const Lattice& l, const double* x, const double* y, const double* z, std::size_t n,
           float* out) {
    switch (detail::simd_level()) {
#if defined(__x86_64__)
        case 2: return detail::batch_avx512(type, l, x, y, z, n, out);
        case 1: return detail::batch_avx2(type, l, x, y, z, n, out);
#endif
        default: return detail::batch_base(type, l, x, y, z, n, out);
    }
}

float noise(NoiseType type, const Lattice& l, double x, double y, double z) {
    float out;
    noise(type, l, &x, &y, &z, 1, &out);
    return out;
}

double noise_reference(NoiseType type, const Lattice& l, double x, double y, double z) {
    using namespace detail;
    switch (type) {
        case NoiseType::trilinear: return reference<LinearCell>(l, x, y, z);
        case NoiseType::triquadratic: return reference<QuadraticCell>(l, x, y, z);
        case NoiseType::tricubic: return reference<CubicCell>(l, x, y, z);
        case NoiseType::gradient: return reference<GradientCell>(l, x, y, z);
    }
    return 0;
}

}  // namespace parvo
