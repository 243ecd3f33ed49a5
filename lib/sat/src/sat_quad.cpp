// The average over an arbitrary quadrilateral footprint, exactly, by Green's theorem.
//
// With P(x,y) = integral of f from ox to x along the row, the area integral is the boundary
// integral of P dy. Within one texel row P is piecewise linear in x (knots at integers), so an
// edge cut at every integer x and y crossing integrates in closed form: each piece needs a
// row strip sum [ox, i) and one texel. Shallow edges would cross many columns per row, so they
// use the same identity turned by 90 degrees: P dy = dPhi - Q dx, with Q the column integral
// and Phi(x,y) the box integral from (ox, oy), both again strip sums. Cost: O(perimeter).
#include "sat_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace parvo {
namespace {

constexpr double kMaxCrossings = double(1 << 22);  // beyond: bounding box, flagged inexact

struct Integrator {
    const detail::SatData& d;
    Wrap wrap;
    long ox, oy;
    std::vector<double> tmp, tmp_err, acc, acc_err;
    double mag = 0;

    Integrator(const detail::SatData& data, Wrap w, long x, long y)
        : d(data), wrap(w), ox(x), oy(y), tmp(std::size_t(d.c)), tmp_err(std::size_t(d.c)),
          acc(std::size_t(d.c), 0.0), acc_err(std::size_t(d.c), 0.0) {}

    // acc += weight * rect [x0,x1)x[y0,y1)
    void add_rect(double weight, long x0, long y0, long x1, long y1) {
        if (weight == 0 || x0 == x1 || y0 == y1) return;
        detail::rect_sum(d, x0, y0, x1, y1, wrap, tmp.data(), tmp_err.data());
        accumulate(weight);
    }
    void add_box(double weight, double x1, double y1) {  // weight * Phi(x1, y1)
        if (weight == 0) return;
        detail::box_integral(d, double(ox), double(oy), x1, y1, wrap, tmp.data(), tmp_err.data());
        accumulate(weight);
    }
    void accumulate(double weight) {
        for (int ch = 0; ch < d.c; ++ch) {
            acc[ch] += weight * tmp[ch];
            acc_err[ch] += std::abs(weight) * tmp_err[ch];
            mag = std::max(mag, std::abs(weight * tmp[ch]));
        }
    }

    // Boundary integral of P dy along a -> b.
    void edge(Vec2 a, Vec2 b) {
        const double dx = b.x - a.x, dy = b.y - a.y;
        if (dy == 0) return;
        const bool steep = std::abs(dx) <= std::abs(dy);
        if (!steep) {
            add_box(1.0, b.x, b.y);
            add_box(-1.0, a.x, a.y);
        }
        // Parameters where the edge crosses an integer x or y, in order.
        std::vector<double> ts = {0.0, 1.0};
        auto crossings = [&](double p0, double dp) {
            if (dp == 0) return;
            const double lo = std::min(p0, p0 + dp), hi = std::max(p0, p0 + dp);
            for (double k = std::floor(lo) + 1; k < hi; k += 1) ts.push_back((k - p0) / dp);
        };
        crossings(a.x, dx);
        crossings(a.y, dy);
        std::sort(ts.begin(), ts.end());
        for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
            const double t0 = ts[k], t1 = ts[k + 1];
            if (t1 <= t0) continue;
            const double x0 = a.x + t0 * dx, y0 = a.y + t0 * dy, x1 = a.x + t1 * dx, y1 = a.y + t1 * dy;
            const double mx = 0.5 * (x0 + x1), my = 0.5 * (y0 + y1);
            const long i = long(std::floor(mx)), j = long(std::floor(my));
            if (steep) {
                // (y1-y0) * (P_j(i) + (mx - i) v_ij), P_j(i) = strip [ox, i) of row j
                const double t = mx - double(i), h = y1 - y0;
                add_rect(h * (1.0 - t), ox, j, i, j + 1);
                add_rect(h * t, ox, j, i + 1, j + 1);
            } else {
                // -(x1-x0) * (Q_i(j) + (my - j) v_ij), Q_i(j) = strip [oy, j) of column i
                const double t = my - double(j), wdt = x1 - x0;
                add_rect(-wdt * (1.0 - t), i, oy, i + 1, j);
                add_rect(-wdt * t, i, oy, i + 1, j + 1);
            }
        }
    }
};

}  // namespace

void Sat::quad_average(const std::array<Vec2, 4>& q, Wrap wrap, double* out, double* err) const {
    const auto& d = *d_;
    double xmin = q[0].x, xmax = q[0].x, ymin = q[0].y, ymax = q[0].y, perimeter = 0;
    bool finite = true;
    for (int k = 0; k < 4; ++k) {
        finite = finite && std::isfinite(q[k].x) && std::isfinite(q[k].y);
        xmin = std::min(xmin, q[k].x), xmax = std::max(xmax, q[k].x);
        ymin = std::min(ymin, q[k].y), ymax = std::max(ymax, q[k].y);
        const Vec2& n = q[(k + 1) % 4];
        perimeter += std::abs(n.x - q[k].x) + std::abs(n.y - q[k].y);
    }
    if (!finite) {
        for (int ch = 0; ch < d.c; ++ch) {
            out[ch] = std::numeric_limits<double>::quiet_NaN();
            if (err) err[ch] = std::numeric_limits<double>::infinity();
        }
        return;
    }
    // Shoelace area about the first vertex (smaller numbers, less cancellation).
    double area2 = 0;
    for (int k = 1; k + 1 < 4; ++k)
        area2 += (q[k].x - q[0].x) * (q[k + 1].y - q[0].y) - (q[k + 1].x - q[0].x) * (q[k].y - q[0].y);
    const double area = 0.5 * area2;
    const double extent = (xmax - xmin) * (ymax - ymin);
    if (!(std::abs(area) > 1e-12 * extent) || perimeter > kMaxCrossings) {
        box_average(xmin, ymin, xmax, ymax, wrap, out, err);
        if (err && perimeter > kMaxCrossings && area != 0)
            for (int ch = 0; ch < d.c; ++ch) err[ch] = std::numeric_limits<double>::infinity();
        return;
    }
    Integrator g(d, wrap, long(std::floor(xmin)), long(std::floor(ymin)));
    for (int k = 0; k < 4; ++k) g.edge(q[k], q[(k + 1) % 4]);
    for (int ch = 0; ch < d.c; ++ch) {
        out[ch] = g.acc[ch] / area;
        if (err) err[ch] = (g.acc_err[ch] + 0x1p-48 * g.mag * (perimeter + 4)) / std::abs(area);
    }
}

}  // namespace parvo
