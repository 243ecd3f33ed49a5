// Higher-order filters by repeated integration (Heckbert 1986).
//
// The order-n table is the n-fold discrete prefix sum T_n (T_n(k) = sum_{k' <= k} T_{n-1}(k')).
// Those numbers are exactly the B-spline coefficients of the n-fold integral I_n of the
// box-reconstructed texture: I_n(x) = sum_k T_n(k+1) B^n(x - k), B^n the uniform degree-n
// B-spline (differentiating a spline of coefficients c gives coefficients c_k - c_{k-1}). So
// I_n is known exactly at every real x from n+1 entries, and an order-m B-spline filter of
// box width h is the m-th central difference (1/h^m) sum_j (-1)^j C(m,j) I_m(c + (m/2 - j) h).
//
// The entries are huge (an 8-bit 4096² order-2 table needs 54 bits) and the filter is their
// small difference. Before any floating point, the local Newton polynomial through the first
// m stencil entries is subtracted in modular integers: the filter annihilates polynomials of
// degree < m, and what remains is a local m-fold sum over the stencil only. Edges: entries
// beyond the table follow from the extended texture (black, clamp, periodic) as integer
// combinations of entries inside it.
#include "sat_internal.h"

#include <parvo/error.h>

#include <tbb/parallel_for.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace parvo {
namespace detail {

void integrate_repeatedly(SatData& d) {
    with_word(d.storage, [&]<class W>() {
        if constexpr (!std::is_floating_point_v<W>) {
            const std::size_t n = d.row_words();
            const int c = d.c;
            for (int k = 1; k < d.order; ++k) {
                tbb::parallel_for(0, d.h + 1, [&](int y) {
                    W* r = d.row<W>(y);
                    for (std::size_t i = std::size_t(c); i < n; ++i) r[i] += r[i - std::size_t(c)];
                });
                const std::size_t block = 4096;
                tbb::parallel_for(std::size_t(0), (n + block - 1) / block, [&](std::size_t b) {
                    const std::size_t i0 = b * block, i1 = std::min(n, i0 + block);
                    for (int y = 1; y <= d.h; ++y) {
                        W* r = d.row<W>(y);
                        const W* p = d.row<W>(y - 1);
                        for (std::size_t i = i0; i < i1; ++i) r[i] += p[i];
                    }
                });
            }
        }
    });
}

namespace {

// B-spline weights of degree m at fraction t for the m+1 coefficients left to right.
void bspline_weights(int m, long double t, long double* w) {
    const long double s = 1 - t;
    switch (m) {
        case 1: w[0] = s, w[1] = t; break;
        case 2: w[0] = s * s / 2, w[1] = (-2 * t * t + 2 * t + 1) / 2, w[2] = t * t / 2; break;
        default:
            w[0] = s * s * s / 6, w[1] = (3 * t * t * t - 6 * t * t + 4) / 6;
            w[2] = (-3 * t * t * t + 3 * t * t + 3 * t + 1) / 6, w[3] = t * t * t / 6;
    }
}

// An integer combination of table entries along one axis: sum coef * T_n(index).
template <class W> struct Comb {
    std::vector<std::pair<long, W>> terms;
    void add(long i, W c) {
        if (i <= 0 || c == W(0)) return;  // T_n(k <= 0) = 0 inside the image
        for (auto& t : terms)
            if (t.first == i) {
                t.second += c;
                return;
            }
        terms.emplace_back(i, c);
    }
    void add(const Comb& o, W c) {
        for (const auto& t : o.terms) add(t.first, W(t.second * c));
    }
};

// One axis of a query: the stencil (logical T_m indices with real weights) and, for each
// stencil index, the localised entry as an integer combination of in-range T_n entries.
template <class W> struct AxisStencil {
    std::vector<long> index;
    std::vector<long double> weight, weight_abs;  // weight_abs: sum of |terms|, for the bound
    long double reach = 0;                          // largest |evaluation point|
    std::vector<Comb<W>> local;
};

template <class W> Comb<W> backward(long N, int r) {  // the r-th backward difference at N
    Comb<W> c;
    for (int q = 0; q <= r; ++q) c.add(N - q, W(((q & 1) ? -1 : 1) * binom(r, q)));
    return c;
}

// T_n of the extended texture at logical index k (any k for black/clamp, k >= 0 periodic).
template <class W> Comb<W> extended(long k, long N, int n, WrapMode mode) {
    Comb<W> out;
    if (k >= 0 && k <= N) {
        out.add(k, W(1));
        return out;
    }
    auto black_beyond = [&](long dd, W scale) {  // black extension at N + dd, times scale
        for (int r = 0; r < n; ++r) out.add(backward<W>(N, r), W(W(binom(dd + r - 1, r)) * scale));
    };
    if (mode == WrapMode::black) {
        if (k > N) black_beyond(k - N, W(1));
    } else if (mode == WrapMode::clamp) {
        if (k > N) {
            black_beyond(k - N, W(1));
            out.add(backward<W>(N, n), W(binom(k - N + n - 1, n)));  // the edge texel, repeated
        } else {
            out.add(1, W(binom(k + n - 1, n)));  // T_n(1) is the first texel
        }
    } else {  // periodic, k > N: the partial period plus every whole period's black tail
        const long q = k / N, r = k - q * N;
        out.add(r, W(1));
        for (long p = 1; p <= q; ++p) black_beyond((p - 1) * N + r, W(1));
    }
    return out;
}

template <class W>
AxisStencil<W> make_axis(const SatData& d, int m, double centre, double width, long N, WrapMode mode) {
    const int n = d.order;
    long double c = centre;
    const long double h = width;
    // Periodic: move the centre by whole periods so every needed entry has index >= 0.
    const long kmin0 = long(std::floor(c - 0.5L * m * h)) - m + 1 - (n - m);
    if (mode == WrapMode::periodic && (kmin0 < 0 || kmin0 >= N))
        c -= (long double)((kmin0 >= 0 ? kmin0 / N : -((-kmin0 + N - 1) / N)) * N);
    AxisStencil<W> a;
    const long double scale = 1.0L / std::pow(h, (long double)m);
    for (int j = 0; j <= m; ++j) {
        const long double p = c + (0.5L * m - j) * h;  // long double: the weights must annihilate
        const long i = long(std::floor(p));            // low-degree polynomials to ~2^-64
        long double bw[4];
        bspline_weights(m, p - (long double)i, bw);
        a.reach = std::max(a.reach, std::abs(p));
        const long double aj = ((j & 1) ? -1.0L : 1.0L) * (long double)binom(m, j) * scale;
        for (int s = 0; s <= m; ++s) {
            const long k = i - m + 1 + s;
            auto it = std::find(a.index.begin(), a.index.end(), k);
            if (it == a.index.end()) {
                a.index.push_back(k);
                a.weight.push_back(aj * bw[s]);
                a.weight_abs.push_back(std::abs(aj * bw[s]));
            } else {
                a.weight[std::size_t(it - a.index.begin())] += aj * bw[s];
                a.weight_abs[std::size_t(it - a.index.begin())] += std::abs(aj * bw[s]);
            }
        }
    }
    // T_m(k) = (n-m)-th backward difference of T_n, then the extension.
    auto entry_m = [&](long k) {
        Comb<W> e;
        for (int q = 0; q <= n - m; ++q)
            e.add(extended<W>(k - q, N, n, mode), W(((q & 1) ? -1 : 1) * binom(n - m, q)));
        return e;
    };
    const long b = *std::min_element(a.index.begin(), a.index.end());
    std::vector<Comb<W>> base;  // T_m(b), ..., T_m(b+m-1)
    for (int q = 0; q < m; ++q) base.push_back(entry_m(b + q));
    for (long k : a.index) {
        Comb<W> loc = entry_m(k);
        // minus sum_{r<m} C(k-b, r) Delta^r T_m(b), Delta^r T(b) = sum_q (-1)^(r-q) C(r,q) T(b+q)
        for (int r = 0; r < m; ++r)
            for (int q = 0; q <= r; ++q)
                loc.add(base[std::size_t(q)], W(-W(binom(k - b, r)) * W((((r - q) & 1) ? -1 : 1) * binom(r, q))));
        a.local.push_back(std::move(loc));
    }
    return a;
}

// W: the table's word; A: the arithmetic, W itself or uint64_t when every localised value of
// this query fits 63 bits (the low words of a 128-bit table are then enough: the sums are exact
// modulo 2^64, and small).
template <class W, class A>
void bspline_query(const SatData& d, int m, Vec2 c, Vec2 h, Wrap wrap, double* out, double* err) {
    const AxisStencil<A> ax = make_axis<A>(d, m, c.x, h.x, d.w, wrap.s);
    const AxisStencil<A> ay = make_axis<A>(d, m, c.y, h.y, d.h, wrap.t);
    std::vector<long> ys;
    std::vector<std::vector<std::pair<std::size_t, A>>> yterms(ay.local.size());  // (slot in ys, coef)
    for (std::size_t ky = 0; ky < ay.local.size(); ++ky)
        for (const auto& t : ay.local[ky].terms) {
            auto it = std::find(ys.begin(), ys.end(), t.first);
            if (it == ys.end()) it = ys.insert(ys.end(), t.first);
            yterms[ky].emplace_back(std::size_t(it - ys.begin()), t.second);
        }
    using Signed = std::conditional_t<sizeof(A) == 16, i128, std::make_signed_t<A>>;
    const int nc = d.c;
    std::vector<A> v(ys.size() * std::size_t(nc));
    std::vector<long double> total(std::size_t(nc), 0.0L), mag(std::size_t(nc), 0.0L);
    for (std::size_t kx = 0; kx < ax.index.size(); ++kx) {
        // v[y][ch] = the localised x-combination at every needed row, all channels at once
        std::fill(v.begin(), v.end(), A(0));
        for (std::size_t yi = 0; yi < ys.size(); ++yi) {
            const W* row = d.row<W>(int(ys[yi]));
            A* vy = v.data() + yi * nc;
            for (const auto& t : ax.local[kx].terms) {
                const W* e = row + std::size_t(t.first) * nc;
                for (int ch = 0; ch < nc; ++ch) vy[ch] += t.second * A(e[ch]);
            }
        }
        for (std::size_t ky = 0; ky < ay.index.size(); ++ky) {
            const long double w = ax.weight[kx] * ay.weight[ky], wa = ax.weight_abs[kx] * ay.weight_abs[ky];
            for (int ch = 0; ch < nc; ++ch) {
                A s = 0;
                for (const auto& [slot, coef] : yterms[ky]) s += coef * v[slot * nc + ch];
                const long double x = (long double)static_cast<Signed>(s);
                total[std::size_t(ch)] += w * x;
                mag[std::size_t(ch)] += wa * std::abs(x);
            }
        }
    }
    // Weights carry ~8 roundings of 2^-64 plus the evaluation points' own (|p| 2^-64, and the
    // B-spline slope is <= 1); the sum adds one per term; the result and the scaling to value
    // units a few of 2^-53 (the reference is rounded too).
    const long double eps = 0x1p-61L * (2 + ax.reach + ay.reach) + 0x1p-64L * (ax.index.size() * ay.index.size());
    for (int ch = 0; ch < nc; ++ch) {
        out[ch] = double(total[std::size_t(ch)]) * d.unit;
        if (err)
            err[ch] = double(mag[std::size_t(ch)] * eps + std::abs(total[std::size_t(ch)]) * 0x1p-51L) * d.unit +
                      (d.is_signed && !d.lossless ? 0.5 * d.unit : 0.0);
    }
}

}  // namespace
}  // namespace detail

void Sat::bspline_average(int m, Vec2 centre, Vec2 width, Wrap wrap, double* out, double* err) const {
    using namespace detail;
    const auto& d = *d_;
    if (m < 1 || m > d.order)
        throw UsageError(fmt::format("a B-spline of order {} needs a table of order >= {} (this one: {})", m, m, d.order));
    if (m == 1) {
        const double hx = std::abs(width.x) / 2, hy = std::abs(width.y) / 2;
        box_average(centre.x - hx, centre.y - hy, centre.x + hx, centre.y + hy, wrap, out, err);
        return;
    }
    const double hmax = std::max(d.w, d.h);
    const double hx = std::clamp(std::abs(width.x), 1.0 / 64, hmax), hy = std::clamp(std::abs(width.y), 1.0 / 64, hmax);
    if (wrap.s == WrapMode::mirror || wrap.t == WrapMode::mirror)
        throw UsageError("mirror wrap is not available for order 2 and 3 filters (use clamp or periodic)");
    if (!(std::isfinite(centre.x) && std::isfinite(centre.y) && std::isfinite(width.x) && std::isfinite(width.y))) {
        for (int ch = 0; ch < d.c; ++ch) {
            out[ch] = std::numeric_limits<double>::quiet_NaN();
            if (err) err[ch] = std::numeric_limits<double>::infinity();
        }
        return;
    }
    const Vec2 c{std::clamp(centre.x, -1e12, 1e12), std::clamp(centre.y, -1e12, 1e12)};
    // Bits the localised values of this query need (sat_build.cpp's bound, for these widths).
    auto span = [&](double hw) { return std::log2(std::max(1.0, double(binom(std::int64_t(m * hw + 2 * m + 1), m)))); };
    const bool narrow = std::log2(std::max(1.0, d.max_code)) + span(hx) + span(hy) + 1 < 63;
    with_word(d.storage, [&]<class W>() {
        if constexpr (std::is_same_v<W, u128>) {
            if (narrow) return bspline_query<W, std::uint64_t>(d, m, c, {hx, hy}, wrap, out, err);
        }
        if constexpr (!std::is_floating_point_v<W>) bspline_query<W, W>(d, m, c, {hx, hy}, wrap, out, err);
    });
}

}  // namespace parvo
