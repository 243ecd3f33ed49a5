// AVX2 horizontal pass of the resampler for 3 and 4 interleaved float channels: one pixel's
// channels sit in the lanes of a __m256d, so a tap is one multiply and one add for all channels
// (the scalar loop does them channel by channel). Same products, same order, no FMA: the output
// has the same bits with or without AVX2. This pass dominates wide kernels (Lanczos-3 built
// directly: 6·2^k taps per output at level k). Edge outputs gather their taps by index; the
// run of outputs between them reads its taps by offset from a row in double, and takes its
// ranges apart (by chunks where they tile): 20-25% less time than gathering every output, in a
// loop over the 12 levels of a 4096-pixel row.
//
// The target pragma comes after the includes and available(), as in sat_kernels_avx2.cpp.
#include "resample_internal.h"

#include <immintrin.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <vector>

namespace parvo::detail::simd {

bool available() {
    // Every AVX2 CPU has F16C (Haswell, Excavator and later); clang 14 cannot test "f16c".
    static const bool cpu = __builtin_cpu_supports("avx2");
    return cpu && !std::getenv("PARVO_NO_SIMD");  // the variable forces the scalar loop (tests)
}

}  // namespace parvo::detail::simd

// clang ignores the GCC pragma; its attribute pragma does the same for the functions below.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC target("avx2")
#endif

namespace parvo::detail::simd {

namespace {

// Three channels: the fourth lane is the next value in the row (the caller pads the row), never
// stored.
template <int NC> inline void store(float* o, __m128 v) {
    if constexpr (NC == 4) {
        _mm_storeu_ps(o, v);
    } else {
        _mm_storel_pi(reinterpret_cast<__m64*>(o), v);
        _mm_store_ss(o + 2, _mm_movehl_ps(v, v));
    }
}

// G outputs at a time: their sums are independent chains, so the adds' latency overlaps while
// each output still adds its taps in order.
template <int NC, int G>
void outputs(const float* in, const HorizontalTaps& h, int x, float* out, float* lo, float* hi) {
    const int taps = h.taps;
    const __m128 big = _mm_set1_ps(std::numeric_limits<float>::max());
    __m256d acc[G];
    __m128 l[G], u[G];
    for (int g = 0; g < G; ++g) acc[g] = _mm256_setzero_pd(), l[g] = big, u[g] = _mm_sub_ps(_mm_setzero_ps(), big);
    const std::size_t base = std::size_t(x) * taps;
    for (int t = 0; t < taps; ++t)
        for (int g = 0; g < G; ++g) {
            const std::size_t k = base + std::size_t(g) * taps + t;
            const __m128 p = _mm_loadu_ps(in + std::size_t(h.index[k]) * NC);
            acc[g] = _mm256_add_pd(acc[g], _mm256_mul_pd(_mm256_set1_pd(h.weight[k]), _mm256_cvtps_pd(p)));
            if (lo) {  // operand order as std::min(l, p) / std::max(l, p)
                const __m128 q = _mm_loadu_ps(in + std::size_t(h.range_index[k]) * NC);
                l[g] = _mm_min_ps(q, l[g]);
                u[g] = _mm_max_ps(q, u[g]);
            }
        }
    for (int g = 0; g < G; ++g) {
        const std::size_t o = std::size_t(x + g) * NC;
        store<NC>(out + o, _mm256_cvtpd_ps(acc[g]));
        if (lo) store<NC>(lo + o, l[g]), store<NC>(hi + o, u[g]);
    }
}

// The sums of G outputs of the run (HorizontalTaps::start), from a row converted to double once
// and read by offset: a tap is a load, a multiply and an add (outputs<> loads an index, converts
// the pixel for each of the ~6 outputs that read it, and takes the range in the same loop).
// Same products in the same order, so the same bits. `one_w`: the G outputs' weights are equal.
template <int NC, int G, bool one_w>
void run_sums(const double* d, const HorizontalTaps& h, int x, float* out) {
    const int taps = h.taps;
    __m256d acc[G];
    const double *p[G], *w[G];
    for (int g = 0; g < G; ++g) {
        acc[g] = _mm256_setzero_pd();
        p[g] = d + std::size_t(h.start[x + g]) * 4;
        w[g] = h.weight + std::size_t(x + g) * taps;
    }
    for (int t = 0; t < taps; ++t) {
        const __m256d w0 = _mm256_broadcast_sd(w[0] + t);
        for (int g = 0; g < G; ++g) {
            const __m256d wg = one_w ? w0 : _mm256_broadcast_sd(w[g] + t);
            acc[g] = _mm256_add_pd(acc[g], _mm256_mul_pd(wg, _mm256_loadu_pd(p[g] + 4 * t)));
        }
    }
    for (int g = 0; g < G; ++g) store<NC>(out + std::size_t(x + g) * NC, _mm256_cvtpd_ps(acc[g]));
}

// Outputs x .. x + G - 1 of the run, with one broadcast weight per tap when theirs are equal
// (the direct build's power-of-two levels: 8 outputs, 8 chains of adds in flight).
template <int NC, int G>
void sums(const double* d, const HorizontalTaps& h, int x, float* out) {
    bool one = true;
    for (int g = 1; g < G; ++g) one = one && h.same_weights[x + g];
    if (one) run_sums<NC, G, true>(d, h, x, out);
    else run_sums<NC, G, false>(d, h, x, out);
}

// The ranges of the run's outputs: min and max of the taps that count, in tap order (as
// outputs<>: of equal values, +0 and -0, the first stays). When every output's counting taps
// are `per` whole chunks of range_step pixels, consecutive outputs a chunk apart, each chunk's
// range is taken once and an output's is that of its chunks, in order: the same values, the
// same first-of-equals.
template <int NC>
void run_ranges(const float* in, const HorizontalTaps& h, int b, int e, float* lo, float* hi) {
    const __m128 big = _mm_set1_ps(std::numeric_limits<float>::max()), low = _mm_sub_ps(_mm_setzero_ps(), big);
    auto store_range = [&](int x, __m128 l, __m128 u) {
        store<NC>(lo + std::size_t(x) * NC, l), store<NC>(hi + std::size_t(x) * NC, u);
    };
    const int st = h.range_step;
    if (st == 0) {
        for (int x = b; x < e; ++x) {
            const float* q = in + std::size_t(h.start[x]) * NC;
            __m128 l = big, u = low;
            for (int t = h.first[x]; t <= h.last[x]; ++t) {
                const __m128 v = _mm_loadu_ps(q + std::size_t(t) * NC);
                l = _mm_min_ps(v, l), u = _mm_max_ps(v, u);
            }
            store_range(x, l, u);
        }
        return;
    }
    const int per = (h.last[b] - h.first[b] + 1) / st, chunks = e - b - 1 + per;
    const float* a = in + std::size_t(h.start[b] + h.first[b]) * NC;
    thread_local std::vector<float> cl, cu;  // 4 floats a chunk
    if (cl.size() < std::size_t(chunks) * 4) cl.resize(std::size_t(chunks) * 4), cu.resize(std::size_t(chunks) * 4);
    for (int c = 0; c < chunks; ++c) {
        __m128 l = big, u = low;
        for (int i = 0; i < st; ++i) {
            const __m128 v = _mm_loadu_ps(a + (std::size_t(c) * st + i) * NC);
            l = _mm_min_ps(v, l), u = _mm_max_ps(v, u);
        }
        _mm_storeu_ps(&cl[std::size_t(c) * 4], l), _mm_storeu_ps(&cu[std::size_t(c) * 4], u);
    }
    for (int x = b; x < e; ++x) {
        __m128 l = big, u = low;
        for (std::size_t j = std::size_t(x - b) * 4; j < std::size_t(x - b + per) * 4; j += 4)
            l = _mm_min_ps(_mm_loadu_ps(&cl[j]), l), u = _mm_max_ps(_mm_loadu_ps(&cu[j]), u);
        store_range(x, l, u);
    }
}

// The row's nw + 1 pixels (the last black) as four doubles each (three channels: the fourth
// lane is the next value, never stored), in a buffer kept per thread.
template <int NC>
const double* to_double(const float* in, int nw) {
    thread_local std::vector<double> d;
    const std::size_t n = std::size_t(nw) + 1;
    if (d.size() < n * 4) d.resize(n * 4);
    for (std::size_t i = 0; i < n; ++i) _mm256_storeu_pd(d.data() + i * 4, _mm256_cvtps_pd(_mm_loadu_ps(in + i * NC)));
    return d.data();
}

template <int NC>
void row(const float* in, const HorizontalTaps& h, int mw, float* out, float* lo, float* hi) {
    auto gathered = [&](int x, int x1) {
        for (; x + 4 <= x1; x += 4) outputs<NC, 4>(in, h, x, out, lo, hi);
        for (; x < x1; ++x) outputs<NC, 1>(in, h, x, out, lo, hi);
    };
    // The run trimmed to whole groups of four from a multiple of 4 (lone outputs are one chain
    // of adds, latency-bound): only the row's last mw % 4 outputs go one at a time.
    const int b = (std::min(h.run_begin, mw) + 3) / 4 * 4, e = b + std::max(0, std::min(h.run_end, mw) - b) / 4 * 4;
    if (e - b < 8) return gathered(0, mw);
    gathered(0, b);
    const double* d = to_double<NC>(in, h.nw);
    int x = b;
    for (; x + 8 <= e; x += 8) sums<NC, 8>(d, h, x, out);
    for (; x < e; x += 4) sums<NC, 4>(d, h, x, out);
    if (lo) run_ranges<NC>(in, h, b, e, lo, hi);
    gathered(e, mw);
}

}  // namespace

void filter_row_f32(const float* in, int nc, const HorizontalTaps& h, int mw, float* out, float* lo, float* hi) {
    if (nc == 3) row<3>(in, h, mw, out, lo, hi);
    else row<4>(in, h, mw, out, lo, hi);
}

}  // namespace parvo::detail::simd

#if defined(__clang__)
#pragma clang attribute pop
#endif
