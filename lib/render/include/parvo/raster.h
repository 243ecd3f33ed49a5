// parvo/raster.h — a scanline triangle rasterizer with perspective-correct attributes. (layer: render)
//
// After the perspective divide, w = 1/W (W = clip-space w, the view depth) is linear in screen
// space, while attributes such as u are not. Between two points with w1, w2 and attributes
// u1, u2, a screen-space fraction t maps to the fraction s of the way in the scene:
//   s = t·w2 / (w1 + t·(w2 − w1)),   u = u1 + s·(u2 − u1)
//   du/dt = (u2 − u1)·w1·w2 / (w1 + t·(w2 − w1))²
// The rasterizer walks edges and spans with these formulas (the "w accumulator"), and gives
// every fragment analytic du/dx, dv/dx, du/dy, dv/dy for texture filtering.
//
//   parvo::ClipVertex tri[3] = ...;            // clip-space x, y, W and attributes (a[0]=u, a[1]=v)
//   parvo::Viewport vp{640, 480};              // samples at pixel centres (+0.5)
//   parvo::rasterize(tri, vp, 0, [&](const parvo::Fragment& f) { ... });
//
// Screen: x right, y down, NDC [-1,1]² maps to [0,width]×[0,height]. Triangles are clipped
// against the near plane W ≥ near first, so geometry partly behind the camera is drawn without
// NaN. Fill rule: a sample on a shared edge belongs to exactly one triangle (left/top inclusive).
// Pitfalls: edge-on triangles (zero screen area) emit nothing; nearly edge-on ones emit huge
// but finite derivatives — let the LOD clamp handle them.
#pragma once
#include <array>
#include <functional>

namespace parvo {

constexpr int kRasterAttrs = 8;  // u, v and six free attributes (normal, position, ...)
using RasterAttrs = std::array<double, kRasterAttrs>;

struct ClipVertex {
    double x = 0, y = 0;  // clip space (NDC = x/cw, y/cw)
    double cw = 1;        // clip-space w: view depth, > 0 in front of the camera
    RasterAttrs a{};      // a[0] = u, a[1] = v
};

struct Viewport {
    int width = 0, height = 0;
    double sample_x = 0.5, sample_y = 0.5;  // sample position inside each pixel
    double near = 1e-3;                     // clip plane W = near
    int row_begin = 0, row_end = 1 << 30;   // only these rows (bands rasterized in parallel)
};

struct Fragment {
    int x = 0, y = 0;
    double w = 0;                            // 1/W, larger is nearer (depth test on it)
    RasterAttrs a{};                         // perspective-correct attributes
    double dudx = 0, dvdx = 0, dudy = 0, dvdy = 0;  // per pixel, analytic
    int primitive = 0;
};

// The lecture's formulas.
inline double persp_s(double t, double w1, double w2) { return t * w2 / (w1 + t * (w2 - w1)); }
inline double persp_lerp(double u1, double u2, double w1, double w2, double t) {
    return u1 + persp_s(t, w1, w2) * (u2 - u1);
}
inline double persp_dudt(double u1, double u2, double w1, double w2, double t) {
    const double wt = w1 + t * (w2 - w1);
    return (u2 - u1) * w1 * w2 / (wt * wt);
}
// du/dt at t = 0 on a unit screen step along which the accumulators u·w and w change by
// d_uw and d_w: persp_dudt(u, u2, w, w + d_w, 0) with u2 = (u·w + d_uw)/(w + d_w), written
// without dividing by w + d_w (it can be ≤ 0 one pixel past the horizon).
inline double persp_dudt_step(double u, double w, double d_uw, double d_w) { return (d_uw - u * d_w) / w; }

// Clips against W ≥ near; writes 0, 3 or 4 polygon vertices to out and returns the count.
int clip_near(const ClipVertex in[3], double near, ClipVertex out[4]);

// Rasterizes one triangle (clipped first); calls emit for every covered sample.
void rasterize(const ClipVertex tri[3], const Viewport& vp, int primitive,
               const std::function<void(const Fragment&)>& emit);

}  // namespace parvo
