// Exact reduced bakes (issue 24): bake-noise --box-level F writes what level F of the full
// bake's pyramid holds, bit for bit, and texbuild plans them unless told band-limited.
#include <catch2/catch.hpp>

#include "plane_scene.h"
#include "test_util.h"

#include <parvo/asset_graph.h>
#include <parvo/bake_job.h>
#include <parvo/texfile.h>

#include <algorithm>
#include <cstring>

using namespace parvo;

namespace {

BakeJobOptions marble_sphere(const std::string& out, int resolution) {
    BakeJobOptions o;
    o.solid.pattern = Pattern::marble;
    o.solid.frequency = 2;
    o.surface.kind = SurfaceKind::sphere;
    o.surface.radius = 1;
    o.bake.ramp = parse_ramp("marble");
    o.width = o.height = resolution;
    o.output = out;
    return o;
}

std::string arg_after(const std::vector<std::string>& a, const std::string& name) {
    const auto it = std::find(a.begin(), a.end(), name);
    return it != a.end() && it + 1 != a.end() ? *(it + 1) : "";
}

}  // namespace

TEST_CASE("bake --box-level F holds the full bake's level F and so every coarser level", "[bake][texfile]") {
    const auto dir = test::temp_dir("exact-bake");
    const int R = 256;
    run_bake(marble_sphere((dir / "full.exr").string(), R));  // half, as texbuild's .bake.exr
    PyramidOptions po;
    po.storage = DataType::float32;  // as mkmip stores a half source in TIFF
    const Pyramid full = build_mip(read_image((dir / "full.exr").string()), po);
    for (int F : {1, 3}) {
        INFO("level " << F);
        BakeJobOptions o = marble_sphere((dir / ("level" + std::to_string(F) + ".exr")).string(), R);
        o.box_level = F;
        o.type = DataType::half;
        const JobResult r = run_bake(o);
        CHECK(r.report["box_level"] == F);
        // Built on like texbuild's mkmip: level 0 is level F, then the box cascade above it.
        const Pyramid reduced = build_mip(read_image(o.output), po);
        REQUIRE(reduced.levels.size() + F == full.levels.size());
        for (std::size_t k = 0; k < reduced.levels.size(); ++k) {
            INFO("chain level " << F + int(k));
            const Image& a = reduced.levels[k];
            const Image& b = full.levels[k + std::size_t(F)];
            REQUIRE(a.width() == b.width());
            REQUIRE(a.bytes() == b.bytes());
            CHECK(std::memcmp(a.raw(), b.raw(), a.bytes()) == 0);
        }
    }
    BakeJobOptions odd = marble_sphere((dir / "odd.exr").string(), 100);
    odd.box_level = 3;  // 100 is not a multiple of 8
    CHECK_THROWS_AS(run_bake(odd), UsageError);
}

TEST_CASE("texbuild plan: reduced bakes are exact unless band-limited is asked for", "[scene_file][texbuild]") {
    Json j = test::plane_scene(8 * 1.1 * test::kOne);
    j["objects"][0]["material"]["texture"] = {{"bake", {{"pattern", "marble"}, {"tileable", true}, {"resolution", 512}}},
                                              {"wrap", "periodic"}};
    const SceneFile f = parse_scene_file(j, "s.json");
    const SceneNeeds n = scene_needs(f);
    REQUIRE(n.textures[0].drop_finest == 3);
    const AssetGraph exact = plan_assets(f, n, {.assets = "/tmp/a", .bin = "/opt/bin"});
    REQUIRE(exact.jobs.size() == 2);
    CHECK(arg_after(exact.jobs[0].args, "--resolution") == "512");
    CHECK(arg_after(exact.jobs[0].args, "--box-level") == "3");
    CHECK(arg_after(exact.jobs[1].args, "--full-size") == "512,512");
    CHECK(arg_after(exact.jobs[1].args, "--finest").empty());
    const AssetGraph band =
        plan_assets(f, n, {.assets = "/tmp/a", .bin = "/opt/bin", .bakes = BakeReduction::band_limited});
    CHECK(arg_after(band.jobs[0].args, "--resolution") == "64");
    CHECK(arg_after(band.jobs[0].args, "--box-level").empty());
    CHECK(arg_after(band.jobs[1].args, "--full-size") == "512,512");
    CHECK_THAT(regenerate_command(band, "/tmp/b.ninja", "ninja", "/tmp/a", false, BakeReduction::band_limited),
               Catch::Contains("--bakes band-limited"));
    // A filter other than box does not cascade in strips: the full bake, mkmip --finest 3.
    j["objects"][0]["material"]["texture"]["filter"] = "lanczos3";
    const SceneFile g = parse_scene_file(j, "s.json");
    const AssetGraph lanczos = plan_assets(g, scene_needs(g), {.assets = "/tmp/a", .bin = "/opt/bin"});
    CHECK(arg_after(lanczos.jobs[0].args, "--resolution") == "512");
    CHECK(arg_after(lanczos.jobs[0].args, "--box-level").empty());
    CHECK(arg_after(lanczos.jobs[1].args, "--finest") == "3");
}
