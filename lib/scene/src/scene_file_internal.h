// Scene-file parsing internals shared by scene_file.cpp and scene_relief.cpp.
#pragma once
#include <parvo/scene_file.h>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <string_view>
#include <vector>

namespace parvo::detail {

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
    void object(const std::vector<std::string_view>& allowed) const {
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

inline Wrap read_wrap(const Node& n) {
    try {
        return parse_wrap(n.string());
    } catch (const std::exception& e) {
        n.fail(e.what());
    }
}

constexpr double kBig = 1e6;  // coordinates and sizes beyond this are typos, not scenes

// The solid-texture keys shared by "bake" and "solid" (pattern, noise, ..., ramp): read into
// `s` and `ramp` (empty: none).
void read_solid_keys(const Node& n, Solid& s, std::string& ramp);
inline std::vector<std::string_view> solid_keys() {
    return {"pattern", "noise", "seed", "frequency", "octaves", "lacunarity", "gain", "stripes", "amplitude", "axis", "ramp"};
}

// "bump", "normal_map", "displace" and "solid" of a material (scene_relief.cpp).
void read_relief(const Node& n, SceneFile& f, SceneObject& o, bool builtin);
// A height map's slopes (bumpmap.h's bump_texture) with the entry's wrap.
NormalMap load_scene_normals(const TextureSource& t, const ReadOptions& read = {});

}  // namespace parvo::detail
