// Solid textures in the renderer: per pixel (band-limited) and through a bake.
#include <catch2/catch.hpp>

#include <parvo/bake.h>
#include <parvo/color.h>
#include <parvo/compare.h>
#include <parvo/render.h>

#include <cmath>

using namespace parvo;

namespace {

Solid marble(int octaves, bool clamp) {
    Solid s;
    s.pattern = Pattern::marble;
    s.octaves = octaves;
    s.clamp = clamp;
    s.frequency = 6;
    s.stripes = 3;
    return s;
}

}  // namespace

TEST_CASE("object_point follows the shape: the solid turns with it", "[solid-render]") {
    SceneOptions so;
    so.shape = Shape::sphere;
    for (double angle : {0.0, 37.0}) {
        so.angle = angle;
        const Scene s = make_scene(so);
        for (const MeshVertex& v : s.vertices) {
            // bake.h's sphere: (sinθ cos 2πu, cosθ, sinθ sin 2πu) with u the scene's u (tiles 1).
            const Vec3 q = object_point(s, v.p);
            const double th = std::acos(std::clamp(q.y, -1.0, 1.0)), st = std::sin(th);
            if (st < 1e-6) continue;
            CHECK(q.x == Approx(st * std::cos(2 * M_PI * v.u)).margin(1e-9));
            CHECK(q.z == Approx(st * std::sin(2 * M_PI * v.u)).margin(1e-9));
        }
    }
}

TEST_CASE("a bake on the shape's UV layout holds the solid at the pixel's object point", "[solid-render]") {
    const ColorRamp ramp = parse_ramp("grey");
    for (Shape shape : {Shape::sphere, Shape::vase}) {
        SceneOptions so;
        so.shape = shape;
        so.unit_v = true;
        so.angle = 30;
        so.distance = shape == Shape::sphere ? 3.5 : 6;
        const Solid s = marble(3, true);
        const SolidSampler solid(s);
        const Texture baked = bake_for_scene(so, s, 2048, ramp);
        const Scene scene = make_scene(so);
        const GBuffer g = rasterize_scene(scene, 96, 72);
        double sum = 0, turned = 0;
        std::size_t n = 0;
        for (const GSample& p : g.px) {
            if (p.w <= 0) continue;
            double t[4];
            baked.reference(p.u, p.v, t);  // bilinear on level 0
            const Vec3 q = object_point(scene, {p.p[0], p.p[1], p.p[2]});
            float c[3];
            ramp.eval(solid.value(q, 0), c);
            const double want = srgb_to_linear(c[0]);
            ramp.eval(solid.value({q.z, q.y, -q.x}, 0), c);  // a quarter turn off
            sum += (t[0] - want) * (t[0] - want), turned += (t[0] - srgb_to_linear(c[0])) * (t[0] - srgb_to_linear(c[0]));
            ++n;
        }
        INFO(to_string(shape) << ": RMS difference " << std::sqrt(sum / n) << ", a quarter turn off " << std::sqrt(turned / n));
        CHECK(std::sqrt(sum / n) < 0.02);  // the mesh's facets: points on chords
        CHECK(std::sqrt(turned / n) > 0.05);
    }
}

TEST_CASE("per-pixel solid: band-limiting to the footprint stops the popping", "[solid-render]") {
    // Octaves whose cells span under 2 pixels are left out: what aliases in motion. (Against a
    // box-filtered still, a half-resolved octave left in can cost less RMSE than leaving it
    // out; the measured figures are in docs/background.md.)
    SceneOptions so;
    so.shape = Shape::vase;
    so.distance = 12;  // far: the upper octaves fall far above the pixels' Nyquist
    so.camera.fov = 20;
    Solid fbm = marble(8, true);
    fbm.pattern = Pattern::fbm;
    fbm.gain = 0.7;     // plenty of energy up high
    fbm.frequency = 1;  // octaves 0-2 resolved, 3-7 above Nyquist
    const SolidSampler limited(fbm);
    fbm.clamp = false;
    const SolidSampler full(fbm);
    CompareOptions co;
    co.methods = {};
    co.procedural = true;
    co.reference.strata = 6;
    co.repeat = 1;
    co.sweep_frames = 4;
    co.sweep_step = 0.5;
    co.sweep_strata = 6;
    double popping[2];
    for (int k = 0; k < 2; ++k) {
        Maps m;
        m.solid = k ? &limited : &full;
        const Comparison c = compare_methods(so, 64, 64, m, co);
        REQUIRE(c.methods.size() == 1);
        CHECK(c.methods[0].name == "procedural");
        REQUIRE(c.judged_pixels > 300);
        popping[k] = c.methods[0].popping;
    }
    INFO("popping with every octave " << popping[0] << ", band-limited " << popping[1]);
    CHECK(popping[1] < 0.5 * popping[0]);
}

TEST_CASE("compare with a solid: procedural and baked methods side by side", "[solid-render]") {
    const ColorRamp ramp = parse_ramp("marble");
    SceneOptions so;
    so.shape = Shape::sphere;
    so.unit_v = true;
    const Solid s = marble(4, true);
    const SolidSampler solid(s);
    const Texture baked = bake_for_scene(so, s, 256, ramp);
    Maps m;
    m.solid = &solid, m.ramp = &ramp;
    CompareOptions co;
    co.methods = {Method::nearest, Method::trilinear};
    co.procedural = true;
    co.baked = &baked;
    co.reference.strata = 4;
    co.repeat = 1;
    co.sweep_frames = 2;
    const Comparison c = compare_methods(so, 64, 48, m, co);
    REQUIRE(c.methods.size() == 3);
    CHECK(c.methods[0].name == "procedural");
    CHECK(c.methods[2].name == "trilinear");
    for (const MethodResult& r : c.methods) CHECK(std::isfinite(r.error.rmse));
    CHECK(c.methods[2].lookups > 0);
}
