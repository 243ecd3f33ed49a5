// Scene files: strict JSON reading (every key checked, every error names its key path).
#include <parvo/scene_file.h>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>

namespace parvo {

namespace {

namespace fs = std::filesystem;

// A JSON node with its key path, for messages like "objects[1].material.ks: expected ...".
struct Node {
    const Json& j;
    std::string path;
    const std::string& file;

    [[noreturn]] void fail(const std::string& what) const {
        throw Error(file, (path.empty() ? std::string("top level") : path) + ": " + what);
    }
    std::string got() const {
        std::string s = j.dump();
        return s.size() > 40 ? s.substr(0, 37) + "..." : s;
    }
    Node at(const std::string& key) const { return {j.at(key), path.empty() ? key : path + "." + key, file}; }
    Node at(std::size_t i) const { return {j.at(i), fmt::format("{}[{}]", path, i), file}; }
    bool has(const std::string& key) const { return j.contains(key); }

    // An object whose keys are all in `allowed`.
    void object(std::initializer_list<std::string_view> allowed) const {
        if (!j.is_object()) fail("expected an object, got " + got());
        for (const auto& [k, v] : j.items()) {
            bool ok = false;
            for (std::string_view a : allowed) ok = ok || a == k;
            if (!ok) {
                std::string list;
                for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
                fail(fmt::format("unknown key \"{}\" (expected one of: {})", k, list));
            }
        }
    }
    double number(double lo, double hi) const {
        const std::string range = fmt::format("a number in [{}, {}]", lo, hi);
        if (!j.is_number()) fail("expected " + range + ", got " + got());
        const double v = j.get<double>();
        if (!std::isfinite(v) || v < lo || v > hi) fail("expected " + range + ", got " + got());
        return v;
    }
    int integer(int lo, int hi) const {
        const std::string range = fmt::format("an integer in [{}, {}]", lo, hi);
        if (!j.is_number_integer() && !(j.is_number_float() && std::floor(j.get<double>()) == j.get<double>()))
            fail("expected " + range + ", got " + got());
        const double v = j.get<double>();
        if (!(v >= lo && v <= hi)) fail("expected " + range + ", got " + got());
        return int(v);
    }
    bool boolean() const {
        if (!j.is_boolean()) fail("expected true or false, got " + got());
        return j.get<bool>();
    }
    std::string string() const {
        if (!j.is_string()) fail("expected a string, got " + got());
        return j.get<std::string>();
    }
    template <class E>
    E name() const {
        const std::string s = string();
        for (const auto& [e, n] : EnumNames<E>::names)
            if (n == s) return e;
        fail(fmt::format("\"{}\" is not a {} (expected one of: {})", s, EnumNames<E>::what, enum_choice_list<E>()));
    }
    Vec3 vec3(double lo, double hi) const {
        if (!j.is_array() || j.size() != 3) fail("expected [x, y, z], got " + got());
        return {at(std::size_t(0)).number(lo, hi), at(std::size_t(1)).number(lo, hi), at(std::size_t(2)).number(lo, hi)};
    }
    // A file relative to the scene file's directory, which must exist.
    std::string existing_file(const std::string& dir) const {
        const std::string s = string();
        if (s.empty()) fail("expected a file name, got an empty string");
        const fs::path p = fs::path(s).is_absolute() ? fs::path(s) : fs::path(dir) / s;
        std::error_code ec;
        if (!fs::is_regular_file(p, ec)) fail(fmt::format("no such file: {}", p.string()));
        return p.lexically_normal().string();
    }
};

constexpr double kBig = 1e6;  // coordinates and sizes beyond this are typos, not scenes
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

Wrap read_wrap(const Node& n) {
    try {
        return parse_wrap(n.string());
    } catch (const std::exception& e) {
        n.fail(e.what());
    }
}

BakeSource read_bake(const Node& n, const std::string& shape) {
    n.object({"pattern", "noise", "seed", "frequency", "octaves", "lacunarity", "gain", "stripes", "amplitude", "axis",
              "ramp", "surface", "center", "radius", "height", "origin", "u", "v", "tileable", "resolution"});
    BakeSource b;
    Solid& s = b.solid;
    if (n.has("pattern")) b.pattern = n.at("pattern").name<Pattern>();
    s.pattern = b.pattern;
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
    b.ramp = b.pattern == Pattern::marble ? "marble" : "";
    if (n.has("ramp")) {
        b.ramp = n.at("ramp").string();
        try {
            if (b.ramp != "none") parse_ramp(b.ramp);
        } catch (const std::exception& e) {
            n.at("ramp").fail(e.what());
        }
        if (b.ramp == "none") b.ramp.clear();
    }
    Surface& g = b.surface;
    g.kind = shape == "sphere" ? SurfaceKind::sphere : shape == "cylinder" ? SurfaceKind::cylinder : SurfaceKind::plane;
    if (n.has("surface")) g.kind = n.at("surface").name<SurfaceKind>();
    if (g.kind == SurfaceKind::mesh || g.kind == SurfaceKind::revolution)
        n.at("surface").fail("bakes in scene files carve a sphere, cylinder or plane");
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

int read_texture(const Node& n, SceneFile& f, MapSlot slot, const std::string& shape) {
    TextureSource t;
    t.key = n.path;
    t.raw = slot != MapSlot::color;
    if (n.j.is_string()) {
        t.file = n.existing_file(f.dir);
    } else {
        n.object({"file", "bake", "wrap", "filter"});
        if (n.has("file") == n.has("bake")) n.fail("expected exactly one of \"file\" and \"bake\"");
        if (n.has("file")) t.file = n.at("file").existing_file(f.dir);
        if (n.has("bake")) t.bake = read_bake(n.at("bake"), shape);
        if (n.has("wrap")) t.wrap = read_wrap(n.at("wrap"));
        if (n.has("filter")) t.filter = n.at("filter").name<Filter>();
    }
    f.textures.push_back(t);
    return int(f.textures.size()) - 1;
}

void read_material(const Node& n, SceneFile& f, SceneObject& o) {
    n.object({"role", "ka", "kd", "ks", "shininess", "texture", "ks_map", "shininess_map"});
    Material& m = o.material;
    if (n.has("role")) m.role = n.at("role").name<TextureRole>();
    if (n.has("ka")) m.ka = n.at("ka").number(0, 10);
    if (n.has("kd")) m.kd = n.at("kd").vec3(0, 10);
    if (n.has("ks")) m.ks = n.at("ks").number(0, 10);
    if (n.has("shininess")) m.shininess = n.at("shininess").number(0, 1e4);
    for (const auto& [slot, key] : EnumNames<MapSlot>::names)
        if (n.has(std::string(key))) o.maps[int(slot)] = read_texture(n.at(std::string(key)), f, slot, o.shape);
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
        Scene s = make_scene(so);
        o.vertices = std::move(s.vertices);
        o.triangles = std::move(s.triangles);
        o.shape = std::string(to_string(so.shape));
    }
    if (n.has("material")) read_material(n.at("material"), f, o);
    if (n.has("transform")) read_transform(n.at("transform"), o);
    return o;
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
    for (const SceneObject& o : objects) {
        const int base = int(s.vertices.size());
        s.vertices.insert(s.vertices.end(), o.vertices.begin(), o.vertices.end());
        for (const auto& t : o.triangles) s.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    }
    return s;
}

std::vector<Texture> load_scene_textures(const SceneFile& f, const TextureOptions& base) {
    std::vector<Texture> out;
    for (const TextureSource& t : f.textures) {
        TextureOptions o = base;
        o.wrap = t.wrap;
        o.pyramid.filter = t.filter;
        o.pyramid.wrap = t.wrap;
        if (t.raw) o.read.colorspace = ColorSpace::raw;
        if (!t.bake) {
            out.push_back(Texture::load(t.file, o));
            continue;
        }
        const BakeSource& b = *t.bake;
        BakeOptions bo;
        bo.width = bo.height = b.resolution;
        bo.type = DataType::float32;
        bo.tileable = b.tileable;
        bo.reference_samples = 0;
        if (!b.ramp.empty()) bo.ramp = parse_ramp(b.ramp, RampInterp::catmull_rom);
        out.push_back(Texture(build_mip(bake_image(b.solid, b.surface, bo), o.pyramid)));
    }
    return out;
}

Maps object_maps(const SceneObject& o, const std::vector<Texture>& textures) {
    auto map = [&](MapSlot k) { return o.maps[int(k)] < 0 ? nullptr : &textures.at(std::size_t(o.maps[int(k)])); };
    return Maps{map(MapSlot::color), map(MapSlot::ks), map(MapSlot::shininess)};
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

Image render_scene_file(const SceneFile& f, const std::vector<Texture>& textures, RenderStats* stats) {
    Stopwatch sw;
    std::vector<int> object;
    const GBuffer g = rasterize_scene_file(f, &object);
    const double raster_s = sw.seconds();
    Scene s = f.scene();
    if (f.objects.size() == 1) {
        Image img = shade(g, s, object_maps(f.objects[0], textures), f.sample, stats);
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
        RenderStats st;
        const Image img = shade(gi, s, object_maps(o, textures), f.sample, &st);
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
