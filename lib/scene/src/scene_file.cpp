// Scene files: strict JSON reading (every key checked, every error names its key path).
#include <parvo/scene_file.h>
#include <parvo/stopwatch.h>

#include "scene_file_internal.h"

#include <parvo/sat.h>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>

namespace parvo {

namespace {

using namespace detail;

constexpr double kPi = std::numbers::pi;

void read_camera(const Node& n, SceneFile& f) {
    n.object({"position", "target", "up", "fov", "near", "resolution"});
    Camera& c = f.camera;
    if (n.has("position")) c.eye = n.at("position").vec3(-kBig, kBig);
    if (n.has("target")) c.target = n.at("target").vec3(-kBig, kBig);
    if (n.has("up")) c.up = n.at("up").vec3(-kBig, kBig);
    if (n.has("fov")) c.fov = n.at("fov").number(1, 170);
    if (n.has("near")) c.near = n.at("near").number(1e-6, 1e3);
    if (n.has("resolution")) {
        const Node r = n.at("resolution");
        if (!r.j.is_array() || r.j.size() != 2) r.fail("expected [width, height], got " + r.got());
        f.width = r.at(std::size_t(0)).integer(1, 16384);
        f.height = r.at(std::size_t(1)).integer(1, 16384);
    }
    if (length(cross(normalize(c.target - c.eye), c.up)) < 1e-9 || length(c.target - c.eye) == 0)
        n.fail("target must differ from position and up must not be parallel to the view direction");
}

void read_sampling(const Node& n, SampleOptions& s) {
    n.object({"method", "lod_formula", "lod_bias", "min_lod", "max_lod", "max_aniso", "ewa_alpha"});
    if (n.has("method")) s.method = n.at("method").name<Method>();
    if (n.has("lod_formula")) s.lod.formula = n.at("lod_formula").name<LodFormula>();
    if (n.has("lod_bias")) s.lod.bias = float(n.at("lod_bias").number(-16, 16));
    if (n.has("min_lod")) s.lod.min_lod = float(n.at("min_lod").number(0, 64));
    if (n.has("max_lod")) s.lod.max_lod = float(n.at("max_lod").number(0, 64));
    if (n.has("max_aniso")) s.max_aniso = n.at("max_aniso").integer(1, 64);
    if (n.has("ewa_alpha")) s.ewa_alpha = float(n.at("ewa_alpha").number(0.01, 100));
}

}  // namespace

void detail::read_solid_keys(const Node& n, Solid& s, std::string& ramp) {
    if (n.has("pattern")) s.pattern = n.at("pattern").name<Pattern>();
    if (n.has("noise")) s.noise = n.at("noise").name<NoiseType>();
    if (n.has("seed")) s.seed = std::uint64_t(n.at("seed").integer(0, 1 << 30));
    if (n.has("frequency")) s.frequency = n.at("frequency").number(1e-6, 1e6);
    s.octaves = 0;
    if (n.has("octaves")) {
        const Node o = n.at("octaves");
        if (!(o.j.is_string() && o.j.get<std::string>() == "auto")) s.octaves = o.integer(1, kMaxOctaves);
    }
    if (n.has("lacunarity")) s.lacunarity = n.at("lacunarity").number(1.01, 16);
    if (n.has("gain")) s.gain = n.at("gain").number(1e-3, 1);
    if (n.has("stripes")) s.stripes = n.at("stripes").number(0, 1e4);
    if (n.has("amplitude")) s.amplitude = n.at("amplitude").number(0, 1e4);
    if (n.has("axis")) s.axis = n.at("axis").vec3(-kBig, kBig);
    ramp = s.pattern == Pattern::marble ? "marble" : "";
    if (n.has("ramp")) {
        ramp = n.at("ramp").string();
        try {
            if (ramp != "none") parse_ramp(ramp);
        } catch (const std::exception& e) {
            n.at("ramp").fail(e.what());
        }
        if (ramp == "none") ramp.clear();
    }
}

namespace {

// `profile`: the vase's radii when the object is one (a "revolution" bake follows them).
BakeSource read_bake(const Node& n, const std::string& shape, const std::vector<double>* profile) {
    std::vector<std::string_view> keys = solid_keys();
    keys.insert(keys.end(), {"surface", "center", "radius", "height", "origin", "u", "v", "tileable", "resolution"});
    n.object(keys);
    BakeSource b;
    Solid& s = b.solid;
    read_solid_keys(n, s, b.ramp);
    b.pattern = s.pattern;
    Surface& g = b.surface;
    g.kind = shape == "sphere"     ? SurfaceKind::sphere
             : shape == "cylinder" ? SurfaceKind::cylinder
             : shape == "vase"     ? SurfaceKind::revolution
                                   : SurfaceKind::plane;
    if (n.has("surface")) g.kind = n.at("surface").name<SurfaceKind>();
    if (g.kind == SurfaceKind::mesh) n.at("surface").fail("bakes in scene files carve a sphere, cylinder, vase or plane");
    if (g.kind == SurfaceKind::revolution) {
        if (!profile) (n.has("surface") ? n.at("surface") : n).fail("a revolution bake needs the object to be a vase");
        g.profile = *profile;
        g.radius = 1, g.height = 3;  // make_scene's vase
    }
    if (n.has("center")) g.center = n.at("center").vec3(-kBig, kBig);
    if (n.has("radius")) g.radius = n.at("radius").number(1e-6, kBig);
    if (n.has("height")) g.height = n.at("height").number(1e-6, kBig);
    if (n.has("origin")) g.origin = n.at("origin").vec3(-kBig, kBig);
    if (n.has("u")) g.u_axis = n.at("u").vec3(-kBig, kBig);
    if (n.has("v")) g.v_axis = n.at("v").vec3(-kBig, kBig);
    if (n.has("tileable")) b.tileable = n.at("tileable").boolean();
    if (n.has("resolution")) b.resolution = n.at("resolution").integer(1, 16384);
    try {
        SolidSampler check(s);
        if (b.tileable) bake_tile(g);
    } catch (const std::exception& e) {
        n.fail(e.what());
    }
    return b;
}

int read_texture(const Node& n, SceneFile& f, MapSlot slot, const std::string& shape, const std::vector<double>* profile) {
    TextureSource t;
    t.key = n.path;
    t.raw = slot != MapSlot::color;
    t.slot = slot;
    if (n.j.is_string()) {
        t.file = n.existing_file(f.dir);
    } else {
        n.object({"file", "bake", "wrap", "filter", "sat"});
        if (n.has("file") == n.has("bake")) n.fail("expected exactly one of \"file\" and \"bake\"");
        if (n.has("file")) t.file = n.at("file").existing_file(f.dir);
        if (n.has("bake")) t.bake = read_bake(n.at("bake"), shape, profile);
        if (n.has("wrap")) t.wrap = read_wrap(n.at("wrap"));
        if (n.has("filter")) t.filter = n.at("filter").name<Filter>();
        if (n.has("sat")) t.sat = n.at("sat").existing_file(f.dir);
    }
    f.textures.push_back(t);
    return int(f.textures.size()) - 1;
}

void read_material(const Node& n, SceneFile& f, SceneObject& o, const SceneOptions* so) {
    n.object({"role", "ka", "kd", "ks", "shininess", "texture", "ks_map", "shininess_map", "bump", "normal_map",
              "displace", "solid"});
    Material& m = o.material;
    if (n.has("role")) m.role = n.at("role").name<TextureRole>();
    if (n.has("ka")) m.ka = n.at("ka").number(0, 10);
    if (n.has("kd")) m.kd = n.at("kd").vec3(0, 10);
    if (n.has("ks")) m.ks = n.at("ks").number(0, 10);
    if (n.has("shininess")) m.shininess = n.at("shininess").number(0, 1e4);
    const std::vector<double>* profile = so && so->shape == Shape::vase ? &so->profile : nullptr;
    for (MapSlot slot : {MapSlot::color, MapSlot::ks, MapSlot::shininess}) {
        const std::string key(to_string(slot));
        if (n.has(key)) o.maps[int(slot)] = read_texture(n.at(key), f, slot, o.shape, profile);
    }
    read_relief(n, f, o, so != nullptr);
}

// OBJ triangles as a flat-shaded mesh (one vertex per corner), v flipped to rows as bake does.
void mesh_object(const Mesh& m, SceneObject& o) {
    for (const Mesh::Triangle& t : m.triangles) {
        const Vec3 a = m.positions[std::size_t(t.p[0])], b = m.positions[std::size_t(t.p[1])],
                   c = m.positions[std::size_t(t.p[2])];
        const Vec3 nrm = normalize(cross(b - a, c - a));
        const int base = int(o.vertices.size());
        for (int k = 0; k < 3; ++k) {
            const auto& uv = m.uvs.empty() ? std::array<double, 2>{0, 0} : m.uvs[std::size_t(t.uv[k])];
            MeshVertex v;  // tangents stay 0: OBJ meshes carry no tangent frame
            v.p = m.positions[std::size_t(t.p[k])], v.n = nrm, v.u = uv[0], v.v = 1 - uv[1];
            o.vertices.push_back(v);
        }
        o.triangles.push_back({base, base + 1, base + 2});
    }
}

Vec3 rotate(Vec3 p, const Vec3& deg) {
    const double ax = deg.x * kPi / 180, ay = deg.y * kPi / 180, az = deg.z * kPi / 180;
    p = {p.x, p.y * std::cos(ax) - p.z * std::sin(ax), p.y * std::sin(ax) + p.z * std::cos(ax)};
    p = {p.x * std::cos(ay) + p.z * std::sin(ay), p.y, -p.x * std::sin(ay) + p.z * std::cos(ay)};
    return {p.x * std::cos(az) - p.y * std::sin(az), p.x * std::sin(az) + p.y * std::cos(az), p.z};
}

void read_transform(const Node& n, SceneObject& o) {
    n.object({"translate", "rotate", "scale"});
    Vec3 t, r, s{1, 1, 1};
    if (n.has("translate")) t = n.at("translate").vec3(-kBig, kBig);
    if (n.has("rotate")) r = n.at("rotate").vec3(-3600, 3600);
    if (n.has("scale")) {
        const Node sc = n.at("scale");
        if (sc.j.is_number()) {
            const double k = sc.number(1e-6, kBig);
            s = {k, k, k};
        } else {
            s = sc.vec3(1e-6, kBig);
        }
    }
    // The inverse, for solids in the shape's frame: p = S⁻¹·Rᵀ·(p' − t), Rᵀ's rows = R's columns.
    for (int i = 0; i < 3; ++i) {
        Vec3 e;
        e[i] = 1;
        o.untransform.row[i] = rotate(e, r) * (1 / s[i]);
        o.untransform.offset[i] = -dot(o.untransform.row[i], t);
    }
    for (MeshVertex& v : o.vertices) {
        v.p = rotate({v.p.x * s.x, v.p.y * s.y, v.p.z * s.z}, r) + t;
        v.n = normalize(rotate({v.n.x / s.x, v.n.y / s.y, v.n.z / s.z}, r));  // inverse transpose
        v.dpdu = rotate({v.dpdu.x * s.x, v.dpdu.y * s.y, v.dpdu.z * s.z}, r);
        v.dpdv = rotate({v.dpdv.x * s.x, v.dpdv.y * s.y, v.dpdv.z * s.z}, r);
    }
}

SceneObject read_object(const Node& n, SceneFile& f) {
    n.object({"shape", "mesh", "angle", "distance", "tiles", "segments", "profile", "unit_v", "transform", "material"});
    if (n.has("shape") == n.has("mesh")) n.fail("expected exactly one of \"shape\" and \"mesh\"");
    SceneObject o;
    if (n.has("mesh")) {
        for (const char* k : {"angle", "distance", "tiles", "segments", "profile", "unit_v"})
            if (n.has(k)) n.at(k).fail("applies to built-in shapes only");
        const Node m = n.at("mesh");
        const std::string path = m.existing_file(f.dir);
        Mesh mesh;
        try {
            mesh = read_obj(path);
        } catch (const std::exception& e) {
            m.fail(e.what());
        }
        if (mesh.triangles.empty()) m.fail("the mesh has no triangles");
        if (mesh.uvs.empty()) m.fail("the mesh has no texture coordinates");
        mesh_object(mesh, o);
        o.shape = "mesh";
    } else {
        SceneOptions so;
        so.shape = n.at("shape").name<Shape>();
        if (n.has("angle")) so.angle = n.at("angle").number(-360, 360);
        if (n.has("distance")) so.distance = n.at("distance").number(0, kBig);
        if (n.has("tiles")) so.tiles = n.at("tiles").number(1e-4, 1e4);
        if (n.has("segments")) so.segments = n.at("segments").integer(3, 4096);
        if (n.has("unit_v")) so.unit_v = n.at("unit_v").boolean();
        if (n.has("profile")) {
            const Node pr = n.at("profile");
            if (so.shape != Shape::vase) pr.fail("applies to the vase only");
            if (!pr.j.is_array() || pr.j.size() < 2 || pr.j.size() > 1024) pr.fail("expected 2 to 1024 radii, got " + pr.got());
            so.profile.clear();
            for (std::size_t i = 0; i < pr.j.size(); ++i) so.profile.push_back(pr.at(i).number(1e-6, kBig));
        }
        o.shape = std::string(to_string(so.shape));
        if (n.has("material")) read_material(n.at("material"), f, o, &so);
        const int d = o.index_of(MapSlot::displace);
        if (d >= 0 && so.shape == Shape::plane)
            n.at("material").at("displace").fail("needs a sphere, cylinder or vase (the plane is two triangles)");
        std::optional<Texture> slopes;
        if (d >= 0) slopes = load_height_slopes(f.textures[std::size_t(d)]);
        so.displace = o.displace;
        Scene s = make_scene(so, slopes ? &*slopes : nullptr);
        o.vertices = std::move(s.vertices);
        o.triangles = std::move(s.triangles);
        o.frame_shape = s.shape, o.center = s.center, o.turn = s.turn;
        if (so.shape != Shape::plane) {
            Surface g;  // render.h's bake_for_scene
            g.kind = so.shape == Shape::sphere ? SurfaceKind::sphere : so.shape == Shape::cylinder ? SurfaceKind::cylinder : SurfaceKind::revolution;
            g.radius = 1, g.height = 3;
            if (so.shape == Shape::vase) g.profile = so.profile;
            o.layout = g;
        }
    }
    if (o.shape == "mesh" && n.has("material")) read_material(n.at("material"), f, o, nullptr);
    if (n.has("transform")) read_transform(n.at("transform"), o);
    return o;
}

}  // namespace

namespace {

void frame_of(const SceneObject& o, Scene& s) {
    s.shape = o.frame_shape, s.center = o.center, s.turn = o.turn, s.untransform = o.untransform;
}

}  // namespace

SceneFile parse_scene_file(const Json& doc, const std::string& path) {
    SceneFile f;
    f.path = path;
    f.dir = fs::path(path).parent_path().string();
    if (f.dir.empty()) f.dir = ".";
    f.json = doc;
    const Node root{doc, "", path};
    root.object({"camera", "sampling", "lights", "ambient", "background", "objects", "comment"});
    if (root.has("comment")) root.at("comment").string();
    if (root.has("camera")) read_camera(root.at("camera"), f);
    if (root.has("sampling")) read_sampling(root.at("sampling"), f.sample);
    if (root.has("ambient")) f.ambient = root.at("ambient").vec3(0, 1e6);
    if (root.has("background")) f.background = root.at("background").vec3(0, 1e6);
    if (root.has("lights")) {
        const Node l = root.at("lights");
        if (!l.j.is_array()) l.fail("expected a list of lights, got " + l.got());
        f.lights.clear();
        for (std::size_t i = 0; i < l.j.size(); ++i) {
            const Node li = l.at(i);
            li.object({"position", "intensity"});
            Light light;
            if (li.has("position")) light.position = li.at("position").vec3(-kBig, kBig);
            if (li.has("intensity")) light.intensity = li.at("intensity").vec3(0, 1e6);
            f.lights.push_back(light);
        }
    }
    if (!root.has("objects")) root.fail("missing key \"objects\"");
    const Node objs = root.at("objects");
    if (!objs.j.is_array() || objs.j.empty()) objs.fail("expected a non-empty list of objects, got " + objs.got());
    for (std::size_t i = 0; i < objs.j.size(); ++i) f.objects.push_back(read_object(objs.at(i), f));
    return f;
}

SceneFile load_scene_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error(path, "cannot open the scene file");
    Json doc;
    try {
        doc = Json::parse(in);
    } catch (const Json::exception& e) {  // syntax, or a number beyond double range (1e400)
        throw Error(path, std::string("not valid JSON: ") + e.what());
    }
    return parse_scene_file(doc, path);
}

Scene SceneFile::scene() const {
    Scene s;
    s.camera = camera;
    s.lights = lights;
    s.ambient = ambient;
    s.background = background;
    s.material = objects.empty() ? Material{} : objects[0].material;
    if (!objects.empty()) frame_of(objects[0], s);
    for (const SceneObject& o : objects) {
        const int base = int(s.vertices.size());
        s.vertices.insert(s.vertices.end(), o.vertices.begin(), o.vertices.end());
        for (const auto& t : o.triangles) s.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    }
    return s;
}

namespace {

// The built-in bricks as a texture: periodic unless the source says otherwise.
Texture brick_pyramid(const TextureSource& t, const TextureOptions& o) {
    BrickOptions b;
    b.size = t.bricks;
    PyramidOptions p = o.pyramid;
    p.wrap = o.wrap ? *o.wrap : Wrap{WrapMode::periodic, WrapMode::periodic};
    return o.rip ? Texture(build_rip(brick_texture(b), p)) : Texture(build_mip(brick_texture(b), p));
}

}  // namespace

SceneFile one_object_scene(std::vector<TextureSource> maps) {
    SceneFile f;
    f.objects.emplace_back();
    for (std::size_t i = 0; i < maps.size(); ++i) {
        if (maps[i].key.empty()) maps[i].key = std::string(to_string(maps[i].slot));
        f.objects[0].maps[int(maps[i].slot)] = int(i);
    }
    f.textures = std::move(maps);
    return f;
}

SceneTextures load_scene_textures(const SceneFile& f, const TextureOptions& base) {
    SceneTextures out;
    out.maps.resize(f.textures.size());
    out.normals.resize(f.textures.size());
    for (std::size_t i = 0; i < f.textures.size(); ++i) {
        const TextureSource& t = f.textures[i];
        if (t.slot == MapSlot::displace) continue;  // already in the geometry
        if (t.slot == MapSlot::bump) {
            out.maps[i] = load_height_slopes(t, base);
            continue;
        }
        if (t.slot == MapSlot::normal) {
            out.normals[i] = load_scene_normals(t, base.read);
            continue;
        }
        TextureOptions o = base;
        if (!t.file_wrap) o.wrap = o.pyramid.wrap = t.wrap;
        o.pyramid.filter = t.filter;
        if (t.raw) o.read.colorspace = ColorSpace::raw, o.to_linear = nullptr;  // data maps: values as stored
        auto with_table = [&](Texture tex) {
            if (!t.sat.empty()) tex.use_sat(read_sat(t.sat, o.read.max_memory), t.sat);
            return tex;
        };
        if (t.bricks > 0) {
            out.maps[i] = with_table(brick_pyramid(t, o));
            continue;
        }
        if (!t.bake) {
            out.maps[i] = with_table(Texture::load(t.file, o));
            continue;
        }
        const BakeSource& b = *t.bake;
        BakeOptions bo;
        bo.width = bo.height = b.resolution;
        bo.type = DataType::float32;
        bo.tileable = b.tileable;
        bo.reference_samples = 0;
        if (!b.ramp.empty()) bo.ramp = parse_ramp(b.ramp, RampInterp::catmull_rom);
        out.maps[i] = with_table(Texture(build_mip(bake_image(b.solid, b.surface, bo), o.pyramid)));
    }
    for (const SceneObject& o : f.objects) {
        out.solids.emplace_back();
        out.ramps.emplace_back();
        if (o.solid) out.solids.back().emplace(*o.solid);
        if (o.solid && !o.ramp.empty()) out.ramps.back() = parse_ramp(o.ramp, RampInterp::catmull_rom);
    }
    return out;
}

Maps object_maps(const SceneFile& f, std::size_t i, const SceneTextures& t) {
    const SceneObject& o = f.objects.at(i);
    auto map = [&](MapSlot k) { return o.maps[int(k)] < 0 ? nullptr : &t.maps.at(std::size_t(o.maps[int(k)])); };
    Maps m{map(MapSlot::color), map(MapSlot::ks), map(MapSlot::shininess), map(MapSlot::bump)};
    if (const int k = o.index_of(MapSlot::normal); k >= 0) m.normal = &*t.normals.at(std::size_t(k));
    if (t.solids.at(i)) m.solid = &*t.solids[i];
    if (t.ramps.at(i)) m.ramp = &*t.ramps[i];
    return m;
}

GBuffer rasterize_scene_file(const SceneFile& f, std::vector<int>* object) {
    // One G-buffer per object, nearest surface wins: objects stay separate for shading.
    GBuffer g;
    for (std::size_t i = 0; i < f.objects.size(); ++i) {
        Scene s;
        s.camera = f.camera;
        s.vertices = f.objects[i].vertices;
        s.triangles = f.objects[i].triangles;
        GBuffer gi = rasterize_scene(s, f.width, f.height);
        if (i == 0) {
            g = std::move(gi);
            if (object) object->assign(g.px.size(), -1);
            if (object)
                for (std::size_t k = 0; k < g.px.size(); ++k) (*object)[k] = g.px[k].w > 0 ? 0 : -1;
            continue;
        }
        for (std::size_t k = 0; k < g.px.size(); ++k)
            if (gi.px[k].w > g.px[k].w) {
                g.px[k] = gi.px[k];
                if (object) (*object)[k] = int(i);
            }
    }
    return g;
}

Image render_scene_file(const SceneFile& f, const SceneTextures& textures, RenderStats* stats) {
    Stopwatch sw;
    std::vector<int> object;
    const GBuffer g = rasterize_scene_file(f, &object);
    const double raster_s = sw.seconds();
    Scene s = f.scene();
    if (f.objects.size() == 1) {
        Image img = shade(g, s, object_maps(f, 0, textures), f.sample, stats);
        if (stats) stats->raster_s = raster_s;
        return img;
    }
    // Several objects: each shaded with its own material and maps where it is nearest.
    Image out(f.width, f.height, 3, DataType::float32);
    std::vector<float> row(std::size_t(f.width) * 3), part(row.size());
    for (int y = 0; y < f.height; ++y) {
        for (int x = 0; x < f.width; ++x)
            for (int c = 0; c < 3; ++c) row[std::size_t(x) * 3 + c] = float(c == 0 ? s.background.x : c == 1 ? s.background.y : s.background.z);
        out.set_row(y, row.data());
    }
    RenderStats total;
    for (std::size_t i = 0; i < f.objects.size(); ++i) {
        const SceneObject& o = f.objects[i];
        GBuffer gi = g;
        for (std::size_t k = 0; k < gi.px.size(); ++k)
            if (object[k] != int(i)) gi.px[k].w = 0;
        s.material = o.material;
        frame_of(o, s);
        RenderStats st;
        const Image img = shade(gi, s, object_maps(f, i, textures), f.sample, &st);
        total.shade_s += st.shade_s, total.lookups += st.lookups;
        for (int y = 0; y < f.height; ++y) {
            out.get_row(y, row.data());
            img.get_row(y, part.data());
            for (int x = 0; x < f.width; ++x)
                if (object[std::size_t(y) * f.width + x] == int(i))
                    for (int c = 0; c < 3; ++c) row[std::size_t(x) * 3 + c] = part[std::size_t(x) * 3 + c];
            out.set_row(y, row.data());
        }
    }
    if (stats) *stats = total, stats->raster_s = raster_s;
    return out;
}

}  // namespace parvo
