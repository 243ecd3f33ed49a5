#include <parvo/raster.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <optional>
#include <vector>

using namespace parvo;

namespace {

// A pinhole camera at the origin looking along +Z with focal factor f: NDC = (f·X/Z, f·Y/Z).
struct Cam {
    int width = 64, height = 48;
    double f = 1.5;
    ClipVertex project(const double p[3], double u, double v) const {
        ClipVertex c;
        c.x = f * p[0];
        c.y = f * p[1];
        c.cw = p[2];
        c.a[0] = u;
        c.a[1] = v;
        return c;
    }
    // Exact (u,v) of the parallelogram O + u·E1 + v·E2 under screen point (px, py), by ray casting.
    std::optional<std::pair<double, double>> exact(const double o[3], const double e1[3], const double e2[3],
                                                   double px, double py) const {
        const double d[3] = {(2 * px / width - 1) / f, (1 - 2 * py / height) / f, 1.0};
        // Solve u·E1 + v·E2 − λ·D = −O by Cramer's rule.
        auto det = [](const double a[3], const double b[3], const double c[3]) {
            return a[0] * (b[1] * c[2] - b[2] * c[1]) - b[0] * (a[1] * c[2] - a[2] * c[1]) +
                   c[0] * (a[1] * b[2] - a[2] * b[1]);
        };
        const double nd[3] = {-d[0], -d[1], -d[2]}, no[3] = {-o[0], -o[1], -o[2]};
        const double D = det(e1, e2, nd);
        if (std::abs(D) < 1e-15) return std::nullopt;
        const double lambda = det(e1, e2, no) / D;
        if (lambda <= 0) return std::nullopt;
        return std::make_pair(det(no, e2, nd) / D, det(e1, no, nd) / D);
    }
};

struct Quad {
    double o[3], e1[3], e2[3];
    void corner(double u, double v, double p[3]) const {
        for (int i = 0; i < 3; ++i) p[i] = o[i] + u * e1[i] + v * e2[i];
    }
};

std::vector<Fragment> draw(const Cam& cam, const Quad& q, double uv_scale = 1.0) {
    const double uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    ClipVertex v[4];
    for (int i = 0; i < 4; ++i) {
        double p[3];
        q.corner(uv[i][0], uv[i][1], p);
        v[i] = cam.project(p, uv[i][0] * uv_scale, uv[i][1] * uv_scale);
    }
    std::vector<Fragment> out;
    const Viewport vp{cam.width, cam.height};
    const ClipVertex t0[3] = {v[0], v[1], v[2]}, t1[3] = {v[0], v[2], v[3]};
    rasterize(t0, vp, 0, [&](const Fragment& f) { out.push_back(f); });
    rasterize(t1, vp, 1, [&](const Fragment& f) { out.push_back(f); });
    return out;
}

bool finite(const Fragment& f) {
    bool ok = std::isfinite(f.w) && std::isfinite(f.dudx) && std::isfinite(f.dvdx) && std::isfinite(f.dudy) &&
              std::isfinite(f.dvdy);
    for (double a : f.a) ok = ok && std::isfinite(a);
    return ok;
}

}  // namespace

TEST_CASE("the lecture's formulas: s(t) and du/dt", "[raster]") {
    const double w1 = 0.5, w2 = 0.05, u1 = 0.25, u2 = 3.0;
    CHECK(persp_s(0.0, w1, w2) == 0.0);
    CHECK(persp_s(1.0, w1, w2) == Approx(1.0));
    for (double t : {0.0, 0.1, 0.5, 0.9, 1.0}) {
        const double h = 1e-6;
        const double fd = (persp_lerp(u1, u2, w1, w2, t + h) - persp_lerp(u1, u2, w1, w2, t - h)) / (2 * h);
        CHECK(persp_dudt(u1, u2, w1, w2, t) == Approx(fd).epsilon(1e-6));
    }
    // The unit-step form equals the formula at t = 0 whenever w + dw > 0.
    const double w = 0.3, dw = -0.01, uw = 0.7 * w, duw = 0.02;
    const double u2b = (uw + duw) / (w + dw);
    CHECK(persp_dudt_step(0.7, w, duw, dw) == Approx(persp_dudt(0.7, u2b, w, w + dw, 0.0)).epsilon(1e-12));
}

TEST_CASE("a tilted plane: exact uv and analytic derivatives against finite differences", "[raster]") {
    Cam cam;
    // A floor receding from z = 1 to z = 20, seen from above: strongly perspective.
    const Quad q{{-2, -1, 1}, {4, 0, 0}, {0, 0.4, 19}};
    const auto frags = draw(cam, q);
    REQUIRE(frags.size() > 500);
    std::map<std::pair<int, int>, int> hits;
    for (const Fragment& f : frags) {
        ++hits[{f.x, f.y}];
        REQUIRE(finite(f));
        const double px = f.x + 0.5, py = f.y + 0.5, h = 1e-3;
        auto e = cam.exact(q.o, q.e1, q.e2, px, py);
        REQUIRE(e);
        CHECK(f.a[0] == Approx(e->first).margin(1e-9));
        CHECK(f.a[1] == Approx(e->second).margin(1e-9));
        auto xp = cam.exact(q.o, q.e1, q.e2, px + h, py), xm = cam.exact(q.o, q.e1, q.e2, px - h, py);
        auto yp = cam.exact(q.o, q.e1, q.e2, px, py + h), ym = cam.exact(q.o, q.e1, q.e2, px, py - h);
        CHECK(f.dudx == Approx((xp->first - xm->first) / (2 * h)).epsilon(1e-5).margin(1e-9));
        CHECK(f.dvdx == Approx((xp->second - xm->second) / (2 * h)).epsilon(1e-5).margin(1e-9));
        CHECK(f.dudy == Approx((yp->first - ym->first) / (2 * h)).epsilon(1e-5).margin(1e-9));
        CHECK(f.dvdy == Approx((yp->second - ym->second) / (2 * h)).epsilon(1e-5).margin(1e-9));
    }
    // The shared diagonal is drawn once: no pixel is covered twice.
    for (const auto& [p, n] : hits) CHECK(n == 1);
}

TEST_CASE("a plane partly behind the camera is clipped, with no NaN", "[raster]") {
    Cam cam;
    // Runs from 5 units behind the camera to 30 in front, below the eye.
    const Quad q{{-3, -1, -5}, {6, 0, 0}, {0, 0, 35}};
    const auto frags = draw(cam, q, 8.0);
    REQUIRE(frags.size() > 100);
    for (const Fragment& f : frags) {
        REQUIRE(finite(f));
        REQUIRE(f.w > 0);
        auto e = cam.exact(q.o, q.e1, q.e2, f.x + 0.5, f.y + 0.5);
        REQUIRE(e);
        CHECK(f.a[0] == Approx(8.0 * e->first).margin(1e-7));
        CHECK(f.a[1] == Approx(8.0 * e->second).margin(1e-7));
    }
    // Entirely behind: nothing.
    const Quad behind{{-3, -1, -9}, {6, 0, 0}, {0, 0, 8}};
    CHECK(draw(cam, behind).empty());
}

TEST_CASE("edge-on and nearly edge-on planes", "[raster]") {
    Cam cam;
    // The plane y = 0 through the eye is seen edge-on: a line, no samples, no NaN.
    const Quad edge{{-3, 0, 1}, {6, 0, 0}, {0, 0, 30}};
    CHECK(draw(cam, edge).empty());
    // Slightly below the eye it covers a sliver near the horizon, with finite derivatives. At
    // 48 rows the sliver of y = -1e-3 from z = 1 is 0.04 rows high, under no pixel centre: a lens
    // of focal factor 1/|y| spreads it over the lower half of the view (z = 1 at the bottom row).
    for (double y : {-1e-3, -1e-6, -1e-9}) {
        Cam tele;
        tele.f = 1 / -y;
        const Quad near_edge{{-3, y, 1}, {6, 0, 0}, {0, 0, 1e4}};
        const auto frags = draw(tele, near_edge);
        CAPTURE(y);
        REQUIRE(frags.size() == 64 * 24);
        for (const Fragment& f : frags) REQUIRE(finite(f));
    }
    // A plane through the camera position itself (every vertex at W = 0) is behind the near
    // plane: nothing, and no NaN on the way.
    const Quad through{{-1, -1, 0}, {2, 0, 0}, {0, 2, 0}};
    CHECK(draw(cam, through).empty());
}

TEST_CASE("clip_near keeps the part in front", "[raster]") {
    ClipVertex in[3];
    in[0].cw = -1;
    in[1].cw = 2;
    in[2].cw = 2;
    in[0].a[0] = 0;
    in[1].a[0] = 3;
    in[2].a[0] = 3;
    ClipVertex out[4];
    const int n = clip_near(in, 0.5, out);
    REQUIRE(n == 4);
    for (int i = 0; i < n; ++i) {
        CHECK(out[i].cw >= 0.5);
        if (out[i].cw == 0.5) CHECK(out[i].a[0] == Approx(1.5));
    }
    in[1].cw = in[2].cw = -0.1;
    CHECK(clip_near(in, 0.5, out) == 0);
}
