// The inner loops of the table builder, one row at a time. Channel counts 1-4 are compile-time
// so the running row sums stay in registers; wider images use the generic loop.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace parvo::detail::kernels {

template <class F> inline void by_channels(int c, F&& f) {
    switch (c) {
        case 1: f.template operator()<1>(); break;
        case 2: f.template operator()<2>(); break;
        case 3: f.template operator()<3>(); break;
        case 4: f.template operator()<4>(); break;
        default: f.template operator()<0>(); break;
    }
}

// buf[x][ch] = sum over i <= x of buf[i][ch]. Doubles in a fixed order with short dependency
// chains: one channel in blocks of 8 (as float_row_c1_tail), four channels in pixel pairs.
template <class A> void row_prefix_inplace(A* buf, int w, int c) {
    if constexpr (std::is_floating_point_v<A>) {
        if (c == 1) {
            A carry = 0;
            for (int x = 0; x < w; x += 8) {
                A d[8], f[8];
                for (int k = 0; k < 8; ++k) d[k] = x + k < w ? buf[x + k] : A(0);
                for (int b = 0; b < 8; b += 4) {
                    const A e0 = d[b], e1 = d[b + 1] + d[b], e2 = d[b + 2] + d[b + 1], e3 = d[b + 3] + d[b + 2];
                    f[b] = e0, f[b + 1] = e1, f[b + 2] = e2 + e0, f[b + 3] = e3 + e1;
                }
                for (int k = 4; k < 8; ++k) f[k] += f[3];
                for (int k = 0; k < 8 && x + k < w; ++k) buf[x + k] = f[k] + carry;
                carry = f[7] + carry;
            }
            return;
        }
        if (c == 4) {
            A s[4] = {0, 0, 0, 0};
            for (int x = 0; x < w; x += 2)
                for (int ch = 0; ch < 4; ++ch) {
                    const std::size_t i = std::size_t(x) * 4 + ch;
                    const A p0 = buf[i], p1 = x + 1 < w ? buf[i + 4] : A(0);
                    buf[i] = s[ch] + p0;
                    s[ch] = s[ch] + (p0 + p1);
                    if (x + 1 < w) buf[i + 4] = s[ch];
                }
            return;
        }
    }
    for (int x = 1; x < w; ++x)
        for (int ch = 0; ch < c; ++ch) buf[std::size_t(x) * c + ch] += buf[std::size_t(x - 1) * c + ch];
}

// tot[i] += in[i] over one row of w*c values (modular for integer A).
template <class In, class A> void column_totals(const In* in, A* tot, int w, int c) {
    const std::size_t n = std::size_t(w) * c;
    for (std::size_t i = 0; i < n; ++i) tot[i] += A(in[i]);
}

// Column totals of float rows minus the offset, for a strip: rows in groups of g <= 4, each
// group's values combined as (d0 + d1) + (d2 + d3) (or (d0 + d1) + d2, d0 + d1, d0) before
// meeting the totals row, a quarter of the traffic. `x0` is the first value's index in the row
// (for its channel).
inline void float_totals_group(const float* r, std::size_t stride, int g, double* tot, std::size_t n, const double* off,
                               int c, std::size_t x0) {
    for (std::size_t x = 0; x < n; ++x) {
        const double o = off[(x0 + x) % std::size_t(c)];
        double t = double(r[x]) - o;
        if (g >= 2) t = t + (double(r[stride + x]) - o);
        if (g == 3) t = t + (double(r[2 * stride + x]) - o);
        if (g == 4) t = t + ((double(r[2 * stride + x]) - o) + (double(r[3 * stride + x]) - o));
        tot[x] += t;
    }
}
inline void float_totals(const float* in, std::size_t stride, int rows, double* tot, std::size_t n, const double* off, int c) {
    for (int y = 0; y < rows; y += 4)
        float_totals_group(in + std::size_t(y) * stride, stride, std::min(4, rows - y), tot, n, off, c, 0);
}

// One table row. s = running row sum; acc[i] = prev[i] + s (prev: the table row above); out,
// when given, gets a copy (the streaming case: prev and acc are then the same cached buffer).
// Integer words wrap modulo 2^bits, which keeps box sums exact.
template <class In, class A, class Word>
void sat_row_int(const In* in, const A* prev, A* acc, Word* out, int w, int c, const A* carry = nullptr) {
    by_channels(c, [&]<int C>() {
        const int cc = C ? C : c;  // compile-time for 1-4 channels: the running sums stay in registers
        A regs[C ? C : 1] = {};
        std::vector<A> heap(C ? 0 : std::size_t(c), A(0));
        A* s = C ? regs : heap.data();
        if (carry) std::copy(carry, carry + cc, s);  // the row's sum left of this band
        for (int x = 0; x < w; ++x)
            for (int ch = 0; ch < cc; ++ch) {
                const std::size_t i = std::size_t(x) * cc + ch;
                s[ch] += A(in[i]);
                acc[i] = prev[i] + s[ch];
                if (out) out[i] = Word(acc[i]);
            }
    });
}

// Float rows: values minus the offset, summed in double; acc[i] = prev[i] + s in double and
// out[i] = Word(acc[i]) when out is given (float32 tables keep acc as a double row). They track
// max |entry| (a NaN never replaces it: overflow shows as inf first) and sum |v - offset| in
// lanes. The 1- and 4-channel versions fix an order of additions that the AVX2 twins in
// sat_kernels_avx2.cpp reproduce exactly, so tables have the same bits on every x86-64.
inline void track_max(double* mx, double v) { *mx = v > *mx ? v : *mx; }

// One channel, blocks of 8: two 4-prefixes [d0, d0+d1, (d1+d2)+d0, (d2+d3)+(d0+d1)], the
// second plus the first's total, then the running carry. Padding with zeros changes nothing.
template <class In, class Word>
void float_row_c1_tail(const In* in, const double* prev, double* acc, Word* out, int w, double off, double carry,
                       double* mx, double* abs4) {
    for (int x = 0; x < w; x += 8) {
        double d[8], f[8];
        for (int k = 0; k < 8; ++k) {
            d[k] = x + k < w ? double(in[x + k]) - off : 0.0;
            if (x + k < w) abs4[k % 4] += std::abs(d[k]);
        }
        for (int b = 0; b < 8; b += 4) {
            const double e0 = d[b], e1 = d[b + 1] + d[b], e2 = d[b + 2] + d[b + 1], e3 = d[b + 3] + d[b + 2];
            f[b] = e0, f[b + 1] = e1, f[b + 2] = e2 + e0, f[b + 3] = e3 + e1;
        }
        for (int k = 4; k < 8; ++k) f[k] += f[3];
        for (int k = 0; k < 8 && x + k < w; ++k) {
            const double a = acc[x + k] = prev[x + k] + (f[k] + carry);
            track_max(mx, std::abs(a));
            if (out) out[x + k] = Word(a);
        }
        carry = f[7] + carry;
    }
}

// Four channels, pixels in pairs from an even x: s0 = s + p0, s = s + (p0 + p1). |v - offset|
// goes to lane (x % 4) * 4 + channel of 16, so the SIMD twins have no chain of additions there.
template <class In, class Word>
void float_row_c4_from(const In* in, const double* prev, double* acc, Word* out, int x, int w, const double* off,
                       double* s, double* mx, double* abs) {
    for (; x + 2 <= w; x += 2)
        for (int c = 0; c < 4; ++c) {
            const std::size_t i = std::size_t(x) * 4 + c;
            const double p0 = double(in[i]) - off[c], p1 = double(in[i + 4]) - off[c];
            abs[(x % 4) * 4 + c] += std::abs(p0);
            abs[(x % 4) * 4 + 4 + c] += std::abs(p1);
            const double s0 = s[c] + p0;
            s[c] = s[c] + (p0 + p1);
            const double a0 = acc[i] = prev[i] + s0;
            const double a1 = acc[i + 4] = prev[i + 4] + s[c];
            track_max(mx + c, std::abs(a0));
            track_max(mx + c, std::abs(a1));
            if (out) out[i] = Word(a0), out[i + 4] = Word(a1);
        }
    if (x < w)
        for (int c = 0; c < 4; ++c) {  // one last pixel
            const std::size_t i = std::size_t(x) * 4 + c;
            const double p = double(in[i]) - off[c];
            abs[(x % 4) * 4 + c] += std::abs(p);
            const double a = acc[i] = prev[i] + (s[c] + p);
            track_max(mx + c, std::abs(a));
            if (out) out[i] = Word(a);
        }
}
template <class In, class Word>
void float_row_c4(const In* in, const double* prev, double* acc, Word* out, int w, const double* off, double* mx,
                  double* abs) {
    double s[4] = {0, 0, 0, 0};
    float_row_c4_from(in, prev, acc, out, 0, w, off, s, mx, abs);
}

// Any other channel count: plain running sums.
template <class In, class Word>
void float_row_any(const In* in, const double* prev, double* acc, Word* out, int w, int c, const double* off,
                   double* mx, double* abs) {
    std::vector<double> s(std::size_t(c), 0.0);
    for (int x = 0; x < w; ++x)
        for (int ch = 0; ch < c; ++ch) {
            const std::size_t i = std::size_t(x) * c + ch;
            const double v = double(in[i]) - off[ch];
            abs[ch] += std::abs(v);
            s[ch] += v;
            const double a = acc[i] = prev[i] + s[ch];
            track_max(mx + ch, std::abs(a));
            if (out) out[i] = Word(a);
        }
}

// The AVX2 and AVX-512 twins exist on x86-64 only; elsewhere the scalar twins run (arm64's
// compiler vectorises them for NEON) and callers drop the calls with if constexpr (x86).
#if defined(__x86_64__)
inline constexpr bool x86 = true;
#else
inline constexpr bool x86 = false;
#endif

namespace avx2 {
bool available();  // the CPU has AVX2 (checked once), and PARVO_NO_SIMD is not set
void totals_u8_u32(const std::uint8_t* in, std::size_t stride, int rows, std::uint32_t* tot, std::size_t n);
void totals_f32(const float* in, std::size_t stride, int rows, double* tot, std::size_t n, const double* off, int c);
// Same contracts as the scalar twins; a non-null `out` is written with streaming stores.
void row_u8_u32_c1(const std::uint8_t* in, const std::uint32_t* prev, std::uint32_t* acc, std::uint32_t* out, int w,
                   std::uint32_t carry);
void row_u8_u32_c4(const std::uint8_t* in, const std::uint32_t* prev, std::uint32_t* acc, std::uint32_t* out, int w,
                   const std::uint32_t* carry);
template <class Word>
void row_f32_c1(const float* in, const double* prev, double* acc, Word* out, int w, double off, double* mx, double* abs4);
template <class Word>
void row_f32_c4(const float* in, const double* prev, double* acc, Word* out, int w, const double* off, double* mx,
                double* abs, bool stream);
}  // namespace avx2

namespace avx512 {
bool available();  // AVX-512 F+BW, and neither PARVO_NO_SIMD nor PARVO_NO_AVX512 set
void row_u8_u32_c1(const std::uint8_t* in, const std::uint32_t* prev, std::uint32_t* acc, std::uint32_t* out, int w,
                   std::uint32_t carry);
void totals_f32(const float* in, std::size_t stride, int rows, double* tot, std::size_t n, const double* off, int c);
template <class Word>
void row_f32_c4(const float* in, const double* prev, double* acc, Word* out, int w, const double* off, double* mx,
                double* abs, bool stream);
}  // namespace avx512

}  // namespace parvo::detail::kernels
