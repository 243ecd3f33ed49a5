// parvo/scene_file.h — JSON scene files: camera, objects, materials, textures, sampling, lights.
//
//   parvo::SceneFile f = parvo::load_scene_file("data/scenes/brick_near.json");
//   parvo::SceneTextures t = parvo::load_scene_textures(f);     // files read, bakes baked
//   parvo::Image img = parvo::render_scene_file(f, t);            // linear RGB float
//
//   {"camera": {"position": [0,0,0], "target": [0,0,1], "up": [0,1,0], "fov": 60,
//               "resolution": [512, 384]},
//    "sampling": {"method": "trilinear", "lod_formula": "footprint", "lod_bias": 0},
//    "lights": [{"position": [-4,6,-2], "intensity": [1,1,1]}], "ambient": [1,1,1],
//    "objects": [{"shape": "plane", "angle": 0, "distance": 3, "tiles": 1,
//                 "transform": {"translate": [0,0,0], "rotate": [0,30,0], "scale": 1},
//                 "material": {"role": "diffuse", "ka": 0.15, "ks": 0.25, "shininess": 24,
//                              "texture": {"file": "../bricks.png", "wrap": "periodic"}}}]}
//
// Objects: "shape" (plane, sphere, cylinder, vase; angle, distance, tiles, segments, unit_v
// and profile as in SceneOptions) or "mesh" (an OBJ with UVs; v flipped as bake does). The
// transform applies scale, then rotations about x, y, z (degrees), then translation. Textures ("texture",
// "ks_map", "shininess_map") are a path, or {"file": path, "wrap", "filter"}, or
// {"bake": {pattern, seed, frequency, octaves, stripes, amplitude, ramp, surface, ...,
// "resolution"}} — a solid texture carved into the object's UV layout (bake.h).
//
// Strict: an unknown key, a wrong type, a missing file, a non-finite or out-of-range number is
// a parvo::Error naming the file and the key path ("objects[1].material.ks: expected a number
// in [0, 10], got \"x\""). Relative paths are relative to the scene file; a top-level
// "comment" string is ignored.
//
// Pitfalls: all objects share the sampling options and the lights; the supersampled reference
// (render_reference) takes one material, so it is offered for one-object scenes only.
#pragma once
#include <parvo/bake.h>
#include <parvo/filter.h>
#include <parvo/render.h>
#include <parvo/report.h>

#include <optional>
#include <string>
#include <vector>

namespace parvo {

enum class MapSlot { color, ks, shininess };
template <> struct EnumNames<MapSlot> {
    static constexpr std::string_view what = "map";
    static constexpr std::pair<MapSlot, std::string_view> names[] = {
        {MapSlot::color, "texture"}, {MapSlot::ks, "ks_map"}, {MapSlot::shininess, "shininess_map"}};
};

struct BakeSource {
    Pattern pattern = Pattern::marble;
    Solid solid;             // octaves 0 = auto
    std::string ramp;        // bake-noise --ramp text; empty: scalar (marble: "marble")
    Surface surface;         // sphere, cylinder or plane (mesh bakes are not offered)
    bool tileable = false;
    int resolution = 1024;   // the largest bake the scene may ask for (square)
};

struct TextureSource {
    std::string key;         // key path in the scene file, e.g. "objects[0].material.texture"
    std::string file;        // absolute or relative to the working directory; empty for bakes
    std::optional<BakeSource> bake;
    Wrap wrap{WrapMode::periodic, WrapMode::periodic};
    Filter filter = Filter::box;
    bool raw = false;        // data maps (ks, shininess): never linearized
};

struct SceneObject {
    std::vector<MeshVertex> vertices;
    std::vector<std::array<int, 3>> triangles;
    Material material;
    int maps[3] = {-1, -1, -1};  // index into SceneFile::textures by MapSlot, -1 = none
    std::string shape;           // "plane", "sphere", "cylinder" or "mesh"
};

struct SceneFile {
    std::string path, dir;  // the file and its directory
    int width = 512, height = 384;
    Camera camera;
    std::vector<Light> lights = {Light{}};
    Vec3 ambient{1, 1, 1}, background{0.02, 0.02, 0.03};
    SampleOptions sample;
    std::vector<SceneObject> objects;
    std::vector<TextureSource> textures;
    Json json;              // the parsed document (texbuild rewrites its texture entries)

    // All objects as one mesh; Scene::material is the first object's.
    Scene scene() const;
};

SceneFile load_scene_file(const std::string& path);
SceneFile parse_scene_file(const Json& doc, const std::string& path);  // path: for messages and dir

// One Texture per SceneFile::textures entry. `base` gives every texture its read options (the
// memory cap) and non-finite policy (pyramid.fix_nan); the file sets wrap, filter and raw.
std::vector<Texture> load_scene_textures(const SceneFile& f, const TextureOptions& base = {});

// The object's maps as shade() and render_reference() take them (textures as loaded above).
Maps object_maps(const SceneObject& o, const std::vector<Texture>& textures);

// G-buffer of every object; `object` gets each pixel's object index (-1: background).
GBuffer rasterize_scene_file(const SceneFile& f, std::vector<int>* object = nullptr);
Image render_scene_file(const SceneFile& f, const std::vector<Texture>& textures, RenderStats* stats = nullptr);

}  // namespace parvo
