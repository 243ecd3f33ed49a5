// Scene files: the relief (bump, normal and displacement maps) and per-pixel solid materials.
#include "scene_file_internal.h"

#include <parvo/io.h>

namespace parvo {

using namespace detail;

namespace {

// "bump" / "displace": {"file", "scale", "wrap"[, "tessellation"]}.
int read_heights(const Node& n, SceneFile& f, SceneObject& o, MapSlot slot) {
    if (slot == MapSlot::bump) n.object({"file", "scale", "wrap"});
    else n.object({"file", "scale", "wrap", "tessellation"});
    if (!n.has("file")) n.fail("missing key \"file\" (the height map)");
    TextureSource t;
    t.key = n.path, t.slot = slot, t.raw = true;
    t.file = n.at("file").existing_file(f.dir);
    if (n.has("wrap")) t.wrap = read_wrap(n.at("wrap"));
    if (slot == MapSlot::bump) {
        if (n.has("scale")) o.material.bump.scale = n.at("scale").number(-100, 100);
    } else {
        if (n.has("scale")) o.displace.scale = n.at("scale").number(-100, 100);
        if (n.has("tessellation")) o.displace.tessellation = n.at("tessellation").integer(3, 8192);
    }
    f.textures.push_back(t);
    return int(f.textures.size()) - 1;
}

int read_normal_map(const Node& n, SceneFile& f, SceneObject& o) {
    n.object({"file", "heights", "strength", "convention", "specular_filter", "roughness", "wrap"});
    if (n.has("file") == n.has("heights")) n.fail("expected exactly one of \"file\" and \"heights\"");
    TextureSource t;
    t.key = n.path, t.slot = MapSlot::normal, t.raw = true;
    t.heights = n.has("heights");
    t.file = n.at(t.heights ? "heights" : "file").existing_file(f.dir);
    if (n.has("strength")) {
        if (!t.heights) n.at("strength").fail("applies to \"heights\" only (a normal map file has its own)");
        t.strength = n.at("strength").number(-1e4, 1e4);
    }
    if (n.has("roughness")) {
        if (t.heights) n.at("roughness").fail("applies to \"file\" only (heights get their pyramid in memory)");
        t.roughness = n.at("roughness").name<NormalRoughness>();
    }
    if (n.has("convention")) t.convention = n.at("convention").name<NormalConvention>();
    if (n.has("specular_filter")) o.material.bump.specular = n.at("specular_filter").name<SpecularFilter>();
    if (n.has("wrap")) t.wrap = read_wrap(n.at("wrap"));
    f.textures.push_back(t);
    return int(f.textures.size()) - 1;
}

Image read_heights_image(const std::string& file, ReadOptions ro) {
    ro.colorspace = ColorSpace::raw;
    return read_image(file, ro);
}

}  // namespace

void detail::read_relief(const Node& n, SceneFile& f, SceneObject& o, bool builtin) {
    for (const char* k : {"bump", "normal_map", "displace"})
        if (n.has(k) && !builtin) n.at(k).fail("applies to built-in shapes only (OBJ meshes carry no tangent frame)");
    if (n.has("bump")) o.maps[int(MapSlot::bump)] = read_heights(n.at("bump"), f, o, MapSlot::bump);
    if (n.has("displace")) o.maps[int(MapSlot::displace)] = read_heights(n.at("displace"), f, o, MapSlot::displace);
    if (n.has("normal_map")) o.maps[int(MapSlot::normal)] = read_normal_map(n.at("normal_map"), f, o);
    if (!n.has("solid")) return;
    const Node s = n.at("solid");
    if (n.has("texture")) s.fail("a solid texture replaces \"texture\": give one of them");
    s.object(solid_keys());
    Solid solid;
    read_solid_keys(s, solid, o.ramp);
    try {
        SolidSampler check(solid);
    } catch (const std::exception& e) {
        s.fail(e.what());
    }
    o.solid = solid;
}

Texture load_height_slopes(const TextureSource& t, const TextureOptions& base) {
    BumpMapOptions bo;
    if (!t.file_wrap) bo.wrap = t.wrap;
    Image img = read_heights_image(t.file, base.read);
    std::size_t repaired = 0;
    if (base.pyramid.fix_nan != FixNan::none) img = repair_nonfinite(img, base.pyramid.fix_nan, repaired);
    try {
        return bump_texture(img, bo);
    } catch (const Error& e) {
        throw Error(t.file, e);
    }
}

NormalMap detail::load_scene_normals(const TextureSource& t, const ReadOptions& read) {
    try {
        if (!t.heights) {
            const std::optional<Wrap> wrap = t.file_wrap ? std::nullopt : std::optional<Wrap>(t.wrap);
            return load_normal_map(t.file, t.convention, wrap, read, t.roughness);
        }
        NormalOptions no;  // what texbuild's mknormal run gets: --scale, --wrap, --convention
        no.scale = t.strength;
        no.wrap = t.wrap;
        no.convention = t.convention;
        return normal_map(height_to_normal(read_heights_image(t.file, read), no).image, t.convention, t.wrap);
    } catch (const Error& e) {
        if (!e.file().empty()) throw;
        throw Error(t.file, e);
    }
}

}  // namespace parvo
