#include <parvo/raster.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace parvo {

namespace {

struct ScreenVertex {
    double x = 0, y = 0, w = 0;  // pixels, and the accumulator w = 1/W
    RasterAttrs a{};
};

// A point on the segment p→q at screen fraction t, interpolated as the lecture derives it.
ScreenVertex along(const ScreenVertex& p, const ScreenVertex& q, double t) {
    ScreenVertex r;
    r.x = p.x + t * (q.x - p.x);
    r.y = p.y + t * (q.y - p.y);
    r.w = p.w + t * (q.w - p.w);
    for (int k = 0; k < kRasterAttrs; ++k) r.a[k] = persp_lerp(p.a[k], q.a[k], p.w, q.w, t);
    return r;
}

// Screen-space gradient (d/dx, d/dy) of a quantity that is affine on the screen.
struct Gradient {
    double dx = 0, dy = 0;
};
Gradient gradient(const ScreenVertex v[3], double f0, double f1, double f2, double area2) {
    const double x1 = v[1].x - v[0].x, y1 = v[1].y - v[0].y, x2 = v[2].x - v[0].x, y2 = v[2].y - v[0].y;
    return {((f1 - f0) * y2 - (f2 - f0) * y1) / area2, ((f2 - f0) * x1 - (f1 - f0) * x2) / area2};
}

void raster_triangle(const ClipVertex* c[3], const Viewport& vp, int primitive,
                     const std::function<void(const Fragment&)>& emit) {
    ScreenVertex v[3];
    for (int i = 0; i < 3; ++i) {
        v[i].w = 1.0 / c[i]->cw;
        v[i].x = (c[i]->x * v[i].w + 1.0) * 0.5 * vp.width;
        v[i].y = (1.0 - c[i]->y * v[i].w) * 0.5 * vp.height;
        v[i].a = c[i]->a;
        if (!std::isfinite(v[i].x) || !std::isfinite(v[i].y) || !(v[i].w > 0)) return;
    }
    const double area2 = (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[2].x - v[0].x) * (v[1].y - v[0].y);
    if (!(std::abs(area2) > 1e-9)) return;  // edge-on: no sample can be inside

    // Accumulator gradients, for derivatives where a span is too short to use directly.
    const Gradient gw = gradient(v, v[0].w, v[1].w, v[2].w, area2);
    Gradient gu = gradient(v, v[0].a[0] * v[0].w, v[1].a[0] * v[1].w, v[2].a[0] * v[2].w, area2);
    Gradient gv = gradient(v, v[0].a[1] * v[0].w, v[1].a[1] * v[1].w, v[2].a[1] * v[2].w, area2);

    std::sort(v, v + 3, [](const ScreenVertex& p, const ScreenVertex& q) { return p.y < q.y; });
    const int y_begin = int(std::max(double(std::max(0, vp.row_begin)), std::ceil(v[0].y - vp.sample_y)));
    const int y_end = int(std::min(double(std::min(vp.height, vp.row_end)), std::ceil(v[2].y - vp.sample_y)));
    Fragment f;
    f.primitive = primitive;
    for (int y = y_begin; y < y_end; ++y) {
        const double sy = y + vp.sample_y;
        ScreenVertex l = along(v[0], v[2], (sy - v[0].y) / (v[2].y - v[0].y));
        ScreenVertex r = sy < v[1].y ? along(v[0], v[1], (sy - v[0].y) / (v[1].y - v[0].y))
                                     : along(v[1], v[2], (sy - v[1].y) / (v[2].y - v[1].y));
        if (r.x < l.x) std::swap(l, r);
        const double span = r.x - l.x;
        const int x_begin = int(std::max(0.0, std::ceil(l.x - vp.sample_x)));
        const int x_end = int(std::min(double(vp.width), std::ceil(r.x - vp.sample_x)));
        for (int x = x_begin; x < x_end; ++x) {
            const double t = (x + vp.sample_x - l.x) / span;
            f.w = l.w + t * (r.w - l.w);
            if (!(f.w > 0)) continue;  // rounding at a horizon-grazing tip
            for (int k = 0; k < kRasterAttrs; ++k) f.a[k] = persp_lerp(l.a[k], r.a[k], l.w, r.w, t);
            if (span >= 1.0) {  // along the span: du/dx = du/dt · dt/dx
                f.dudx = persp_dudt(l.a[0], r.a[0], l.w, r.w, t) / span;
                f.dvdx = persp_dudt(l.a[1], r.a[1], l.w, r.w, t) / span;
            } else {
                f.dudx = persp_dudt_step(f.a[0], f.w, gu.dx, gw.dx);
                f.dvdx = persp_dudt_step(f.a[1], f.w, gv.dx, gw.dx);
            }
            f.dudy = persp_dudt_step(f.a[0], f.w, gu.dy, gw.dy);
            f.dvdy = persp_dudt_step(f.a[1], f.w, gv.dy, gw.dy);
            f.x = x;
            f.y = y;
            emit(f);
        }
    }
}

ClipVertex lerp(const ClipVertex& p, const ClipVertex& q, double t) {
    ClipVertex r;
    r.x = p.x + t * (q.x - p.x);
    r.y = p.y + t * (q.y - p.y);
    r.cw = p.cw + t * (q.cw - p.cw);
    for (int k = 0; k < kRasterAttrs; ++k) r.a[k] = p.a[k] + t * (q.a[k] - p.a[k]);
    return r;
}

}  // namespace

int clip_near(const ClipVertex in[3], double near, ClipVertex out[4]) {
    int n = 0;
    for (int i = 0; i < 3; ++i) {
        const ClipVertex &p = in[i], &q = in[(i + 1) % 3];
        const bool p_in = p.cw >= near, q_in = q.cw >= near;
        if (p_in) out[n++] = p;
        if (p_in != q_in) {  // clip space is linear: interpolate there, before the divide
            out[n] = lerp(p, q, (near - p.cw) / (q.cw - p.cw));
            out[n++].cw = near;
        }
    }
    return n >= 3 ? n : 0;
}

void rasterize(const ClipVertex tri[3], const Viewport& vp, int primitive,
               const std::function<void(const Fragment&)>& emit) {
    ClipVertex poly[4];
    const int n = clip_near(tri, vp.near, poly);
    for (int i = 1; i + 1 < n; ++i) {
        const ClipVertex* t[3] = {&poly[0], &poly[i], &poly[i + 1]};
        raster_triangle(t, vp, primitive, emit);
    }
}

}  // namespace parvo
