// texneeds (needs.h): the MIP levels, bake sizes and uv regions a scene reads, known answers on
// a plane facing the camera.
#include <catch2/catch.hpp>

#include <parvo/needs.h>

#include "plane_scene.h"

#include <cmath>

using namespace parvo;
using test::kOne;
using test::plane_scene;

TEST_CASE("texneeds: a facing plane reads the level its distance predicts", "[scene_file][texneeds]") {
    auto needs = [](double d, const std::string& method = "trilinear") {
        return scene_needs(parse_scene_file(plane_scene(d, method), "s.json")).textures.at(0);
    };
    const TextureNeeds near = needs(0.9 * kOne);  // magnified everywhere
    CHECK(near.pixels == 512u * 384u);
    CHECK(near.magnified == near.pixels);
    CHECK(near.finest == 0);
    CHECK(near.coarsest == 0);
    CHECK_FALSE(near.mip);
    // The view spans 0.9 · 384 texels across (u wraps at the centre): that many columns read.
    REQUIRE(near.levels.size() == 1);
    CHECK(near.levels[0].columns == Approx(0.9 * 512).margin(3));

    const TextureNeeds one = needs(kOne);  // one texel per pixel
    CHECK(one.finest == 0);
    CHECK(one.coarsest <= 1);

    const TextureNeeds far = needs(8 * 1.1 * kOne);  // λ = 3 + log2 1.1 = 3.14
    CHECK(far.finest == 3);
    CHECK(far.coarsest == 4);
    CHECK(far.drop_finest == 3);
    CHECK(far.magnified == 0);
    CHECK(far.footprint_min == Approx(8.8).epsilon(1e-3));
    CHECK(needs(8 * 1.1 * kOne, "mip-nearest").coarsest == 3);
    CHECK(needs(8 * 1.1 * kOne, "bilinear").coarsest == 0);

    Json biased = plane_scene(8 * 1.1 * kOne);
    biased["sampling"]["lod_bias"] = 1;
    CHECK(scene_needs(parse_scene_file(biased, "s.json")).textures[0].finest == 4);
    biased["sampling"]["min_lod"] = 1;
    const TextureNeeds clamped = scene_needs(parse_scene_file(biased, "s.json")).textures[0];
    CHECK(clamped.clamped);
    CHECK(clamped.drop_finest == 4);  // clamps count in the full chain, which the file records
}

TEST_CASE("texneeds: a bake for a small object gets a smaller grid and fewer octaves", "[scene_file][texneeds]") {
    Json j = plane_scene(8 * 1.1 * kOne);
    j["objects"][0]["material"]["texture"] = {{"bake", {{"pattern", "marble"}, {"tileable", true}, {"resolution", 512}}},
                                              {"wrap", "periodic"}};
    const TextureNeeds n = scene_needs(parse_scene_file(j, "s.json")).textures.at(0);
    CHECK(n.source == "bake");
    CHECK(n.finest == 3);
    CHECK(n.bake_resolution == 64);
    CHECK(n.bake_octaves < n.bake_octaves_full);
    CHECK(n.bake_octaves >= 1);
}

TEST_CASE("texneeds: the uv region of a near wall is the arc it shows", "[scene_file][texneeds]") {
    const TextureNeeds n = scene_needs(parse_scene_file(plane_scene(0.5 * kOne), "s.json")).textures.at(0);
    CHECK_FALSE(n.region_full);
    // Half the one-texel distance: 256 of 512 columns across, centred on u = 0 (so it wraps).
    CHECK(n.region[2] - n.region[0] == Approx(0.5).margin(3.0 / 512));
    const double start = std::fmod(n.region[0] + 0.25 + 1, 1.0);  // circular distance to u = -0.25
    CHECK(std::min(start, 1 - start) == Approx(0).margin(3.0 / 512));
}
