// texrender — renders the seed scenes with a texture and compares the sampling methods.
#include <parvo_cli/cli.h>
#include <parvo/report.h>

#include <parvo/compare.h>
#include <parvo/io.h>
#include <parvo/plot.h>
#include <parvo/sat.h>
#include <parvo/scene_file.h>

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <memory>
#include <sstream>

namespace {

using namespace parvo;

struct Options {
    std::string texture, output, ks_map, shininess_map;
    Method method = Method::trilinear;
    std::string compare;  // comma-separated methods
    bool reference = false;
    SceneOptions scene;
    std::string size = "512x384", eye, look, up, ambient;
    std::vector<std::string> lights;
    std::string wrap;
    Filter filter = Filter::box;
    FixNan fix_nan = FixNan::none;  // plain images and height maps; none: non-finite texels are an error
    int brick_size = 512;
    SampleOptions sample;
    CompareOptions cmp;
    int threads = 0;
    std::string markdown, csv, plot, each, save_reference, max_memory;
    std::string scene_file;  // --scene FILE.json
    std::string sat_file;    // --sat: the colour texture's table
    bool write_bricks = false;
    std::string bump, normal_map, displace;  // height, normal and displacement maps
    NormalConvention convention = NormalConvention::gl;
    std::optional<Pattern> solid;  // set when --solid is given
    Pattern solid_pattern = Pattern::marble;
    Solid solid_opts = [] {
        Solid s;
        s.octaves = 6;
        return s;
    }();
    std::string ramp = "marble";
    bool bake = false, procedural = false;
    int bake_size = 1024;
};

Vec3 parse_vec3(const std::string& text, const std::string& what) {
    std::vector<double> v;
    std::stringstream ss(text);
    for (std::string part; std::getline(ss, part, ',');) {
        std::size_t pos = 0;
        double d = 0;
        try {
            d = std::stod(part, &pos);
        } catch (...) {
            pos = std::string::npos;
        }
        if (pos != part.size() || !std::isfinite(d)) throw UsageError(what + " '" + text + "' is not x,y,z");
        v.push_back(d);
    }
    if (v.size() != 3) throw UsageError(what + " '" + text + "' needs three numbers x,y,z");
    return {v[0], v[1], v[2]};
}

// Methods, and "procedural" (the solid per pixel) which sets `procedural`.
std::vector<Method> parse_methods(const std::string& list, bool& procedural) {
    std::vector<Method> out;
    std::stringstream ss(list);
    for (std::string name; std::getline(ss, name, ',');)
        if (name == "procedural") procedural = true;
        else if (!name.empty()) out.push_back(parse_enum<Method>(name));
    if (out.empty() && !procedural) throw UsageError("--compare needs at least one method");
    return out;
}

// A solid is baked for --bake and for the sampling methods of --compare.
bool needs_bake(const Options& o) { return o.solid && (o.bake || (!o.compare.empty() && !o.cmp.methods.empty())); }

void finish_options(Options& o) {
    int w = 0, h = 0;
    char x = 0;
    std::stringstream ss(o.size);
    if (!(ss >> w >> x >> h) || x != 'x' || w < 1 || h < 1 || w > 16384 || h > 16384 || !ss.eof())
        throw UsageError("--size '" + o.size + "' is not WIDTHxHEIGHT (1..16384)");
    o.cmp.methods = o.compare.empty() ? std::vector<Method>{o.method} : parse_methods(o.compare, o.procedural);
    if (o.procedural && !o.solid) throw UsageError("'procedural' in --compare needs --solid");
    if (o.solid) {
        if (o.scene.shape == Shape::plane && needs_bake(o))
            throw UsageError("a baked solid needs --scene sphere, cylinder or vase");
        o.solid_opts.pattern = *o.solid;
        o.scene.unit_v = true;  // the bake's UV layout
        o.scene.tiles = 1;
    }
    if (!o.displace.empty() && o.scene.shape == Shape::plane)
        throw UsageError("--displace needs --scene sphere, cylinder or vase (the plane is two triangles)");
    if (!o.eye.empty()) o.scene.camera.eye = parse_vec3(o.eye, "--eye");
    if (!o.look.empty()) o.scene.camera.target = parse_vec3(o.look, "--look");
    if (!o.up.empty()) o.scene.camera.up = parse_vec3(o.up, "--up");
    if (!o.ambient.empty()) o.scene.ambient = parse_vec3(o.ambient, "--ambient");
    if (!o.lights.empty()) {
        o.scene.lights.clear();
        for (const std::string& l : o.lights) {
            const auto at = l.find('@');
            Light light;
            light.position = parse_vec3(l.substr(0, at), "--light");
            if (at != std::string::npos) light.intensity = parse_vec3(l.substr(at + 1), "--light intensity");
            o.scene.lights.push_back(light);
        }
    }
}

std::pair<int, int> size_of(const Options& o) {
    int w = 0, h = 0;
    std::sscanf(o.size.c_str(), "%dx%d", &w, &h);
    return {w, h};
}

// Display formats get 8-bit sRGB; EXR, HDR and TIFF keep linear float.
void write_picture(const std::string& path, const Image& linear) {
    const std::string ext = file_extension(path);
    if (ext == "exr" || ext == "hdr" || ext == "tif" || ext == "tiff") write_image(path, linear);
    else write_image(path, to_display(linear));
}

Texture load_texture(const Options& o, const std::string& path, bool raw, bool rip, const cli::Common& c) {
    TextureOptions t;
    if (!o.wrap.empty()) t.wrap = parse_wrap(o.wrap);
    t.rip = rip;
    t.pyramid.filter = o.filter;
    t.pyramid.fix_nan = o.fix_nan;
    if (!o.max_memory.empty()) t.read.max_memory = parse_memory_size(o.max_memory);
    if (raw) t.read.colorspace = ColorSpace::raw;
    Texture tex;
    if (path.empty()) {  // the built-in bricks
        BrickOptions b;
        b.size = o.brick_size;
        PyramidOptions p = t.pyramid;
        p.wrap = t.wrap ? *t.wrap : Wrap{WrapMode::periodic, WrapMode::periodic};
        tex = rip ? Texture(build_rip(brick_texture(b), p)) : Texture(build_mip(brick_texture(b), p));
    } else {
        tex = Texture::load(path, t);
    }
    if (tex.nonfinite_texels())
        cli::warn(c, fmt::format("{}: {} NaN texel values read as 0", path, tex.nonfinite_texels()));
    return tex;
}

Table result_table(const Comparison& cmp, bool swept) {
    auto sweep = [&](double v) { return swept ? fmt::format("{:.5f}", v) : std::string("-"); };
    Table t = {{"method", "render ms", "Mlookups/s", "RMSE", "PSNR dB", "max error", "popping", "flicker"}};
    for (const MethodResult& m : cmp.methods)
        t.push_back({m.name, fmt::format("{:.2f}", m.render_s * 1e3),
                     fmt::format("{:.2f}", m.lookups_per_s / 1e6), fmt::format("{:.5f}", m.error.rmse),
                     std::isfinite(m.error.psnr) ? fmt::format("{:.2f}", m.error.psnr) : "inf",
                     fmt::format("{:.4f}", m.error.max_abs), sweep(m.popping), sweep(m.flicker)});
    return t;
}

// --scene FILE.json: everything but the output and the threads comes from the file.
int run_scene_file(const Options& o, const cli::Common& c) {
    const SceneFile f = load_scene_file(o.scene_file);
    std::vector<std::string> inputs{o.scene_file};
    for (const TextureSource& t : f.textures)
        for (const std::string& p : {t.file, t.sat})
            if (!p.empty()) inputs.push_back(p);
    refuse_overwriting_input(inputs, o.output);
    TextureOptions base;
    base.pyramid.fix_nan = o.fix_nan;
    if (!o.max_memory.empty()) base.read.max_memory = parse_memory_size(o.max_memory);
    const SceneTextures textures = load_scene_textures(f, base);
    if (!o.reference) {
        RenderStats st;
        write_picture(o.output, render_scene_file(f, textures, &st));
        if (!c.report.empty()) {
            Report r("texrender");
            r.json()["scene_file"] = o.scene_file;
            r.json()["width"] = f.width;
            r.json()["height"] = f.height;
            r.json()["method"] = std::string(to_string(f.sample.method));
            r.json()["raster_s"] = st.raster_s;
            r.json()["shade_s"] = st.shade_s;
            r.json()["lookups"] = st.lookups;
            r.json()["peak_mib"] = peak_memory_mib();
            r.write(c.report);
        }
        return 0;
    }
    if (f.objects.size() != 1) throw UsageError("--reference with a scene file needs a one-object scene");
    cli::Progress progress(c, "rendering");
    write_picture(o.output, render_reference(f.scene(), f.width, f.height, object_maps(f, 0, textures),
                                             o.cmp.reference, [&](double x) { progress(x); })
                                .image);
    return 0;
}

int run(const Options& o, const cli::Common& c) {
    std::unique_ptr<tbb::global_control> threads;
    if (o.threads > 0)
        threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o.threads);
    if (!o.scene_file.empty()) return run_scene_file(o, c);
    if (o.write_bricks) {  // the built-in texture as a file, for scene files and asset builds
        BrickOptions b;
        b.size = o.brick_size;
        write_picture(o.output, brick_texture(b));
        return 0;
    }
    std::vector<std::string> inputs;
    for (const std::string& p : {o.texture, o.ks_map, o.shininess_map, o.bump, o.normal_map, o.displace, o.sat_file})
        if (!p.empty()) inputs.push_back(p);
    refuse_overwriting_input(inputs, o.output);
    const auto [w, h] = size_of(o);
    const bool rip = std::find(o.cmp.methods.begin(), o.cmp.methods.end(), Method::ripmap) != o.cmp.methods.end();
    std::optional<Texture> color;
    if (!o.solid || !o.texture.empty()) color = load_texture(o, o.texture, false, rip, c);
    if (!o.sat_file.empty()) {
        if (!color) throw UsageError("--sat needs a colour texture");
        color->use_sat(read_sat(o.sat_file, o.max_memory.empty() ? 0 : parse_memory_size(o.max_memory)), o.sat_file);
    }
    std::optional<Texture> ks, shininess, bump, displace;
    if (!o.ks_map.empty()) ks = load_texture(o, o.ks_map, true, rip, c);
    if (!o.shininess_map.empty()) shininess = load_texture(o, o.shininess_map, true, rip, c);
    auto heights = [&](const std::string& path) {
        ReadOptions ro;
        ro.colorspace = ColorSpace::raw;
        if (!o.max_memory.empty()) ro.max_memory = parse_memory_size(o.max_memory);
        BumpMapOptions bo;
        if (!o.wrap.empty()) bo.wrap = parse_wrap(o.wrap);
        Image img = read_image(path, ro);
        std::size_t repaired = 0;
        if (o.fix_nan != FixNan::none) img = repair_nonfinite(img, o.fix_nan, repaired);
        try {
            return bump_texture(img, bo);
        } catch (const Error& e) {
            throw Error(path, e.what());
        }
    };
    if (!o.bump.empty()) bump = heights(o.bump);
    if (!o.displace.empty()) displace = heights(o.displace);
    std::optional<NormalMap> normals;
    if (!o.normal_map.empty()) {
        ReadOptions ro;
        if (!o.max_memory.empty()) ro.max_memory = parse_memory_size(o.max_memory);
        try {
            normals = load_normal_map(o.normal_map, o.convention,
                                      o.wrap.empty() ? std::nullopt : std::optional(parse_wrap(o.wrap)), ro);
        } catch (const Error& e) {
            if (!e.file().empty()) throw;
            throw Error(o.normal_map, e.what());  // the decoding's reason, with the file
        }
    }
    std::optional<SolidSampler> solid;
    std::optional<ColorRamp> ramp;
    std::optional<Texture> baked;
    if (o.solid) {
        solid.emplace(o.solid_opts);
        if (o.ramp != "none") ramp = parse_ramp(o.ramp);
        if (needs_bake(o)) baked = bake_for_scene(o.scene, o.solid_opts, o.bake_size, ramp, o.filter);
    }
    Maps maps{color ? &*color : nullptr, ks ? &*ks : nullptr, shininess ? &*shininess : nullptr, bump ? &*bump : nullptr,
              normals ? &*normals : nullptr, solid ? &*solid : nullptr, ramp ? &*ramp : nullptr};
    if (solid && o.bake && o.compare.empty()) maps.solid = nullptr, maps.color = &*baked;  // render the bake
    const Scene scene = make_scene(o.scene, displace ? &*displace : nullptr);
    cli::Progress progress(c, "rendering");

    if (o.reference) {  // the reference alone
        ReferenceOptions r = o.cmp.reference;
        write_picture(o.output, render_reference(scene, w, h, maps, r, [&](double f) { progress(f); }).image);
        return 0;
    }
    const bool measure = !o.compare.empty() || !c.report.empty();
    if (!measure) {  // one method, no measurements
        SampleOptions so = o.sample;
        so.method = o.method;
        write_picture(o.output, render(scene, w, h, maps, so));
        return 0;
    }
    CompareOptions co = o.cmp;
    co.sample = o.sample;
    co.displacement = displace ? &*displace : nullptr;
    co.baked = baked ? &*baked : nullptr;
    co.procedural = o.procedural || (solid && o.compare.empty());
    co.progress = [&](const std::string&, double f) { progress(f); };
    const Comparison cmp = compare_methods(o.scene, w, h, maps, co);
    progress(1.0);

    std::vector<const Image*> panels;
    for (const MethodResult& m : cmp.methods) panels.push_back(&m.image);
    write_picture(o.output, panels.size() == 1 ? *panels[0] : side_by_side(panels));
    if (!o.each.empty())
        for (const MethodResult& m : cmp.methods) write_picture(o.each + m.name + ".png", m.image);
    if (!o.save_reference.empty()) write_picture(o.save_reference, cmp.reference);
    const Table table = result_table(cmp, co.sweep_frames >= 2);
    if (!o.markdown.empty()) write_text(o.markdown, markdown_table(table));
    if (!o.csv.empty()) write_text(o.csv, csv_table(table));
    if (!o.plot.empty()) {
        std::vector<PlotPoint> pts;
        for (const MethodResult& m : cmp.methods) pts.push_back({m.name, m.render_s, m.error.rmse});
        write_text(o.plot, svg_scatter(pts, {fmt::format("texrender {} {}x{}: error against run time",
                                                         to_string(o.scene.shape), w, h),
                                             "render time, s", "RMSE vs reference"}));
    }
    if (!c.report.empty()) {
        Report r("texrender");
        Json& j = r.json();
        j["texture"] = o.solid ? fmt::format("solid {}", to_string(*o.solid))
                       : o.texture.empty() ? fmt::format("built-in bricks {}²", o.brick_size) : o.texture;
        if (bump) j["bump"] = {{"map", o.bump}, {"scale", o.scene.material.bump.scale}};
        if (normals)
            j["normal_map"] = {{"map", o.normal_map}, {"convention", std::string(to_string(o.convention))},
                               {"specular_filter", std::string(to_string(o.scene.material.bump.specular))}};
        if (displace)
            j["displace"] = {{"map", o.displace}, {"scale", o.scene.displace.scale},
                             {"tessellation", o.scene.displace.tessellation}, {"triangles", scene.triangles.size()}};
        if (solid) {
            const Solid& so = o.solid_opts;
            j["solid"] = {{"pattern", std::string(to_string(so.pattern))}, {"octaves", so.octaves},
                          {"frequency", so.frequency}, {"seed", so.seed}, {"ramp", o.ramp},
                          {"bake_size", baked ? Json(fmt::format("{}x{}", baked->width(), baked->height())) : Json(nullptr)}};
        }
        j["scene"] = {{"shape", std::string(to_string(o.scene.shape))}, {"angle_deg", o.scene.angle},
                      {"distance", o.scene.distance}, {"tiles", o.scene.tiles},
                      {"role", std::string(to_string(o.scene.material.role))}};
        j["width"] = w;
        j["height"] = h;
        j["lod_formula"] = std::string(to_string(o.sample.lod.formula));
        j["max_aniso"] = o.sample.max_aniso;
        j["sweep"] = {{"frames", co.sweep_frames}, {"step_deg", co.sweep_step}, {"strata", co.sweep_strata}};
        const Json results = to_json(cmp);
        for (const auto& [k, v] : results.items()) j[k] = v;
        j["peak_mib"] = peak_memory_mib();
        r.write(c.report);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    return cli::run(
        "texrender", "render the seed scenes with a texture; compare sampling methods against a reference",
        argc, argv,
        [&](CLI::App& app, cli::Common& c) {
            app.add_option("texture", o.texture, "Texture (mkmip output or any image); default: built-in bricks");
            app.add_option("-o,--output", o.output, "Output image (PNG: sRGB 8-bit; EXR: linear float)")->required();
            cli::add_enum(app, "--method", o.method, "Sampling method");
            app.add_option("--compare", o.compare, "Comma-separated methods to compare; OUTPUT shows them side by side");
            app.add_flag("--reference", o.reference, "Render the supersampled reference instead");
            app.add_option_function<std::string>(
                   "--scene",
                   [&o](const std::string& v) {
                       if (file_extension(v) == "json") o.scene_file = v;
                       else o.scene.shape = parse_enum<Shape>(v);
                   },
                   "Seed scene {" + enum_choice_list<Shape>() +
                       "} (default: plane), or a scene file NAME.json (camera, objects, materials, textures, "
                       "sampling and lights from the file; the scene options below are then refused)")
                ->type_name("NAME|FILE.json");
            app.add_option("--angle", o.scene.angle, "Plane tilt towards the horizon / rotation, degrees")
                ->check(cli::finite_range(-360, 360))->capture_default_str();
            app.add_option("--distance", o.scene.distance, "Camera to the shape's centre")
                ->check(cli::finite_range(0.01, 1e4))->capture_default_str();
            app.add_option("--tiles", o.scene.tiles, "Texture repeats per unit (plane) or around (sphere, cylinder, vase)")
                ->check(cli::finite_range(1e-4, 1e4))->capture_default_str();
            app.add_option("--size", o.size, "Image size WIDTHxHEIGHT")->capture_default_str();
            app.add_option("--eye", o.eye, "Camera position x,y,z (default 0,0,0)");
            app.add_option("--look", o.look, "Camera target x,y,z (default 0,0,1)");
            app.add_option("--up", o.up, "Camera up x,y,z (default 0,1,0)");
            app.add_option("--fov", o.scene.camera.fov, "Vertical field of view, degrees")
                ->check(cli::finite_range(1, 170))->capture_default_str();
            app.add_option("--light", o.lights, "Point light x,y,z[@r,g,b] (repeatable; default -4,6,-2@1,1,1)");
            app.add_option("--ambient", o.ambient, "Ambient light Ia r,g,b (default 1,1,1)");
            cli::add_enum(app, "--role", o.scene.material.role, "Texture as label (replace) or Phong kd (diffuse)");
            app.add_option("--ka", o.scene.material.ka, "Ambient coefficient")->check(cli::finite_range(0, 10))->capture_default_str();
            app.add_option("--ks", o.scene.material.ks, "Specular coefficient")->check(cli::finite_range(0, 10))->capture_default_str();
            app.add_option("--shininess", o.scene.material.shininess, "Phong exponent n")
                ->check(cli::finite_range(0, 1e4))->capture_default_str();
            app.add_option("--ks-map", o.ks_map, "Map scaling ks (first channel, raw)");
            app.add_option("--shininess-map", o.shininess_map, "Map scaling the shininess (first channel, raw)");
            app.add_option("--wrap", o.wrap, "Wrap modes s[,t] {black, clamp, periodic, mirror} (default: the file's)");
            cli::add_enum(app, "--filter", o.filter, "Pyramid filter when the texture is a plain image");
            cli::add_enum(app, "--fixnan", o.fix_nan,
                          "Repair non-finite texels of plain images and height maps (none: refuse them; "
                          "MIP files read NaN as 0 with a warning)");
            app.add_flag("--write-bricks", o.write_bricks, "Write the built-in brick texture (--brick-size) to OUTPUT and stop");
            app.add_option("--brick-size", o.brick_size, "Built-in brick texture size")
                ->check(CLI::Range(8, 8192))->capture_default_str();
            cli::add_enum(app, "--lod-formula", o.sample.lod.formula, "Level selection formula");
            app.add_option("--lod-bias", o.sample.lod.bias, "Added to the level")->check(cli::finite_range(-16, 16))->capture_default_str();
            app.add_option("--min-lod", o.sample.lod.min_lod, "Finest level allowed")->check(cli::finite_range(0, 64))->capture_default_str();
            app.add_option("--max-lod", o.sample.lod.max_lod, "Coarsest level allowed")->check(cli::finite_range(0, 1e9));
            app.add_option("--max-aniso", o.sample.max_aniso, "aniso probes / EWA eccentricity cap")
                ->check(CLI::Range(1, 64))->capture_default_str();
            app.add_option("--ewa-alpha", o.sample.ewa_alpha, "EWA Gaussian sharpness exp(-alpha r²)")
                ->check(cli::finite_range(0.01, 100))->capture_default_str();
            app.add_option("--strata", o.cmp.reference.strata, "Reference: strata² samples per pixel (twice)")
                ->check(CLI::Range(1, 256))->capture_default_str();
            app.add_option("--sweep-frames", o.cmp.sweep_frames, "Popping: frames of the rotation sweep (<2: off)")
                ->check(CLI::Range(0, 1000))->capture_default_str();
            app.add_option("--sweep-step", o.cmp.sweep_step, "Popping: degrees between frames")
                ->check(cli::finite_range(-90, 90))->capture_default_str();
            app.add_option("--sweep-strata", o.cmp.sweep_strata, "Popping: reference strata per frame")
                ->check(CLI::Range(1, 256))->capture_default_str();
            app.add_option("--repeat", o.cmp.repeat, "Timings: median of N runs")->check(CLI::Range(1, 1000))->capture_default_str();
            app.add_option("--threads", o.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 4096));
            app.add_option("--report", c.report, "Write measurements as JSON");
            app.add_option("--markdown", o.markdown, "Write the comparison table as Markdown");
            app.add_option("--csv", o.csv, "Write the comparison table as CSV");
            app.add_option("--plot", o.plot, "Write an SVG plot of error against render time");
            app.add_option("--each", o.each, "Also write PREFIX<method>.png per method");
            app.add_option("--save-reference", o.save_reference, "Also write the reference image");
            app.add_option("--max-memory", o.max_memory, "Refuse textures needing more (e.g. 4G)");
            app.add_option("--sat", o.sat_file,
                           "Summed-area table of the texture (mksat --texture) that sat and sat-tent read instead "
                           "of building one");
            app.add_option("--bump", o.bump, "Height map for bump mapping (raw values 0..1)");
            app.add_option("--bump-scale", o.scene.material.bump.scale, "World height of the bump/height map's 0..1")
                ->check(cli::finite_range(-100, 100))->capture_default_str();
            app.add_option("--normal-map", o.normal_map, "Tangent-space normal map (mknormal, mkmip --normal-map)");
            cli::add_enum(app, "--normal-convention", o.convention, "Normal map's green axis: gl (+y up) or dx");
            cli::add_enum(app, "--specular-filter", o.scene.material.bump.specular,
                          "Normal maps: shininess from the pyramid's roughness (none: renormalize only)");
            app.add_option("--displace", o.displace, "Height map moving the surface (sphere, cylinder, vase)");
            app.add_option("--displace-scale", o.scene.displace.scale, "World height of the displacement map's 0..1")
                ->check(cli::finite_range(-100, 100))->capture_default_str();
            app.add_option("--tessellation", o.scene.displace.tessellation, "Displacement: mesh segments around")
                ->check(CLI::Range(3, 8192))->capture_default_str();
            cli::add_enum(app, "--solid", o.solid_pattern, "Solid texture instead of the colour map (object space)");
            app.add_option("--solid-octaves", o.solid_opts.octaves, "Solid: octaves (dropped above the pixel's Nyquist)")
                ->check(CLI::Range(1, kMaxOctaves))->capture_default_str();
            app.add_option("--solid-frequency", o.solid_opts.frequency, "Solid: lattice cells per unit, octave 0")
                ->check(cli::finite_range(1e-6, 1e6))->capture_default_str();
            app.add_option("--stripes", o.solid_opts.stripes, "Solid marble stripes / wood rings per unit")
                ->check(cli::finite_range(0, 1e6))->capture_default_str();
            app.add_option("--amplitude", o.solid_opts.amplitude, "Solid marble/wood noise displacement")
                ->check(cli::finite_range(0, 1e6))->capture_default_str();
            app.add_option("--seed", o.solid_opts.seed, "Solid noise seed")->capture_default_str();
            app.add_option("--ramp", o.ramp, "Solid colour ramp (marble, wood, grey, fire, stops, none)")->capture_default_str();
            app.add_flag("--bake", o.bake, "Solid: render through its bake (MIP-filtered) instead of per pixel");
            app.add_option("--bake-size", o.bake_size, "Solid bake width (height half)")
                ->check(CLI::Range(2, 16384))->capture_default_str();
            app.callback([&] {
                if (app.count("--solid")) o.solid = o.solid_pattern;
                finish_options(o);
                if (o.scene_file.empty()) return;
                // The file is the whole scene: options that would silently be ignored are refused.
                const std::vector<std::string> allowed = {"--scene",   "--output",     "--reference", "--strata",
                                                          "--threads", "--report",     "--max-memory", "--fixnan",
                                                          "--quiet",   "--verbose",    "--help",       "--version"};
                for (const CLI::Option* opt : app.get_options())
                    if (opt->count() && std::find(allowed.begin(), allowed.end(), opt->get_name()) == allowed.end())
                        throw UsageError(opt->get_name() + " does not apply with --scene FILE.json (the file sets it)");
            });
        },
        [&](const cli::Common& c) { return run(o, c); });
}
