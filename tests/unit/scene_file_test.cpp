// Scene files: strict parsing with key-path errors, objects, transforms, meshes and shapes.
#include <catch2/catch.hpp>

#include <parvo/io.h>
#include <parvo/needs.h>

#include "plane_scene.h"
#include "test_util.h"

#include <cmath>
#include <fstream>

using namespace parvo;
using test::plane_scene;

namespace {

std::string error_of(const Json& j) {
    try {
        parse_scene_file(j, "s.json");
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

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
