// The method comparison (compare.h): the supersampled reference, its convergence and each
// method's error against it.
#include <parvo/compare.h>
#include <parvo/json.h>

#include "constant_texture.h"

#include <catch2/catch.hpp>

using namespace parvo;

using test::constant_texture;

TEST_CASE("a constant texture: reference and every method agree exactly", "[compare]") {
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

TEST_CASE("the reference converges: its change shrinks as samples grow", "[compare]") {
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
