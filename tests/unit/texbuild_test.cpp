// texbuild plans (asset_graph.h): the jobs, their levels and the rewritten scene for what a
// scene reads.
#include <catch2/catch.hpp>

#include <parvo/asset_graph.h>

#include "plane_scene.h"

#include <algorithm>

using namespace parvo;
using test::kOne;
using test::plane_scene;
using test::texture_file;

TEST_CASE("texbuild plan: jobs, levels and the rewritten scene", "[scene_file][texbuild]") {
    const SceneFile f = parse_scene_file(plane_scene(8 * 1.1 * kOne), "s.json");
    const AssetGraph g = plan_assets(f, scene_needs(f), {.assets = "/tmp/a", .bin = "/opt/bin"});
    REQUIRE(g.jobs.size() == 1);
    CHECK(g.jobs[0].tool == "mkmip");
    const std::vector<std::string>& a = g.jobs[0].args;
    CHECK(std::find(a.begin(), a.end(), "--finest") + 1 < a.end());
    CHECK(*(std::find(a.begin(), a.end(), "--finest") + 1) == "3");
    CHECK(*(std::find(a.begin(), a.end(), "--coarsest") + 1) == "4");
    CHECK(g.scene["objects"][0]["material"]["texture"]["file"] == "/tmp/a/objects0_material_texture.tif");
    const std::string ninja = g.ninja("/tmp/build.ninja", "texbuild");
    CHECK_THAT(ninja, Catch::Contains("| " + g.scene_file + " /opt/bin/mkmip"));
    const AssetGraph full = plan_assets(f, scene_needs(f), {.assets = "/tmp/a", .bin = "/opt/bin", .full = true});
    CHECK(std::find(full.jobs[0].args.begin(), full.jobs[0].args.end(), "--finest") == full.jobs[0].args.end());
    CHECK(shell_quote("a b'c") == "'a b'\\''c'");
}

TEST_CASE("texbuild plan: mksat only where a summed-area table is read", "[scene_file][texbuild]") {
    for (const std::string method : {"trilinear", "ewa", "sat", "sat-tent"}) {
        const SceneFile f = parse_scene_file(plane_scene(8 * 1.1 * kOne, method), "s.json");
        const SceneNeeds n = scene_needs(f);
        const AssetGraph g = plan_assets(f, n, {.assets = "/tmp/a", .bin = "/opt/bin"});
        const Json& entry = g.scene["objects"][0]["material"]["texture"];
        if (method.rfind("sat", 0) != 0) {
            CHECK_FALSE(n.textures[0].sat);
            CHECK(g.jobs.size() == 1);
            CHECK_FALSE(entry.contains("sat"));
            continue;
        }
        CHECK(n.textures[0].sat);
        REQUIRE(g.jobs.size() == 2);
        const AssetJob& j = g.jobs[1];
        CHECK(j.tool == "mksat");
        CHECK(j.inputs == std::vector<std::string>{texture_file()});
        CHECK(std::find(j.args.begin(), j.args.end(), "--texture") != j.args.end());
        CHECK(*(std::find(j.args.begin(), j.args.end(), "--order") + 1) == (method == "sat" ? "1" : "2"));
        CHECK(entry["sat"] == j.outputs[0]);
        // The table sums level 0 whole, so level 0 is kept: no --finest, no region.
        CHECK(std::find(g.jobs[0].args.begin(), g.jobs[0].args.end(), "--finest") == g.jobs[0].args.end());
        CHECK(std::find(g.jobs[0].args.begin(), g.jobs[0].args.end(), "--region") == g.jobs[0].args.end());
    }
}

TEST_CASE("texbuild plan: a texture no pixel reads keeps its 1x1 level only", "[scene_file][texbuild]") {
    Json j = plane_scene(8 * 1.1 * kOne);
    Json hidden = j["objects"][0];
    hidden["transform"] = {{"translate", {0, 0, -50}}};  // behind the camera
    j["objects"].push_back(hidden);
    const SceneFile f = parse_scene_file(j, "s.json");
    const SceneNeeds n = scene_needs(f);
    REQUIRE(n.textures.size() == 2);
    CHECK(n.textures[1].pixels == 0);
    CHECK(n.textures[1].finest == -1);
    const AssetGraph g = plan_assets(f, n, {.assets = "/tmp/a", .bin = "/opt/bin"});
    REQUIRE(g.jobs.size() == 2);
    const auto& a = g.jobs[1].args;
    CHECK(*(std::find(a.begin(), a.end(), "--finest") + 1) == "9");
    CHECK(*(std::find(a.begin(), a.end(), "--coarsest") + 1) == "9");
}
