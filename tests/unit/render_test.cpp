// The renderer (render.h): every scene, shape and method renders finite images, degenerate
// views included.
#include <parvo/render.h>
#include <parvo/repair.h>

#include "constant_texture.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace parvo;

namespace {

bool finite_image(const Image& img) { return find_nonfinite(img).count == 0; }

using test::constant_texture;

}  // namespace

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
