// Scene files: strict parsing with key-path errors; texneeds known answers on simple scenes.
#include <catch2/catch.hpp>

#include <parvo/asset_graph.h>
#include <parvo/io.h>
#include <parvo/mktex.h>
#include <parvo/needs.h>

#include "test_util.h"

#include <cmath>
#include <unistd.h>
#include <fstream>

using namespace parvo;

namespace {

// A 512² texture file and a one-plane scene facing the camera at `distance`.
std::string texture_file() {
    static const std::string path = [] {
        // One folder per process: ctest runs the test cases as parallel processes.
        const auto dir = test::temp_dir("scene_file_" + std::to_string(::getpid()));
        const std::string p = (dir / "t512.png").string();
        write_image(p, test::random_image(512, 512, 3, DataType::uint8, 7));
        return p;
    }();
    return path;
}

Json plane_scene(double distance, const std::string& method = "trilinear") {
    Json j = Json::parse(R"({"camera": {"resolution": [512, 384], "fov": 60},
                             "objects": [{"shape": "plane", "angle": 0, "tiles": 1,
                                          "material": {"texture": {"wrap": "periodic"}}}]})");
    j["sampling"]["method"] = method;
    j["objects"][0]["distance"] = distance;
    j["objects"][0]["material"]["texture"]["file"] = texture_file();
    return j;
}

std::string error_of(const Json& j) {
    try {
        parse_scene_file(j, "s.json");
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

// Distance at which one texel of a 512² texture (one repeat per unit) covers one pixel of a
// 384-pixel-high, 60° view: 2·d·tan 30° world units over 384 pixels = 1/512 per pixel.
const double kOne = 384.0 / (512.0 * 2.0 * std::tan(M_PI / 6));

}  // namespace

TEST_CASE("scene file errors name the key path", "[scene_file]") {
    const Json good = plane_scene(3);
    REQUIRE(error_of(good).empty());
    auto with = [&](const std::string& ptr, const Json& v) {
        Json j = good;
        j[Json::json_pointer(ptr)] = v;
        return error_of(j);
    };
    CHECK_THAT(with("/objects/0/material/ks", "x"),
               Catch::Contains("s.json: objects[0].material.ks: expected a number in [0, 10], got \"x\""));
    CHECK_THAT(with("/objects/0/material/ks", 11), Catch::Contains("objects[0].material.ks: expected a number in [0, 10]"));
    CHECK_THAT(with("/objects/0/material/kss", 1), Catch::Contains("objects[0].material: unknown key \"kss\""));
    CHECK_THAT(with("/camera/fov", 1e300), Catch::Contains("camera.fov: expected a number in [1, 170], got 1e+300"));
    CHECK_THAT(with("/camera/resolution", Json::array({512, 2.5})), Catch::Contains("camera.resolution[1]: expected an integer"));
    CHECK_THAT(with("/camera/position", Json::array({0, 0})), Catch::Contains("camera.position: expected [x, y, z]"));
    CHECK_THAT(with("/objects/0/distance", 1e7), Catch::Contains("objects[0].distance: expected a number in [0, 1000000], got 10000000"));
    CHECK_THAT(with("/objects/0/shape", "cube"), Catch::Contains("objects[0].shape: \"cube\" is not a scene"));
    CHECK_THAT(with("/objects/0/material/texture/file", "nope.png"), Catch::Contains("objects[0].material.texture.file: no such file"));
    CHECK_THAT(with("/objects/0/material/texture/wrap", "sideways"), Catch::Contains("objects[0].material.texture.wrap:"));
    CHECK_THAT(with("/objects/0/material/texture/sat", "nope.sat.exr"),
               Catch::Contains("objects[0].material.texture.sat: no such file"));
    CHECK_THAT(with("/objects/0/material/texture/sat", 1), Catch::Contains("objects[0].material.texture.sat: expected"));
    CHECK_THAT(with("/sampling/method", 3), Catch::Contains("sampling.method: expected a string, got 3"));
    CHECK_THAT(with("/lights", Json::array({Json{{"position", {0, 0, "a"}}}})),
               Catch::Contains("lights[0].position[2]: expected a number"));
    CHECK_THAT(with("/objects", Json::array()), Catch::Contains("objects: expected a non-empty list"));
    CHECK_THAT(with("/extra", 1), Catch::Contains("top level: unknown key \"extra\""));
    CHECK_THAT(with("/objects/0/mesh", "m.obj"), Catch::Contains("objects[0]: expected exactly one of \"shape\" and \"mesh\""));
    CHECK_THAT(with("/objects/0/material/texture", Json{{"bake", {{"octaves", 40}}}}),
               Catch::Contains("objects[0].material.texture.bake.octaves: expected an integer in [1, 32]"));

    // NaN and infinity cannot be written in JSON; the library's own documents can hold them.
    Json nan = good;
    nan["objects"][0]["material"]["ka"] = std::nan("");
    CHECK_THAT(error_of(nan), Catch::Contains("objects[0].material.ka: expected a number in [0, 10]"));
    Json inf = good;
    inf["sampling"]["lod_bias"] = INFINITY;
    CHECK_THAT(error_of(inf), Catch::Contains("sampling.lod_bias: expected a number in [-16, 16]"));

    const auto dir = test::temp_dir("scene_file_bad");
    const std::string bad = (dir / "bad.json").string();
    std::ofstream(bad) << "{\"camera\": ";
    CHECK_THROWS_WITH(load_scene_file(bad), Catch::Contains("bad.json: not valid JSON"));
    CHECK_THROWS_WITH(load_scene_file((dir / "absent.json").string()), Catch::Contains("absent.json: cannot open"));
    // Numbers beyond double range in the text itself, and huge integers.
    const std::string huge = (dir / "huge.json").string();
    std::ofstream(huge) << R"({"camera": {"fov": 1e400}, "objects": [{"shape": "sphere"}]})";
    CHECK_THROWS_WITH(load_scene_file(huge), Catch::Contains("huge.json: not valid JSON") && Catch::Contains("1e400"));
    std::ofstream(huge) << R"({"camera": {"resolution": [99999999999999999999, 4]}, "objects": [{"shape": "sphere"}]})";
    CHECK_THROWS_WITH(load_scene_file(huge), Catch::Contains("camera.resolution[0]: expected an integer in [1, 16384]"));
}

TEST_CASE("scene file objects, transforms and relative paths", "[scene_file]") {
    Json j = plane_scene(3);
    j["objects"][0]["transform"] = {{"translate", {0, 0, 2}}, {"rotate", {0, 90, 0}}, {"scale", 2}};
    const SceneFile f = parse_scene_file(j, "s.json");
    REQUIRE(f.objects.size() == 1);
    // make_scene centres the plane at z = 3; scaled by 2, turned 90° about y, moved 2 along z.
    double cz = 0, cx = 0;
    for (const MeshVertex& v : f.objects[0].vertices) cx += v.p.x / 4, cz += v.p.z / 4;
    CHECK(cx == Approx(6).margin(1e-6));
    CHECK(cz == Approx(2).margin(1e-6));
    CHECK(std::abs(f.objects[0].vertices[0].n.x) == Approx(1));
}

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
    CHECK(clamped.drop_finest == 0);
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

TEST_CASE("mkmip region: texels outside the uv rectangle become 0, across a periodic edge", "[scene_file][mkmip]") {
    Image img(16, 4, 1, DataType::float32);
    std::vector<float> ones(16, 1.f);
    for (int y = 0; y < 4; ++y) img.set_row(y, ones.data());
    // u in [-0.1, 0.1] wraps: columns 0..1 and 14..15 touch it; v [0.3, 0.6] touches rows 1..2.
    zero_outside(img, {-0.1, 0.3, 0.1, 0.6}, Wrap{WrapMode::periodic, WrapMode::clamp});
    std::vector<float> row(16);
    for (int y = 0; y < 4; ++y) {
        img.get_row(y, row.data());
        for (int x = 0; x < 16; ++x) {
            const bool keep = (y == 1 || y == 2) && (x <= 1 || x >= 14);
            CHECK(row[std::size_t(x)] == (keep ? 1.f : 0.f));
        }
    }
}

TEST_CASE("texneeds: the uv region of a near wall is the arc it shows", "[scene_file][texneeds]") {
    const TextureNeeds n = scene_needs(parse_scene_file(plane_scene(0.5 * kOne), "s.json")).textures.at(0);
    CHECK_FALSE(n.region_full);
    // Half the one-texel distance: 256 of 512 columns across, centred on u = 0 (so it wraps).
    CHECK(n.region[2] - n.region[0] == Approx(0.5).margin(3.0 / 512));
    const double start = std::fmod(n.region[0] + 0.25 + 1, 1.0);  // circular distance to u = -0.25
    CHECK(std::min(start, 1 - start) == Approx(0).margin(3.0 / 512));
}

TEST_CASE("scene file OBJ meshes: flat triangles, v flipped, errors named", "[scene_file]") {
    const auto dir = test::temp_dir("scene_file_obj");
    const std::string obj = (dir / "quad.obj").string();
    std::ofstream(obj) << "v -1 -1 3\nv 1 -1 3\nv 1 1 3\nv -1 1 3\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                          "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";
    Json j = plane_scene(3);
    j["objects"][0].erase("shape");
    for (const char* k : {"angle", "distance", "tiles"}) j["objects"][0].erase(k);
    j["objects"][0]["mesh"] = obj;
    const SceneFile f = parse_scene_file(j, "s.json");
    REQUIRE(f.objects[0].triangles.size() == 2);
    REQUIRE(f.objects[0].vertices.size() == 6);
    CHECK(f.objects[0].vertices[0].v == Approx(1));  // OBJ v = 0 is the bottom row
    CHECK(std::abs(f.objects[0].vertices[0].n.z) == Approx(1));
    // The quad fills the view's centre: texneeds sees its pixels.
    CHECK(scene_needs(f).textures.at(0).pixels > 1000);
    j["objects"][0]["tiles"] = 2;
    CHECK_THAT(error_of(j), Catch::Contains("objects[0].tiles: applies to built-in shapes only"));
    j["objects"][0].erase("tiles");
    const std::string nouv = (dir / "nouv.obj").string();
    std::ofstream(nouv) << "v 0 0 3\nv 1 0 3\nv 0 1 3\nf 1 2 3\n";
    j["objects"][0]["mesh"] = nouv;
    CHECK_THAT(error_of(j), Catch::Contains("objects[0].mesh: ") && Catch::Contains("texture coordinates"));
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

TEST_CASE("scene file: the vase takes its profile", "[scene_file]") {
    Json j = plane_scene(3);
    j["objects"][0]["shape"] = "vase";
    j["objects"][0]["profile"] = {0.5, 1.0, 0.5};
    const SceneFile f = parse_scene_file(j, "s.json");
    double rmax = 0;
    for (const MeshVertex& v : f.objects[0].vertices) rmax = std::max(rmax, std::hypot(v.p.x, v.p.z - 3));
    CHECK(rmax == Approx(1.0).epsilon(0.02));
    j["objects"][0]["shape"] = "sphere";
    CHECK_THAT(error_of(j), Catch::Contains("objects[0].profile: applies to the vase only"));
}
