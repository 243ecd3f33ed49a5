// The texrender job: the seed scene as a one-object scene, or a scene file; render, compare, report.
#include <parvo/texrender.h>

#include <parvo/plot.h>
#include <parvo/sat.h>
#include <parvo/scene_file.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace parvo {

namespace {

// Display formats get 8-bit sRGB (or the config's display and view); EXR, HDR and TIFF keep
// linear float.
void write_picture(const std::string& path, const Image& linear, const ColorDisplay& d = {}) {
    const std::string ext = file_extension(path);
    if (ext == "exr" || ext == "hdr" || ext == "tif" || ext == "tiff") write_image(path, linear);
    else write_image(path, d ? display_image(*d.config, d.display, d.view, linear) : to_display(linear));
}

// MIP files keep their NaN texels (read as 0 by the lookups): say how many.
void warn_nonfinite(const SceneFile& f, const SceneTextures& t, JobResult& r) {
    for (std::size_t i = 0; i < f.textures.size(); ++i)
        if (const std::size_t n = t.maps[i].nonfinite_texels())
            r.warn(WarningKind::nonfinite, fmt::format("{}: {} NaN texel values read as 0", f.textures[i].file, n));
}

TextureSource source(const std::string& file, MapSlot slot, bool raw, const TexrenderOptions& o) {
    TextureSource t;
    t.file = file;
    t.slot = slot;
    t.raw = raw;
    t.filter = o.filter;
    t.convention = o.convention;
    if (o.wrap) t.wrap = *o.wrap;
    else t.file_wrap = true;
    return t;
}

TextureOptions base_options(const TexrenderOptions& o, bool rip) {
    TextureOptions t;
    t.rip = rip;
    t.pyramid.filter = o.filter;
    t.pyramid.fix_nan = o.fix_nan;
    t.read.max_memory = o.max_memory;
    t.read.colorspace = o.texture_colorspace;
    if (o.texture_color) t.to_linear = [c = o.texture_color](Image img) { return to_working(c, std::move(img)); };
    return t;
}

// The seed scene's textures and solid, loaded; `maps` points into the rest.
struct Loaded {
    SceneFile file;
    SceneTextures textures;
    std::optional<Texture> displace, baked;
    std::optional<SolidSampler> solid;
    std::optional<ColorRamp> ramp;
    Maps maps;
};

void load_seed(const TexrenderOptions& o, const SceneOptions& so, bool rip, bool bake, Loaded& l, JobResult& r) {
    const TexrenderMaps& m = o.maps;
    std::vector<TextureSource> sources;
    if (!o.solid || !m.texture.empty()) {
        sources.push_back(source(m.texture, MapSlot::color, false, o));
        if (m.texture.empty()) sources.back().bricks = o.brick_size;
        sources.back().sat = m.sat;
    } else if (!m.sat.empty()) {
        throw UsageError(m.sat + ": a summed-area table needs a colour texture");
    }
    if (!m.ks.empty()) sources.push_back(source(m.ks, MapSlot::ks, true, o));
    if (!m.shininess.empty()) sources.push_back(source(m.shininess, MapSlot::shininess, true, o));
    if (!m.bump.empty()) sources.push_back(source(m.bump, MapSlot::bump, true, o));
    if (!m.normal.empty()) sources.push_back(source(m.normal, MapSlot::normal, true, o));
    const TextureOptions base = base_options(o, rip);
    if (!m.displace.empty()) l.displace = load_height_slopes(source(m.displace, MapSlot::displace, true, o), base);
    l.file = one_object_scene(std::move(sources));
    l.textures = load_scene_textures(l.file, base);
    warn_nonfinite(l.file, l.textures, r);
    l.maps = object_maps(l.file, 0, l.textures);
    if (!o.solid) return;
    l.solid.emplace(*o.solid);
    if (o.ramp != "none") l.ramp = parse_ramp(o.ramp);
    if (bake) l.baked = bake_for_scene(so, *o.solid, o.bake_size, l.ramp, o.filter);
    l.maps.solid = &*l.solid;
    l.maps.ramp = l.ramp ? &*l.ramp : nullptr;
}

Table result_table(const Comparison& cmp, bool swept) {
    auto sweep = [&](double v) { return swept ? fmt::format("{:.5f}", v) : std::string("-"); };
    Table t = {{"method", "render ms", "Mlookups/s", "RMSE", "PSNR dB", "max error", "popping", "flicker"}};
    for (const MethodResult& m : cmp.methods)
        t.push_back({m.name, fmt::format("{:.2f}", m.render_s * 1e3), fmt::format("{:.2f}", m.lookups_per_s / 1e6),
                     fmt::format("{:.5f}", m.error.rmse), std::isfinite(m.error.psnr) ? fmt::format("{:.2f}", m.error.psnr) : "inf",
                     fmt::format("{:.4f}", m.error.max_abs), sweep(m.popping), sweep(m.flicker)});
    return t;
}

// The comparison's pictures, tables and plot.
void write_comparison(const TexrenderOptions& o, const SceneOptions& so, const Comparison& cmp, bool swept) {
    std::vector<const Image*> panels;
    for (const MethodResult& m : cmp.methods) panels.push_back(&m.image);
    write_picture(o.output, panels.size() == 1 ? *panels[0] : side_by_side(panels), o.display);
    if (!o.each.empty())
        for (const MethodResult& m : cmp.methods) write_picture(o.each + m.name + ".png", m.image, o.display);
    if (!o.save_reference.empty()) write_picture(o.save_reference, cmp.reference, o.display);
    const Table table = result_table(cmp, swept);
    if (!o.markdown.empty()) write_text(o.markdown, markdown_table(table));
    if (!o.csv.empty()) write_text(o.csv, csv_table(table));
    if (o.plot.empty()) return;
    std::vector<PlotPoint> pts;
    for (const MethodResult& m : cmp.methods) pts.push_back({m.name, m.render_s, m.error.rmse});
    write_text(o.plot, svg_scatter(pts, {fmt::format("texrender {} {}x{}: error against run time", to_string(so.shape),
                                                     o.width, o.height),
                                         "render time, s", "RMSE vs reference"}));
}

Json seed_report(const TexrenderOptions& o, const SceneOptions& so, const Loaded& l, const Scene& scene,
                 const CompareOptions& co, const Comparison& cmp) {
    Json j;
    j["texture"] = o.solid ? fmt::format("solid {}", to_string(o.solid->pattern))
                   : o.maps.texture.empty() ? fmt::format("built-in bricks {}²", o.brick_size) : o.maps.texture;
    if (l.maps.bump) j["bump"] = {{"map", o.maps.bump}, {"scale", so.material.bump.scale}};
    if (l.maps.normal)
        j["normal_map"] = {{"map", o.maps.normal}, {"convention", std::string(to_string(o.convention))},
                           {"specular_filter", std::string(to_string(so.material.bump.specular))}};
    if (l.displace)
        j["displace"] = {{"map", o.maps.displace}, {"scale", so.displace.scale},
                         {"tessellation", so.displace.tessellation}, {"triangles", scene.triangles.size()}};
    if (o.solid) {
        const Solid& s = *o.solid;
        j["solid"] = {{"pattern", std::string(to_string(s.pattern))}, {"octaves", s.octaves}, {"frequency", s.frequency},
                      {"seed", s.seed}, {"ramp", o.ramp},
                      {"bake_size", l.baked ? Json(fmt::format("{}x{}", l.baked->width(), l.baked->height())) : Json(nullptr)}};
    }
    j["scene"] = {{"shape", std::string(to_string(so.shape))}, {"angle_deg", so.angle}, {"distance", so.distance},
                  {"tiles", so.tiles}, {"role", std::string(to_string(so.material.role))}};
    j["width"] = o.width;
    j["height"] = o.height;
    j["lod_formula"] = std::string(to_string(o.sample.lod.formula));
    j["max_aniso"] = o.sample.max_aniso;
    j["sweep"] = {{"frames", co.sweep_frames}, {"step_deg", co.sweep_step}, {"strata", co.sweep_strata}};
    merge_json(j, to_json(cmp));
    j["peak_mib"] = peak_memory_mib();
    return j;
}

JobResult run_seed(const TexrenderOptions& o) {
    std::vector<std::string> inputs;
    for (const std::string& p : {o.maps.texture, o.maps.ks, o.maps.shininess, o.maps.bump, o.maps.normal, o.maps.displace,
                                 o.maps.sat})
        if (!p.empty()) inputs.push_back(p);
    refuse_overwriting_input(inputs, o.output);
    SceneOptions so = o.scene;
    if (o.solid) so.unit_v = true, so.tiles = 1;  // the bake's UV layout
    const bool comparing = !o.compare.empty() || o.procedural;
    const std::vector<Method> methods = comparing ? o.compare : std::vector<Method>{o.method};
    const bool rip = std::find(methods.begin(), methods.end(), Method::ripmap) != methods.end();
    const bool bake = o.solid && (o.bake || !o.compare.empty());
    JobResult r;
    Loaded l;
    load_seed(o, so, rip, bake, l, r);
    if (o.solid && o.bake && !comparing) l.maps.solid = nullptr, l.maps.color = &*l.baked;  // render the bake
    const Scene scene = make_scene(so, l.displace ? &*l.displace : nullptr);
    auto progress = [&](double f) { if (o.progress) o.progress(f); };
    if (o.reference) {
        write_picture(o.output, render_reference(scene, o.width, o.height, l.maps, o.cmp.reference, progress).image,
                      o.display);
        return r;
    }
    if (!comparing && !o.measure) {
        SampleOptions s = o.sample;
        s.method = o.method;
        write_picture(o.output, render(scene, o.width, o.height, l.maps, s), o.display);
        return r;
    }
    CompareOptions co = o.cmp;
    co.methods = methods;
    co.sample = o.sample;
    co.displacement = l.displace ? &*l.displace : nullptr;
    co.baked = l.baked ? &*l.baked : nullptr;
    co.procedural = o.procedural || (o.solid && !comparing);
    co.progress = [&](const std::string&, double f) { progress(f); };
    const Comparison cmp = compare_methods(so, o.width, o.height, l.maps, co);
    progress(1.0);
    write_comparison(o, so, cmp, co.sweep_frames >= 2);
    r.report = seed_report(o, so, l, scene, co, cmp);
    return r;
}

JobResult run_scene_file(const TexrenderOptions& o) {
    const SceneFile f = load_scene_file(o.scene_file);
    std::vector<std::string> inputs{o.scene_file};
    for (const TextureSource& t : f.textures)
        for (const std::string& p : {t.file, t.sat})
            if (!p.empty()) inputs.push_back(p);
    refuse_overwriting_input(inputs, o.output);
    const TextureOptions base = base_options(o, false);  // each texture sets its own filter
    const SceneTextures textures = load_scene_textures(f, base);
    JobResult r;
    warn_nonfinite(f, textures, r);
    if (o.reference) {
        if (f.objects.size() != 1)
            throw UsageError(fmt::format("{}: the supersampled reference needs a one-object scene, not {} objects",
                                         o.scene_file, f.objects.size()));
        write_picture(o.output, render_reference(f.scene(), f.width, f.height, object_maps(f, 0, textures),
                                                 o.cmp.reference, [&](double x) { if (o.progress) o.progress(x); })
                                    .image,
                      o.display);
        return r;
    }
    RenderStats st;
    write_picture(o.output, render_scene_file(f, textures, &st), o.display);
    r.report = {{"scene_file", o.scene_file}, {"width", f.width},       {"height", f.height},
                {"method", std::string(to_string(f.sample.method))},   {"raster_s", st.raster_s},
                {"shade_s", st.shade_s},       {"lookups", st.lookups}, {"peak_mib", peak_memory_mib()}};
    return r;
}

}  // namespace

JobResult run_texrender(const TexrenderOptions& o) { return o.scene_file.empty() ? run_seed(o) : run_scene_file(o); }

void write_bricks(const std::string& path, int size) {
    BrickOptions b;
    b.size = size;
    write_picture(path, brick_texture(b));
}

}  // namespace parvo
