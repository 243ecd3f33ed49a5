// texrender's options: the table CLI11 parses, and the texts parsed after it.
#include "options.h"

#include <parvo_cli/cache_options.h>
#include <parvo_cli/parse.h>

#include <algorithm>
#include <sstream>

namespace texrender {

namespace {

using namespace parvo;

// The methods of --compare; "procedural" (the solid per pixel) sets o.procedural.
void parse_compare(const std::string& list, TexrenderOptions& o) {
    std::stringstream ss(list);
    for (std::string name; std::getline(ss, name, ',');)
        if (name == "procedural") o.procedural = true;
        else if (!name.empty()) o.compare.push_back(parse_enum<Method>(name));
    if (o.compare.empty() && !o.procedural) throw UsageError("--compare needs at least one method");
}

template <class T>
CLI::Option* num(CLI::App& app, const char* name, T& v, const char* desc, double lo, double hi) {
    return app.add_option(name, v, desc)->check(cli::finite_range(lo, hi))->capture_default_str();
}
template <class T>
CLI::Option* count(CLI::App& app, const char* name, T& v, const char* desc, int lo, int hi) {
    return app.add_option(name, v, desc)->check(CLI::Range(lo, hi))->capture_default_str();
}

void finish(CLI::App& app, Front& f) {
    const Text& t = f.text;
    TexrenderOptions& o = f.o;
    f.display.config = f.color.config;
    o.display = cli::color_display(f.display);
    o.texture_colorspace = cli::builtin_colorspace(f.color);
    o.texture_color = cli::color_conversion(f.color);
    const auto wh = cli::parse_dims("--size", t.size, 2, 1, 16384);
    if (wh.size() != 2) throw UsageError("--size '" + t.size + "' is not WIDTHxHEIGHT (1..16384)");
    o.width = wh[0], o.height = wh[1];
    if (!t.compare.empty()) parse_compare(t.compare, o);
    if (app.count("--solid")) o.solid->pattern = t.solid;
    else o.solid.reset();
    if (o.procedural && !o.solid) throw UsageError("'procedural' in --compare needs --solid");
    if (o.solid && o.scene.shape == Shape::plane && (o.bake || !o.compare.empty()))
        throw UsageError("a baked solid needs --scene sphere, cylinder or vase");
    if (o.solid && o.maps.texture.empty() && !o.maps.sat.empty()) throw UsageError("--sat needs a colour texture");
    if (!o.maps.displace.empty() && o.scene.shape == Shape::plane)
        throw UsageError("--displace needs --scene sphere, cylinder or vase (the plane is two triangles)");
    if (!t.wrap.empty()) o.wrap = parse_wrap(t.wrap);
    if (!t.eye.empty()) o.scene.camera.eye = cli::parse_vec3("--eye", t.eye);
    if (!t.look.empty()) o.scene.camera.target = cli::parse_vec3("--look", t.look);
    if (!t.up.empty()) o.scene.camera.up = cli::parse_vec3("--up", t.up);
    if (!t.ambient.empty()) o.scene.ambient = cli::parse_vec3("--ambient", t.ambient);
    if (!t.lights.empty()) o.scene.lights.clear();
    for (const std::string& l : t.lights) {
        const auto at = l.find('@');
        Light light;
        light.position = cli::parse_vec3("--light", l.substr(0, at));
        if (at != std::string::npos) light.intensity = cli::parse_vec3("--light intensity", l.substr(at + 1));
        o.scene.lights.push_back(light);
    }
    if (o.scene_file.empty()) return;
    // The file is the whole scene: options that would silently be ignored are refused.
    const std::vector<std::string> allowed = {"--scene",   "--output", "--reference",  "--strata", "--threads", "--report",
                                              "--max-memory", "--fixnan", "--quiet", "--verbose", "--help", "--version",
                                              "--display", "--view", "--ocio-config", "--colorspace"};
    for (const CLI::Option* opt : app.get_options())
        if (opt->count() && std::find(allowed.begin(), allowed.end(), opt->get_name()) == allowed.end())
            throw UsageError(opt->get_name() + " does not apply with --scene FILE.json (the file sets it)");
}

void add_scene_options(CLI::App& app, Front& f) {
    using namespace parvo;
    TexrenderOptions& o = f.o;
    Text& t = f.text;
    SceneOptions& sc = o.scene;
    app.add_option("texture", o.maps.texture, "Texture (mkmip output or any image); default: built-in bricks");
    app.add_option("-o,--output", o.output, "Output image (PNG: sRGB 8-bit; EXR: linear float)")->required();
    cli::add_enum(app, "--method", o.method, "Sampling method");
    app.add_option("--compare", t.compare, "Comma-separated methods to compare; OUTPUT shows them side by side");
    app.add_flag("--reference", o.reference, "Render the supersampled reference instead");
    auto scene = [&](const std::string& v) {
        if (file_extension(v) == "json") o.scene_file = v;
        else sc.shape = parse_enum<Shape>(v);
    };
    app.add_option_function<std::string>("--scene", scene, "Seed scene {" + enum_choice_list<Shape>() +
                                          "} (default: plane), or a scene file NAME.json (camera, objects, materials, "
                                          "textures, sampling and lights from the file; the scene options below are "
                                          "then refused)")
        ->type_name("NAME|FILE.json");
    num(app, "--angle", sc.angle, "Plane tilt towards the horizon / rotation, degrees", -360, 360);
    num(app, "--distance", sc.distance, "Camera to the shape's centre", 0.01, 1e4);
    num(app, "--tiles", sc.tiles, "Texture repeats per unit (plane) or around (sphere, cylinder, vase)", 1e-4, 1e4);
    app.add_option("--size", t.size, "Image size WIDTHxHEIGHT")->capture_default_str();
    app.add_option("--eye", t.eye, "Camera position x,y,z (default 0,0,0)");
    app.add_option("--look", t.look, "Camera target x,y,z (default 0,0,1)");
    app.add_option("--up", t.up, "Camera up x,y,z (default 0,1,0)");
    num(app, "--fov", sc.camera.fov, "Vertical field of view, degrees", 1, 170);
    app.add_option("--light", t.lights, "Point light x,y,z[@r,g,b] (repeatable; default -4,6,-2@1,1,1)");
    app.add_option("--ambient", t.ambient, "Ambient light Ia r,g,b (default 1,1,1)");
    cli::add_enum(app, "--role", sc.material.role, "Texture as label (replace) or Phong kd (diffuse)");
    num(app, "--ka", sc.material.ka, "Ambient coefficient", 0, 10);
    num(app, "--ks", sc.material.ks, "Specular coefficient", 0, 10);
    num(app, "--shininess", sc.material.shininess, "Phong exponent n", 0, 1e4);
    app.add_option("--ks-map", o.maps.ks, "Map scaling ks (first channel, raw)");
    app.add_option("--shininess-map", o.maps.shininess, "Map scaling the shininess (first channel, raw)");
    app.add_option("--wrap", t.wrap, "Wrap modes s[,t] {black, clamp, periodic, mirror} (default: the file's)");
    cli::add_enum(app, "--filter", o.filter, "Pyramid filter when the texture is a plain image");
    cli::add_enum(app, "--fixnan", o.fix_nan, "Repair non-finite texels of plain images and height maps (none: refuse "
                                              "them; MIP files read NaN as 0 with a warning)");
    app.add_flag("--write-bricks", f.write_bricks, "Write the built-in brick texture (--brick-size) to OUTPUT and stop");
    count(app, "--brick-size", o.brick_size, "Built-in brick texture size", 8, 8192);
}

void add_render_options(CLI::App& app, parvo::cli::Common& c, Front& f) {
    using namespace parvo;
    TexrenderOptions& o = f.o;
    SceneOptions& sc = o.scene;
    CompareOptions& cmp = o.cmp;
    cli::add_color(app, f.color, "Colour maps' colour space (data maps stay raw)", true, false);
    cli::add_display(app, f.display, false);
    Text& t = f.text;
    cli::add_enum(app, "--lod-formula", o.sample.lod.formula, "Level selection formula");
    num(app, "--lod-bias", o.sample.lod.bias, "Added to the level", -16, 16);
    num(app, "--min-lod", o.sample.lod.min_lod, "Finest level allowed", 0, 64);
    app.add_option("--max-lod", o.sample.lod.max_lod, "Coarsest level allowed")->check(cli::finite_range(0, 1e9));
    count(app, "--max-aniso", o.sample.max_aniso, "aniso probes / EWA eccentricity cap", 1, 64);
    num(app, "--ewa-alpha", o.sample.ewa_alpha, "EWA Gaussian sharpness exp(-alpha r²)", 0.01, 100);
    count(app, "--strata", cmp.reference.strata, "Reference: strata² samples per pixel (twice)", 1, 256);
    count(app, "--sweep-frames", cmp.sweep_frames, "Popping: frames of the rotation sweep (<2: off)", 0, 1000);
    num(app, "--sweep-step", cmp.sweep_step, "Popping: degrees between frames", -90, 90);
    count(app, "--sweep-strata", cmp.sweep_strata, "Popping: reference strata per frame", 1, 256);
    count(app, "--repeat", cmp.repeat, "Timings: median of N runs", 1, 1000);
    cli::add_threads(app, c);
    cli::add_cache(app, c);
    cli::add_report(app, c, "the settings and, per method, render time, lookups/s and error against the reference");
    app.add_option("--markdown", o.markdown, "Write the comparison table as Markdown");
    app.add_option("--csv", o.csv, "Write the comparison table as CSV");
    app.add_option("--plot", o.plot, "Write an SVG plot of error against render time");
    app.add_option("--each", o.each, "Also write PREFIX<method>.png per method");
    app.add_option("--save-reference", o.save_reference, "Also write the reference image");
    cli::add_max_memory(app, c, "textures");
    app.add_option("--sat", o.maps.sat, "Summed-area table of the texture (mksat --texture) that sat and sat-tent "
                                        "read instead of building one");
    app.add_option("--bump", o.maps.bump, "Height map for bump mapping (raw values 0..1)");
    num(app, "--bump-scale", sc.material.bump.scale, "World height of the bump/height map's 0..1", -100, 100);
    app.add_option("--normal-map", o.maps.normal, "Tangent-space normal map (mknormal, mkmip --normal-map)");
    cli::add_enum(app, "--normal-convention", o.convention, "Normal map's green axis: gl (+y up) or dx");
    cli::add_enum(app, "--specular-filter", sc.material.bump.specular,
                  "Normal maps: shininess from the pyramid's roughness (none: renormalize only)");
    app.add_option("--displace", o.maps.displace, "Height map moving the surface (sphere, cylinder, vase)");
    num(app, "--displace-scale", sc.displace.scale, "World height of the displacement map's 0..1", -100, 100);
    count(app, "--tessellation", sc.displace.tessellation, "Displacement: mesh segments around", 3, 8192);
    cli::add_enum(app, "--solid", t.solid, "Solid texture instead of the colour map (object space)");
    count(app, "--solid-octaves", o.solid->octaves, "Solid: octaves (dropped above the pixel's Nyquist)", 1, kMaxOctaves);
    num(app, "--solid-frequency", o.solid->frequency, "Solid: lattice cells per unit, octave 0", 1e-6, 1e6);
    num(app, "--stripes", o.solid->stripes, "Solid marble stripes / wood rings per unit", 0, 1e6);
    num(app, "--amplitude", o.solid->amplitude, "Solid marble/wood noise displacement", 0, 1e6);
    app.add_option("--seed", o.solid->seed, "Solid noise seed")->capture_default_str();
    app.add_option("--ramp", o.ramp, "Solid colour ramp (marble, wood, grey, fire, stops, none)")->capture_default_str();
    app.add_flag("--bake", o.bake, "Solid: render through its bake (MIP-filtered) instead of per pixel");
    count(app, "--bake-size", o.bake_size, "Solid bake width (height half)", 2, 16384);
}

}  // namespace

void add_options(CLI::App& app, parvo::cli::Common& c, Front& f) {
    add_scene_options(app, f);
    add_render_options(app, c, f);
    app.callback([&app, &f] { finish(app, f); });
}

}  // namespace texrender
