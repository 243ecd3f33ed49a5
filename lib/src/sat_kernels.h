// The inner loops of the table builder, one row at a time. Channel counts 1-4 are compile-time
// so the running row sums stay in registers; wider images use the generic loop.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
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

// buf[x][ch] = sum over i <= x of buf[i][ch].
template <class A> void row_prefix_inplace(A* buf, int w, int c) {
    for (int x = 1; x < w; ++x)
        for (int ch = 0; ch < c; ++ch) buf[std::size_t(x) * c + ch] += buf[std::size_t(x - 1) * c + ch];
}

// tot[i] += in[i] over one row of w*c values (modular for integer A).
template <class In, class A> void column_totals(const In* in, A* tot, int w, int c) {
    const std::size_t n = std::size_t(w) * c;
    for (std::size_t i = 0; i < n; ++i) tot[i] += A(in[i]);
}

// tot[x][ch] += in[x][ch] - off[ch], in double.
template <class In> void column_totals_offset(const In* in, double* tot, int w, int c, const double* off) {
    by_channels(c, [&]<int C>() {
        const int cc = C ? C : c;
        for (int x = 0; x < w; ++x)
            for (int ch = 0; ch < cc; ++ch) {
                const std::size_t i = std::size_t(x) * cc + ch;
                tot[i] += double(in[i]) - off[ch];
            }
    });
}

// One table row: s = running row sum, acc = column accumulator (the previous table row),
// out = acc after adding s. Integer words wrap modulo 2^bits, which keeps box sums exact.
template <class In, class A, class Word> void sat_row_int(const In* in, A* acc, Word* out, int w, int c) {
    by_channels(c, [&]<int C>() {
        if constexpr (C > 0) {
            A s[C] = {};
            for (int x = 0; x < w; ++x)
                for (int ch = 0; ch < C; ++ch) {
                    const std::size_t i = std::size_t(x) * C + ch;
                    s[ch] += A(in[i]);
                    acc[i] += s[ch];
                    out[i] = Word(acc[i]);
                }
        } else {
            std::vector<A> s(std::size_t(c), A(0));
            for (int x = 0; x < w; ++x)
                for (int ch = 0; ch < c; ++ch) {
                    const std::size_t i = std::size_t(x) * c + ch;
                    s[ch] += A(in[i]);
                    acc[i] += s[ch];
                    out[i] = Word(acc[i]);
                }
        }
    });
}

// The float version: values minus the offset, summed in double, stored as Word (float or
// double); tracks max |entry| (NaN propagates to it) and sum |v - offset| per channel.
template <class In, class Word>
void sat_row_float(const In* in, double* acc, Word* out, int w, int c, const double* off, double* mx, double* abs) {
    by_channels(c, [&]<int C>() {
        constexpr int CS = C ? C : 1;
        const int cc = C ? C : c;
        for (int ch0 = 0; ch0 < cc; ch0 += CS) {
            double s[CS] = {}, m[CS] = {}, a[CS] = {}, o[CS];
            for (int k = 0; k < CS; ++k) o[k] = off[ch0 + k];
            for (int x = 0; x < w; ++x)
                for (int k = 0; k < CS; ++k) {
                    const std::size_t i = std::size_t(x) * cc + ch0 + k;
                    const double v = double(in[i]) - o[k];
                    s[k] += v;
                    a[k] += std::abs(v);
                    acc[i] += s[k];
                    const double t = std::abs(acc[i]);
                    m[k] = (t > m[k] || t != t) ? t : m[k];
                    out[i] = Word(acc[i]);
                }
            for (int k = 0; k < CS; ++k) {
                mx[ch0 + k] = (m[k] > mx[ch0 + k] || m[k] != m[k]) ? m[k] : mx[ch0 + k];
                abs[ch0 + k] += a[k];
            }
        }
    });
}

}  // namespace parvo::detail::kernels
