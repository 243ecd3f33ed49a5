// Box queries on a summed-area table: integer and fractional corners, every wrap mode.
//
// Along one axis, the texels a box covers form a measure: a signed, weighted sum of prefixes
// [0, p) of the table (p in [0, n]). The wrap mode only changes which prefixes: a periodic
// prefix [0, x) is floor(x/n) whole rows plus [0, x mod n); a clamped one beyond the edge adds
// copies of the edge texel. A box sum is then sum_p sum_q wx(p) wy(q) T(p, q), done in the
// table's own arithmetic: modular integers stay exact however the corners wrapped.
#include "sat_internal.h"

#include <parvo/error.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace parvo {
namespace detail {
namespace {

constexpr int kMaxPts = 24;
constexpr long kMaxCoord = 1L << 40;  // coordinates are clamped here: weights stay in int64

long floor_div(long a, long b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0))); }

struct Axis {
    int np = 0, nm = 0;
    long pt[kMaxPts];
    std::int64_t w[3][kMaxPts];
    double coef[3] = {0, 0, 0};
    std::int64_t count[3] = {0, 0, 0};  // texels each measure covers (with multiplicity)

    void add(int m, long p, std::int64_t wt) {
        if (wt == 0 || p == 0) return;  // T(0, .) = 0
        int i = 0;
        while (i < np && pt[i] != p) ++i;
        if (i == np) {
            pt[np++] = p;
            w[0][i] = w[1][i] = w[2][i] = 0;
        }
        w[m][i] += wt;
        count[m] += wt * p;
    }
    // Adds sign * (texels [0, x) of the extended line) to measure m.
    void prefix(int m, long x, long n, WrapMode mode, int sign) {
        switch (mode) {
            case WrapMode::black: add(m, std::clamp(x, 0L, n), sign); break;
            case WrapMode::clamp:
                if (x < 0) {
                    add(m, 1, sign * x);
                } else if (x > n) {
                    add(m, n, sign * (1 + (x - n)));
                    add(m, n - 1, -sign * (x - n));
                } else {
                    add(m, x, sign);
                }
                break;
            case WrapMode::periodic: {
                const long q = floor_div(x, n);
                add(m, n, sign * q);
                add(m, x - q * n, sign);
                break;
            }
            case WrapMode::mirror: {
                const long q = floor_div(x, 2 * n), r = x - q * 2 * n;
                if (r <= n) {
                    add(m, n, sign * 2 * q);
                    add(m, r, sign);
                } else {
                    add(m, n, sign * (2 * q + 2));
                    add(m, 2 * n - r, -sign);
                }
                break;
            }
        }
    }
    void span(int m, long a, long b, long n, WrapMode mode, double c) {  // texels [a, b)
        prefix(m, b, n, mode, 1);
        prefix(m, a, n, mode, -1);
        coef[m] = c;
        nm = std::max(nm, m + 1);
    }
};

// [x0, x1] as up to three non-negative measures: the partial first texel, the whole texels,
// the partial last texel, each with its (non-negative) weight; divided by the length if asked.
void real_axis(Axis& a, double x0, double x1, long n, WrapMode mode, bool average) {
    if (x1 < x0) std::swap(x0, x1);
    x0 = std::clamp(x0, -double(kMaxCoord), double(kMaxCoord));
    x1 = std::clamp(x1, -double(kMaxCoord), double(kMaxCoord));
    const long i0 = long(std::floor(x0)), i1 = long(std::floor(x1));
    const double len = x1 - x0;
    if (i0 == i1 || len <= 0) {
        a.span(0, i0, i0 + 1, n, mode, average ? 1.0 : len);  // inside one texel (or a point)
        return;
    }
    const double s = average ? 1.0 / len : 1.0;
    a.span(0, i0, i0 + 1, n, mode, (double(i0 + 1) - x0) * s);
    a.span(1, i0 + 1, i1, n, mode, s);
    if (x1 > double(i1)) a.span(2, i1, i1 + 1, n, mode, (x1 - double(i1)) * s);
}

void int_axis(Axis& a, long x0, long x1, long n, WrapMode mode) {
    if (x1 < x0) std::swap(x0, x1);
    a.span(0, std::clamp(x0, -kMaxCoord, kMaxCoord), std::clamp(x1, -kMaxCoord, kMaxCoord), n, mode, 1.0);
}

// Order-1 entry T1(x, y) from an order-n table: (n-1)-th backward differences in x and y.
template <class W> inline Sum<W> t1(const SatData& d, long x, long y, int ch) {
    if (d.order == 1) return Sum<W>(d.row<W>(int(y))[std::size_t(x) * d.c + ch]);
    static constexpr int pascal[3][3] = {{1, 0, 0}, {1, 1, 0}, {1, 2, 1}};
    const int k = d.order - 1;
    Sum<W> s = 0;
    for (int p = 0; p <= k; ++p)
        for (int q = 0; q <= k; ++q) {
            if (x - p <= 0 || y - q <= 0) continue;
            const Sum<W> v = Sum<W>(d.row<W>(int(y - q))[std::size_t(x - p) * d.c + ch]);
            const Sum<W> wgt = Sum<W>(pascal[k][p] * pascal[k][q]);
            s = ((p + q) & 1) ? s - wgt * v : s + wgt * v;
        }
    return s;
}

// sum_ab coef_a coef_b S_ab per channel (plus the offset), and the error bound.
template <class W>
void eval(const SatData& d, const Axis& ax, const Axis& ay, double* out, double* err) {
    using S = Sum<W>;
    const double max_area = double(d.max_exact_area());
    for (int ch = 0; ch < d.c; ++ch) {
        S g[kMaxPts][kMaxPts];
        double ebound = 0;
        for (int i = 0; i < ax.np; ++i)
            for (int j = 0; j < ay.np; ++j) g[i][j] = t1<W>(d, ax.pt[i], ay.pt[j], ch);
        double total = 0, mag = 0;
        for (int a = 0; a < ax.nm; ++a) {
            if (ax.coef[a] == 0) continue;
            S u[kMaxPts];
            for (int j = 0; j < ay.np; ++j) {
                u[j] = 0;
                for (int i = 0; i < ax.np; ++i) u[j] += S(ax.w[a][i]) * g[i][j];
            }
            for (int b = 0; b < ay.nm; ++b) {
                if (ay.coef[b] == 0) continue;
                S s = 0;
                for (int j = 0; j < ay.np; ++j) s += S(ay.w[b][j]) * u[j];
                const double cw = ax.coef[a] * ay.coef[b];
                const double v = to_real(s, d.is_signed) * (std::is_floating_point_v<S> ? 1.0 : d.unit);
                total += cw * v;
                mag += std::abs(cw * v);
                if (!err) continue;
                const double cells = double(ax.count[a]) * double(ay.count[b]);
                if (is_exact(d.storage)) {
                    if (cells > max_area) ebound = std::numeric_limits<double>::infinity();
                    if (d.is_signed && !d.lossless) ebound += std::abs(cw) * cells * d.unit * 0.5;  // fixed-point rounding
                } else {
                    double e = 0;
                    for (int i = 0; i < ax.np; ++i)
                        for (int j = 0; j < ay.np; ++j) {
                            const double wij = std::abs(double(ax.w[a][i]) * double(ay.w[b][j]));
                            if (wij == 0) continue;
                            double ej = d.accumulation_error(ch);
                            if (d.storage == SatStorage::float32) ej += 0x1p-24 * std::abs(double(g[i][j]));
                            e += wij * ej;
                        }
                    ebound += std::abs(cw) * e;
                }
            }
        }
        // The offset enters wherever the wrapped box covers texels (not black outside).
        double area = 0;
        for (int a = 0; a < ax.nm; ++a)
            for (int b = 0; b < ay.nm; ++b) area += ax.coef[a] * ay.coef[b] * double(ax.count[a]) * double(ay.count[b]);
        out[ch] = total + d.offset[ch] * area;
        if (err) err[ch] = ebound + 0x1p-50 * (mag + std::abs(d.offset[ch] * area));
    }
}

void eval_any(const SatData& d, const Axis& ax, const Axis& ay, double* out, double* err) {
    with_word(d.storage, [&]<class W>() { eval<W>(d, ax, ay, out, err); });
}

}  // namespace

// The common case of the quad integrator's strips: a box inside an order-1 table, four
// entries per channel, the same result and bound as eval.
template <class W> void rect_inside(const SatData& d, long x0, long y0, long x1, long y1, double* out, double* err) {
    using S = Sum<W>;
    const W* r0 = d.row<W>(int(y0));
    const W* r1 = d.row<W>(int(y1));
    const std::size_t a = std::size_t(x0) * d.c, b = std::size_t(x1) * d.c;
    const double cells = double(x1 - x0) * double(y1 - y0);
    for (int ch = 0; ch < d.c; ++ch) {
        const S t00 = S(r0[a + ch]), t01 = S(r0[b + ch]), t10 = S(r1[a + ch]), t11 = S(r1[b + ch]);
        const S s = t11 - t01 - t10 + t00;
        const double v = to_real(s, d.is_signed) * (std::is_floating_point_v<S> ? 1.0 : d.unit);
        out[ch] = v + d.offset[ch] * cells;
        if (!err) continue;
        double e = 0;
        if (is_exact(d.storage)) {
            if (cells > double(d.max_exact_area())) e = std::numeric_limits<double>::infinity();
            if (d.is_signed && !d.lossless) e += cells * d.unit * 0.5;
        } else {
            e = 4 * d.accumulation_error(ch);
            if (d.storage == SatStorage::float32)
                e += 0x1p-24 * (std::abs(double(t00)) + std::abs(double(t01)) + std::abs(double(t10)) + std::abs(double(t11)));
        }
        err[ch] = e + 0x1p-50 * (std::abs(v) + std::abs(d.offset[ch] * cells));
    }
}

// The sampler's common case: a fractional box inside an order-1 table, no bound asked. The same
// measures as real_axis (partial first texel, whole texels, partial last) from the 4x4 entries
// at i0, i0+1, i1, i1+1 of each axis, each measure's difference taken before its weight.
template <class W> void box_inside(const SatData& d, double x0, double y0, double x1, double y1, double* out) {
    using S = Sum<W>;
    struct Measures {
        long lo[3], hi[3];
        double coef[3];
        int n;
    };
    auto axis = [](double a, double b) {
        Measures m{};
        const long i0 = long(a), i1 = long(b);  // a, b >= 0: truncation is the floor
        const double len = b - a;
        if (i0 == i1 || len <= 0) {
            m.lo[0] = i0, m.hi[0] = i0 + 1, m.coef[0] = 1, m.n = 1;
            return m;
        }
        m.lo[0] = i0, m.hi[0] = i0 + 1, m.coef[0] = (double(i0 + 1) - a) / len;
        m.lo[1] = i0 + 1, m.hi[1] = i1, m.coef[1] = 1 / len;
        m.lo[2] = i1, m.hi[2] = i1 + 1, m.coef[2] = (b - double(i1)) / len;
        m.n = b > double(i1) ? 3 : 2;
        return m;
    };
    const Measures mx = axis(x0, x1), my = axis(y0, y1);
    const double scale = std::is_floating_point_v<S> ? 1.0 : d.unit;
    for (int ch = 0; ch < d.c; ++ch) {
        double total = 0;
        for (int b = 0; b < my.n; ++b) {
            const W* r0 = d.row<W>(int(my.lo[b]));
            const W* r1 = d.row<W>(int(my.hi[b]));
            for (int a = 0; a < mx.n; ++a) {
                const std::size_t p = std::size_t(mx.lo[a]) * d.c + ch, q = std::size_t(mx.hi[a]) * d.c + ch;
                const S v = S(r1[q]) - S(r1[p]) - S(r0[q]) + S(r0[p]);
                total += mx.coef[a] * my.coef[b] * (to_real(v, d.is_signed) * scale);
            }
        }
        out[ch] = total + d.offset[ch];  // the measures' weights sum to one: an average
    }
}

void rect_sum(const SatData& d, long x0, long y0, long x1, long y1, Wrap wrap, double* out, double* err) {
    if (d.order == 1 && x0 >= 0 && y0 >= 0 && x0 <= x1 && y0 <= y1 && x1 <= d.w && y1 <= d.h) {
        with_word(d.storage, [&]<class W>() { rect_inside<W>(d, x0, y0, x1, y1, out, err); });
        return;
    }
    Axis ax, ay;
    int_axis(ax, x0, x1, d.w, wrap.s);
    int_axis(ay, y0, y1, d.h, wrap.t);
    eval_any(d, ax, ay, out, err);
}

void box_integral(const SatData& d, double x0, double y0, double x1, double y1, Wrap wrap, double* out,
                  double* err) {
    Axis ax, ay;
    real_axis(ax, x0, x1, d.w, wrap.s, false);
    real_axis(ay, y0, y1, d.h, wrap.t, false);
    eval_any(d, ax, ay, out, err);
}

}  // namespace detail

void Sat::box_sum(long x0, long y0, long x1, long y1, Wrap wrap, double* out, double* err) const {
    detail::rect_sum(*d_, x0, y0, x1, y1, wrap, out, err);
}

void Sat::box_sum_codes(long x0, long y0, long x1, long y1, Wrap wrap, __int128* out) const {
    using namespace detail;
    if (!is_exact(d_->storage)) throw Error("box_sum_codes needs exact storage, not " + std::string(to_string(d_->storage)));
    Axis ax, ay;
    int_axis(ax, x0, x1, d_->w, wrap.s);
    int_axis(ay, y0, y1, d_->h, wrap.t);
    with_word(d_->storage, [&]<class W>() {
        if constexpr (!std::is_floating_point_v<W>) {
            for (int ch = 0; ch < d_->c; ++ch) {
                W s = 0;
                for (int i = 0; i < ax.np; ++i)
                    for (int j = 0; j < ay.np; ++j)
                        s += W(ax.w[0][i]) * W(ay.w[0][j]) * t1<W>(*d_, ax.pt[i], ay.pt[j], ch);
                using Signed = std::conditional_t<sizeof(W) == 16, i128, std::make_signed_t<W>>;
                out[ch] = d_->is_signed ? i128(static_cast<Signed>(s)) : i128(s);
            }
        }
    });
}

void Sat::box_average(double x0, double y0, double x1, double y1, Wrap wrap, double* out, double* err) const {
    using namespace detail;
    if (x1 < x0) std::swap(x0, x1);
    if (y1 < y0) std::swap(y0, y1);
    if (!err && d_->order == 1 && x0 >= 0 && y0 >= 0 && x1 < d_->w && y1 < d_->h) {  // also false for NaN
        with_word(d_->storage, [&]<class W>() { box_inside<W>(*d_, x0, y0, x1, y1, out); });
        return;
    }
    if (!(std::isfinite(x0) && std::isfinite(y0) && std::isfinite(x1) && std::isfinite(y1))) {
        for (int ch = 0; ch < d_->c; ++ch) {
            out[ch] = std::numeric_limits<double>::quiet_NaN();
            if (err) err[ch] = std::numeric_limits<double>::infinity();
        }
        return;
    }
    Axis ax, ay;
    real_axis(ax, x0, x1, d_->w, wrap.s, true);
    real_axis(ay, y0, y1, d_->h, wrap.t, true);
    eval_any(*d_, ax, ay, out, err);
}

}  // namespace parvo
