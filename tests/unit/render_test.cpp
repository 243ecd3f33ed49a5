#include <parvo/json.h>
#include <parvo/compare.h>
#include <parvo/plot.h>

#include <catch2/catch.hpp>

#include <cmath>

using namespace parvo;

namespace {

bool finite_image(const Image& img) { return find_nonfinite(img).count == 0; }

Texture constant_texture(float r, float g, float b) {
    Image img(16, 16, 3, DataType::float32);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) img.set(x, y, 0, r), img.set(x, y, 1, g), img.set(x, y, 2, b);
    PyramidOptions po;
    po.wrap = Wrap{WrapMode::periodic, WrapMode::periodic};
    return Texture(build_mip(img, po));
}

}  // namespace

TEST_CASE("the brick texture has thin mortar and varied bricks", "[render]") {
    BrickOptions b;
    b.size = 256;
    const Image img = brick_texture(b);
    REQUIRE(img.spec().metadata.at("wrapmodes") == "periodic,periodic");
    // Mortar area from the mean green: joints of 1/32 brick height (and the same width between
    // bricks twice as long as high) cover 1/32 + 1/64 of the area.
    double g = 0, lo = 1, hi = 0;
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) {
            g += img.get(x, y, 1);
            const float r = img.get(x, y, 0);
            if (img.get(x, y, 1) < 0.12f) lo = std::min<double>(lo, r), hi = std::max<double>(hi, r);
        }
    const double fraction = (g / (256.0 * 256.0) - b.brick.y) / (b.mortar_colour.y - b.brick.y);
    CHECK(fraction == Approx(1.0 / 32 + 1.0 / 64).margin(0.01));
    CHECK(hi - lo > 0.05);  // bricks differ in brightness
}

TEST_CASE("every scene and method renders without NaN, degenerate views included", "[render]") {
    const Texture tex = constant_texture(0.2f, 0.4f, 0.6f);
    RipMap rip = build_rip(brick_texture({16}), PyramidOptions{});
    const Texture rtex(rip);
    for (Shape shape : {Shape::plane, Shape::sphere, Shape::cylinder})
        for (double angle : {0.0, 80.0, 89.999, 90.0, 135.0}) {
            SceneOptions so;
            so.shape = shape;
            so.angle = angle;
            so.segments = 12;
            const Scene scene = make_scene(so);
            for (Method m : {Method::nearest, Method::trilinear, Method::ripmap, Method::aniso, Method::ewa}) {
                SampleOptions opt;
                opt.method = m;
                CAPTURE(to_string(shape), angle, to_string(m));
                const Image img = render(scene, 48, 32, {m == Method::ripmap ? &rtex : &tex}, opt);
                REQUIRE(finite_image(img));
            }
        }
    // The camera inside the sphere and standing on the plane (partly behind the camera).
    SceneOptions inside;
    inside.shape = Shape::sphere;
    inside.distance = 0.2;
    CHECK(finite_image(render(make_scene(inside), 40, 30, {&tex}, SampleOptions{})));
    SceneOptions below;
    below.camera.eye = {0, -0.5, 5};
    below.camera.target = {0, -0.6, 9};
    CHECK(finite_image(render(make_scene(below), 40, 30, {&tex}, SampleOptions{})));
}

TEST_CASE("a constant texture: reference and every method agree exactly", "[render]") {
    const Texture tex = constant_texture(0.25f, 0.5f, 0.75f);
    SceneOptions so;
    so.material.role = TextureRole::replace;
    CompareOptions co;
    co.methods = {Method::nearest, Method::mip_nearest, Method::trilinear, Method::aniso, Method::ewa};
    co.reference.strata = 2;
    co.repeat = 1;
    co.sweep_frames = 2;
    co.sweep_strata = 1;
    const Comparison c = compare_methods(so, 40, 30, {&tex}, co);
    REQUIRE(c.judged_pixels > 300);
    CHECK(c.reference_change == 0.0);
    for (const MethodResult& m : c.methods) {
        CAPTURE(to_string(m.method));
        CHECK(m.error.rmse == 0.0);
        CHECK(m.popping == 0.0);
        CHECK(m.lookups > 0);
    }
    const Json j = to_json(c);
    CHECK(j["methods"].size() == co.methods.size());
    CHECK(j["reference"]["samples_per_pixel"] == 8);
}

TEST_CASE("the reference converges: its change shrinks as samples grow", "[render]") {
    BrickOptions b;
    b.size = 64;
    PyramidOptions po;
    po.wrap = Wrap{WrapMode::periodic, WrapMode::periodic};
    const Texture tex(build_mip(brick_texture(b), po));
    SceneOptions so;
    so.material.role = TextureRole::replace;
    CompareOptions co;
    co.methods = {Method::nearest};
    co.repeat = 1;
    co.sweep_frames = 0;
    co.reference.strata = 2;
    const double coarse = compare_methods(so, 48, 32, {&tex}, co).reference_change;
    co.reference.strata = 8;
    const Comparison fine = compare_methods(so, 48, 32, {&tex}, co);
    CHECK(fine.reference_change < 0.5 * coarse);
    CHECK(fine.converged);  // below nearest's error
}

TEST_CASE("plots and tables", "[render]") {
    const std::string svg = svg_scatter({{"a<b", 0.01, 0.1}, {"c", 0.1, 0.01}, {"zero", 0, 1}}, {"t", "x", "y"});
    CHECK(svg.find("<svg") == 0);
    CHECK(svg.find("a&lt;b") != std::string::npos);
    CHECK(svg.find("not plotted") != std::string::npos);  // zero cannot go on a log axis
    CHECK(markdown_table({{"m", "e"}, {"ewa", "0.1"}}) == "| m | e |\n| --- | ---: |\n| ewa | 0.1 |\n");
    CHECK(csv_table({{"a,b", "q\"x"}}) == "\"a,b\",\"q\"\"x\"\n");
}
