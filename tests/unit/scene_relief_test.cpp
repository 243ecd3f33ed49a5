// Scene files with relief (bump, normal, displacement maps) and per-pixel solids: strict keys,
// rendering in the shape's own frame, what texneeds reports and what texbuild plans.
#include <catch2/catch.hpp>

#include <parvo/asset_graph.h>
#include <parvo/io.h>
#include <parvo/needs.h>

#include "test_util.h"

#include <cmath>
#include <unistd.h>

using namespace parvo;

namespace {

// 64² smooth heights (a few sine bumps), 16-bit, periodic.
std::string heights_file() {
    static const std::string path = [] {
        const auto dir = test::temp_dir("scene_relief_" + std::to_string(::getpid()));
        const std::string p = (dir / "h.png").string();
        Image img(64, 64, 1, DataType::float32);
        std::vector<float> row(64);
        for (int y = 0; y < 64; ++y) {
            for (int x = 0; x < 64; ++x)
                row[std::size_t(x)] = float(0.5 + 0.25 * std::sin(2 * M_PI * 3 * x / 64) * std::cos(2 * M_PI * 2 * y / 64));
            img.set_row(y, row.data());
        }
        WriteOptions wo;
        wo.type = DataType::uint16;
        write_image(p, img, wo);
        return p;
    }();
    return path;
}

// A lit sphere 4 units away, grey (no colour map).
Json sphere_scene() {
    return Json::parse(R"({"camera": {"resolution": [96, 72], "fov": 40},
                           "lights": [{"position": [-4, 6, -2], "intensity": [1, 1, 1]}],
                           "objects": [{"shape": "sphere", "distance": 4, "tiles": 2, "segments": 48,
                                        "material": {"ks": 0.4}}]})");
}

std::string error_of(const Json& j) {
    try {
        parse_scene_file(j, "s.json");
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

double mean_abs_diff(const Image& a, const Image& b) {
    std::vector<float> ra(std::size_t(a.width()) * 3), rb(ra.size());
    double sum = 0;
    for (int y = 0; y < a.height(); ++y) {
        a.get_row(y, ra.data()), b.get_row(y, rb.data());
        for (std::size_t i = 0; i < ra.size(); ++i) sum += std::fabs(double(ra[i]) - rb[i]);
    }
    return sum / (double(a.width()) * a.height() * 3);
}

Image render(const Json& j) {
    const SceneFile f = parse_scene_file(j, "s.json");
    return render_scene_file(f, load_scene_textures(f));
}

}  // namespace

TEST_CASE("scene file relief and solid keys are strict", "[scene_file][relief]") {
    Json good = sphere_scene();
    Json& m = good["objects"][0]["material"];
    m["bump"] = {{"file", heights_file()}, {"scale", 0.05}};
    m["normal_map"] = {{"heights", heights_file()}, {"strength", 4}, {"convention", "dx"}};
    m["displace"] = {{"file", heights_file()}, {"scale", 0.1}, {"tessellation", 64}};
    REQUIRE(error_of(good).empty());
    auto with = [&](const std::string& ptr, const Json& v) {
        Json j = good;
        j[Json::json_pointer(ptr)] = v;
        return error_of(j);
    };
    const std::string mat = "/objects/0/material/";
    CHECK_THAT(with(mat + "bump/scale", "x"), Catch::Contains("objects[0].material.bump.scale: expected a number in [-100, 100]"));
    CHECK_THAT(with(mat + "bump/file", "nope.png"), Catch::Contains("objects[0].material.bump.file: no such file"));
    CHECK_THAT(with(mat + "bump/height", 1), Catch::Contains("objects[0].material.bump: unknown key \"height\""));
    CHECK_THAT(with(mat + "bump", Json{{"scale", 1}}), Catch::Contains("objects[0].material.bump: missing key \"file\""));
    CHECK_THAT(with(mat + "normal_map/file", heights_file()),
               Catch::Contains("objects[0].material.normal_map: expected exactly one of \"file\" and \"heights\""));
    CHECK_THAT(with(mat + "normal_map/convention", "up"), Catch::Contains("objects[0].material.normal_map.convention: \"up\""));
    CHECK_THAT(with(mat + "normal_map", Json{{"file", heights_file()}, {"strength", 2}}),
               Catch::Contains("objects[0].material.normal_map.strength: applies to \"heights\" only"));
    CHECK_THAT(with(mat + "displace/tessellation", 2), Catch::Contains("objects[0].material.displace.tessellation: expected an integer in [3, 8192]"));
    CHECK_THAT(with(mat + "solid", Json{{"pattern", "marble"}, {"colour", 1}}),
               Catch::Contains("objects[0].material.solid: unknown key \"colour\""));
    CHECK_THAT(with(mat + "solid", Json{{"octaves", 40}}), Catch::Contains("objects[0].material.solid.octaves: expected an integer in [1, 32]"));
    CHECK_THAT(with(mat + "solid", Json{{"frequency", NAN}}), Catch::Contains("objects[0].material.solid.frequency: expected a number"));
    Json textured = good;
    textured["objects"][0]["material"]["texture"] = heights_file();
    textured["objects"][0]["material"]["solid"] = {{"pattern", "wood"}};
    CHECK_THAT(error_of(textured), Catch::Contains("objects[0].material.solid: a solid texture replaces \"texture\""));
    Json plane = good;
    plane["objects"][0]["shape"] = "plane";
    CHECK_THAT(error_of(plane), Catch::Contains("objects[0].material.displace: needs a sphere, cylinder or vase"));
}

TEST_CASE("scene file relief renders: bump and normal maps change the inside, displacement the outline", "[scene_file][relief]") {
    const Json plain = sphere_scene();
    const SceneFile pf = parse_scene_file(plain, "s.json");
    std::vector<int> cover;
    rasterize_scene_file(pf, &cover);
    const Image base = render(plain);
    for (const char* key : {"bump", "normal_map"}) {
        Json j = plain;
        j["objects"][0]["material"][key] = {{key == std::string("bump") ? "file" : "heights", heights_file()}};
        if (key == std::string("bump")) j["objects"][0]["material"]["bump"]["scale"] = 0.2;
        else j["objects"][0]["material"]["normal_map"]["strength"] = 8;
        std::vector<int> c;
        rasterize_scene_file(parse_scene_file(j, "s.json"), &c);
        CHECK(c == cover);  // the outline stays
        CHECK(mean_abs_diff(render(j), base) > 0.005);
    }
    Json d = plain;
    d["objects"][0]["material"]["displace"] = {{"file", heights_file()}, {"scale", 0.3}, {"tessellation", 96}};
    std::vector<int> c;
    rasterize_scene_file(parse_scene_file(d, "s.json"), &c);
    CHECK(c != cover);
}

TEST_CASE("scene file solids per pixel follow the shape through its transform", "[scene_file][relief]") {
    // The same sphere twice as large and twice as far looks the same from the origin: in its own
    // frame it shows the same marble at the same footprints (unlit: the label is the solid).
    Json near = sphere_scene();
    near["objects"][0]["material"]["role"] = "replace";
    near["objects"][0]["material"]["solid"] = {{"pattern", "marble"}, {"octaves", 8}, {"frequency", 3}};
    Json far = near;
    far["objects"][0]["distance"] = 0;
    far["objects"][0]["transform"] = {{"scale", 2}, {"translate", {0, 0, 8}}};
    const Image a = render(near), b = render(far);
    CHECK(mean_abs_diff(a, b) < 2e-3);
    Json moved = near;  // not undoing the scale would show other marble: a real difference
    moved["objects"][0]["material"]["solid"]["frequency"] = 6;
    CHECK(mean_abs_diff(a, render(moved)) > 10 * mean_abs_diff(a, b));
}

TEST_CASE("texneeds: relief matters only when lit, and solids show fewer octaves far away", "[scene_file][texneeds][relief]") {
    Json j = sphere_scene();
    j["objects"][0]["material"]["normal_map"] = {{"heights", heights_file()}};
    CHECK(scene_needs(parse_scene_file(j, "s.json")).textures.at(0).matters);
    Json dark = j;
    dark["lights"] = Json::array();
    CHECK_FALSE(scene_needs(parse_scene_file(dark, "s.json")).textures.at(0).matters);
    Json label = j;
    label["objects"][0]["material"]["role"] = "replace";
    label["objects"][0]["material"]["texture"] = heights_file();
    const SceneNeeds ln = scene_needs(parse_scene_file(label, "s.json"));
    CHECK_FALSE(ln.textures.at(1).matters);
    CHECK(ln.textures.at(1).slot == MapSlot::normal);

    auto solid = [](double distance) {
        Json s = sphere_scene();
        s["objects"][0]["distance"] = distance;
        s["objects"][0]["material"]["solid"] = {{"pattern", "fbm"}, {"octaves", 10}, {"frequency", 1}};
        return scene_needs(parse_scene_file(s, "s.json")).solids.at(0);
    };
    const SolidNeeds close = solid(2.5), away = solid(20);
    CHECK(close.pixels > away.pixels);
    // The nearest points (the finest footprints) are 1.5 and 19 units away.
    CHECK(away.footprint_min == Approx(close.footprint_min * 19 / 1.5).epsilon(0.05));
    CHECK(away.octaves < close.octaves);
    CHECK(away.octaves >= 1);
    CHECK(away.max_frequency < close.max_frequency);
    CHECK(away.bake_width < close.bake_width);
    CHECK(close.octaves_planned == 10);
}

TEST_CASE("texbuild plan: heights go through mknormal, unlit normal maps are left out", "[scene_file][texbuild][relief]") {
    Json j = sphere_scene();
    j["objects"][0]["material"]["normal_map"] = {{"heights", heights_file()}, {"strength", 3}};
    j["objects"][0]["material"]["bump"] = {{"file", heights_file()}};
    const SceneFile f = parse_scene_file(j, "s.json");
    const AssetGraph g = plan_assets(f, scene_needs(f), {.assets = "/tmp/a", .bin = "/opt/bin"});
    REQUIRE(g.jobs.size() == 2);
    CHECK(g.jobs[0].tool == "mknormal");
    CHECK(g.jobs[1].tool == "mkmip");
    CHECK(g.jobs[1].inputs == g.jobs[0].outputs);
    const auto& a = g.jobs[1].args;
    CHECK(std::find(a.begin(), a.end(), "--normal-map") != a.end());
    const Json& nm = g.scene["objects"][0]["material"]["normal_map"];
    CHECK(nm["roughness"] == "length");
    CHECK_FALSE(nm.contains("heights"));
    CHECK(g.scene["objects"][0]["material"]["bump"]["file"] == heights_file());

    Json dark = j;
    dark["lights"] = Json::array();
    const SceneFile df = parse_scene_file(dark, "s.json");
    const AssetGraph dg = plan_assets(df, scene_needs(df), {.assets = "/tmp/a", .bin = "/opt/bin"});
    CHECK(dg.jobs.empty());
    CHECK_FALSE(dg.scene["objects"][0]["material"].contains("normal_map"));
    CHECK_FALSE(dg.scene["objects"][0]["material"].contains("bump"));
    const AssetGraph full = plan_assets(df, scene_needs(df), {.assets = "/tmp/a", .bin = "/opt/bin", .full = true});
    CHECK(full.jobs.size() == 2);
}

TEST_CASE("scene file vase bakes carve the vase's own profile", "[scene_file][texbuild][relief]") {
    Json j = sphere_scene();
    j["objects"][0]["shape"] = "vase";
    j["objects"][0]["profile"] = {0.5, 0.9, 0.4};
    j["objects"][0]["unit_v"] = true;
    j["objects"][0]["material"]["texture"] = {{"bake", {{"pattern", "marble"}, {"resolution", 256}}}};
    const SceneFile f = parse_scene_file(j, "s.json");
    const TextureSource& t = f.textures.at(0);
    REQUIRE(t.bake);
    CHECK(t.bake->surface.kind == SurfaceKind::revolution);
    CHECK(t.bake->surface.profile == std::vector<double>{0.5, 0.9, 0.4});
    const AssetGraph g = plan_assets(f, scene_needs(f), {.assets = "/tmp/a", .bin = "/opt/bin"});
    const auto& a = g.jobs.at(0).args;
    REQUIRE(std::find(a.begin(), a.end(), "--profile") != a.end());
    CHECK(*(std::find(a.begin(), a.end(), "--profile") + 1) == "0.5,0.9,0.4");
    Json sphere = j;
    sphere["objects"][0]["shape"] = "sphere";
    sphere["objects"][0].erase("profile");
    sphere["objects"][0]["material"]["texture"]["bake"]["surface"] = "revolution";
    CHECK_THAT(error_of(sphere), Catch::Contains("objects[0].material.texture.bake.surface: a revolution bake needs the object to be a vase"));
}
