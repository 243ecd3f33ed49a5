// parvo/scene_file.h — JSON scene files: camera, objects, materials, textures, sampling, lights.
// (layer: scene)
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
// "resolution"}} — a solid texture carved into the object's UV layout (bake.h; "surface":
// "revolution" on a vase takes its profile).
// Relief and solids (built-in shapes; meshes have no tangent frame):
//   "bump": {"file": heights, "scale": 0.05, "wrap"}       Blinn bump (bump.h), heights raw 0..1
//   "normal_map": {"file": map | "heights": file, "strength": 1, "convention": "gl"|"dx",
//                  "specular_filter": "toksvig", "roughness", "wrap"}
//       "heights": the normal map is made from heights (mknormal --scale strength; texbuild
//       runs mknormal → mkmip --normal-map). "roughness" says what a pyramid file's channel 3
//       holds when its metadata does not (TIFF keeps no parvo: keys): toksvig, vmf, length.
//   "displace": {"file": heights, "scale": 0.1, "tessellation": 512, "wrap"}  moves vertices
//       at load (sphere, cylinder, vase), so the file is read by load_scene_file itself.
//   "solid": {pattern, noise, seed, frequency, octaves (n or "auto"), lacunarity, gain,
//             stripes, amplitude, axis, ramp}  evaluated per pixel at the shape's own-frame
//       point (the transform undone), band-limited by the footprint there; replaces "texture".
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
#include <parvo/bumpmap.h>
#include <parvo/filter.h>
#include <parvo/render.h>
#include <parvo/json.h>

#include <optional>
#include <string>
#include <vector>

namespace parvo {

enum class MapSlot { color, ks, shininess, bump, normal, displace };
template <> struct EnumNames<MapSlot> {
    static constexpr std::string_view what = "map";
    static constexpr std::pair<MapSlot, std::string_view> names[] = {
        {MapSlot::color, "texture"}, {MapSlot::ks, "ks_map"},         {MapSlot::shininess, "shininess_map"},
        {MapSlot::bump, "bump"},     {MapSlot::normal, "normal_map"}, {MapSlot::displace, "displace"}};
};
inline constexpr int kMapSlots = 6;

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
    bool raw = false;        // data maps (ks, shininess, heights, normals): never linearized
    std::string sat;         // a table sat lookups read (mksat --texture); empty: built at load
    MapSlot slot = MapSlot::color;
    // Normal maps: `file` holds heights that mknormal turns into normals (× strength).
    bool heights = false;
    double strength = 1;
    NormalConvention convention = NormalConvention::gl;
    std::optional<NormalRoughness> roughness;  // channel 3 of a pyramid file without metadata
    // Given directly (one_object_scene), not by a scene file:
    bool file_wrap = false;  // the file's own wrap modes (`wrap` is then unused)
    int bricks = 0;          // > 0: the built-in brick texture of this size, no file
};

struct SceneObject {
    std::vector<MeshVertex> vertices;
    std::vector<std::array<int, 3>> triangles;
    Material material;
    int maps[kMapSlots] = {-1, -1, -1, -1, -1, -1};  // into SceneFile::textures by MapSlot, -1 = none
    std::string shape;           // "plane", "sphere", "cylinder", "vase" or "mesh"
    std::optional<Solid> solid;  // per-pixel solid texture
    std::string ramp;            // its colour ramp (text); empty: grey
    DisplaceOptions displace;    // with a "displace" map
    // The shape's own frame (Scene::shape, center, turn, untransform) for object_point().
    Shape frame_shape = Shape::plane;
    Vec3 center;
    double turn = 0;
    Affine untransform;
    std::optional<Surface> layout;  // the shape's UV layout as bake_for_scene carves it (not planes, meshes)
    int index_of(MapSlot s) const { return maps[int(s)]; }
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

// What the textures and solids become in memory, indexed like SceneFile::textures (`maps`:
// pyramids, bakes, bump slopes; `normals`: normal maps) and SceneFile::objects (`solids`).
// Displacement maps were applied by load_scene_file: their entries stay empty.
struct SceneTextures {
    std::vector<Texture> maps;
    std::vector<std::optional<NormalMap>> normals;
    std::vector<std::optional<SolidSampler>> solids;
    std::vector<std::optional<ColorRamp>> ramps;
};
// `base` gives every texture its read options (the memory cap) and non-finite policy
// (pyramid.fix_nan); the file sets wrap, filter and raw.
SceneTextures load_scene_textures(const SceneFile& f, const TextureOptions& base = {});

// One object whose maps are given directly (texrender's options), each source's `slot` saying
// what it is; loaded by load_scene_textures exactly as a scene file's maps are. The geometry,
// camera and lights stay the caller's (SceneOptions); displacement maps go to
// load_height_slopes.
SceneFile one_object_scene(std::vector<TextureSource> maps);

// Height slopes (bump_texture) of a bump or displacement source, as load_scene_textures makes
// them; base.pyramid.fix_nan repairs non-finite heights (none: they are an error).
Texture load_height_slopes(const TextureSource& t, const TextureOptions& base = {});

// The object (index `i`) maps as shade() and render_reference() take them.
Maps object_maps(const SceneFile& f, std::size_t i, const SceneTextures& t);

// G-buffer of every object; `object` gets each pixel's object index (-1: background).
GBuffer rasterize_scene_file(const SceneFile& f, std::vector<int>* object = nullptr);
Image render_scene_file(const SceneFile& f, const SceneTextures& t, RenderStats* stats = nullptr);

}  // namespace parvo
