// The command line of bake-noise and bake-marble (bake_options.h).
#include <parvo_cli/bake_options.h>
#include <parvo_cli/streaming_options.h>

#include <parvo_cli/parse.h>

#include <parvo/error.h>
#include <parvo/volume.h>

#include <fmt/format.h>

#include <cstdint>

namespace parvo::cli {

namespace {

std::string ramp_help(BakeTool tool) {
    std::string presets;
    for (const auto& n : ramp_presets()) presets += (presets.empty() ? "" : ", ") + n;
    return "Colour ramp: a preset (" + presets + ") or stops T:RRGGBB,... (default: " +
           (tool == BakeTool::marble ? "marble" : "none, one channel") + ")";
}

// What is baked: the solid texture and its colour ramp.
void add_solid_options(CLI::App& app, BakeFront& f) {
    Solid& s = f.job.solid;
    if (f.tool == BakeTool::noise) add_enum(app, "--pattern", s.pattern, "Solid texture");
    add_enum(app, "--noise", s.noise, "Noise basis");
    app.add_option("--seed", s.seed, "Seed: every seed is a different, reproducible texture (default: 0)");
    app.add_option("--frequency", s.frequency, "Lattice cells per unit at octave 0 (default: 4)")
        ->check(finite_range(1e-12, 1099511627776.0));
    app.add_option("--octaves", f.octaves,
                   "Octaves, or 'auto' for as many as the grid holds (default: " + f.octaves + ")");
    app.add_flag("--no-clamp", [&s](std::int64_t) { s.clamp = false; },
                 "Keep octaves above the grid's Nyquist frequency (they alias)");
    app.add_option("--lacunarity", s.lacunarity, "Frequency ratio between octaves (default: 2)")
        ->check(finite_range(1.0 + 1e-9, 16));
    app.add_option("--gain", s.gain, "Amplitude ratio between octaves (default: 0.5)")->check(finite_range(1e-9, 4));
    app.add_option("--stripes", s.stripes, "Marble stripes / wood rings per unit (default: 2)")
        ->check(finite_range(0, 1e12));
    app.add_option("--amplitude", s.amplitude, "Marble/wood displacement by noise, in units (default: 0.25)")
        ->check(finite_range(-1e12, 1e12));
    app.add_option("--axis", f.axis, "Marble: across the stripes; wood: ring axis (X,Y,Z; default: 1,0,0)");
    app.add_option("--axis-point", f.axis_point, "Wood: a point on the ring axis (X,Y,Z; default: 0,0,0)");
    app.add_option("--ramp", f.ramp, ramp_help(f.tool));
    add_enum(app, "--ramp-interp", f.interp, "Ramp interpolation");
}

// Where it is baked: the surface or the volume's box.
void add_geometry_options(CLI::App& app, BakeFront& f) {
    Surface& s = f.job.surface;
    add_enum(app, "--surface", s.kind, "What the 2D texture is carved from (its UV layout)");
    app.add_option("--mesh", f.job.mesh, "OBJ mesh with UVs (implies --surface mesh)");
    app.add_option("--padding", s.padding, "Mesh: texels around UV islands that get texture (default: 2)")
        ->check(CLI::Range(0, 64));
    app.add_option("--origin", f.origin, "Plane corner / volume corner (X,Y,Z; default: 0,0,0)");
    app.add_option("--u", f.u_axis, "Plane: edge along the image's rows (X,Y,Z; default: 1,0,0)");
    app.add_option("--v", f.v_axis, "Plane: edge down the image's columns (X,Y,Z; default: 0,1,0)");
    app.add_option("--size", f.size, "Volume: box size (X,Y,Z; default: 1,1,1)");
    app.add_option("--region", f.region,
                   "Shortcut: X0,Y0,X1,Y1[,Z] for an axis-aligned plane at Z, or X0,Y0,Z0,X1,Y1,Z1 for a volume");
    app.add_option("--center", f.center, "Sphere/cylinder/revolution centre (X,Y,Z; default: 0,0,0)");
    app.add_option("--radius", s.radius, "Sphere/cylinder radius (default: 0.5)")->check(finite_range(1e-12, 1e12));
    app.add_option("--height", s.height, "Cylinder/revolution height (default: 1)")->check(finite_range(1e-12, 1e12));
    app.add_option("--profile", f.profile, "Revolution: radii from top to bottom, equally spaced (R0,R1,...)");
    app.add_flag("--tileable", f.job.bake.tileable, "Make the texture repeat seamlessly (axis-aligned plane or volume)");
}

int parse_octaves(const std::string& text) {
    if (text == "auto") return 0;
    int n = 0;
    try {
        std::size_t pos = 0;
        n = std::stoi(text, &pos);
        if (pos != text.size()) throw 0;
    } catch (...) {
        throw UsageError("--octaves '" + text + "' must be a count (1..32) or 'auto'");
    }
    if (n < 1) throw UsageError("--octaves must be at least 1 (or 'auto')");
    return n;
}

// --origin, --u, --v, --size or --region: the plane or the volume's box.
void parse_placement(const BakeFront& f, bool volume, BakeJobOptions& o) {
    if (!f.origin.empty()) o.surface.origin = o.box.origin = parse_vec3("--origin", f.origin);
    if (!f.u_axis.empty()) o.surface.u_axis = parse_vec3("--u", f.u_axis);
    if (!f.v_axis.empty()) o.surface.v_axis = parse_vec3("--v", f.v_axis);
    if (!f.size.empty()) o.box.size = parse_vec3("--size", f.size);
    if (!f.center.empty()) o.surface.center = parse_vec3("--center", f.center);
    if (!f.profile.empty()) o.surface.profile = parse_numbers("--profile", f.profile, 2, 1024);
    if (f.region.empty()) return;
    if (!f.origin.empty() || !f.u_axis.empty() || !f.v_axis.empty() || !f.size.empty())
        throw UsageError("--region replaces --origin, --u, --v and --size: give one or the other");
    const auto r = parse_numbers("--region", f.region, volume ? 6 : 4, volume ? 6 : 5);
    if (volume) {
        o.box.origin = {r[0], r[1], r[2]};
        o.box.size = {r[3] - r[0], r[4] - r[1], r[5] - r[2]};
    } else {
        o.surface.origin = {r[0], r[1], r.size() == 5 ? r[4] : 0.0};
        o.surface.u_axis = {r[2] - r[0], 0, 0};
        o.surface.v_axis = {0, r[3] - r[1], 0};
    }
}

}  // namespace

void add_bake_options(CLI::App& app, Common& c, BakeFront& f, BakeTool tool) {
    f.tool = tool;
    f.job.solid.pattern = tool == BakeTool::marble ? Pattern::marble : Pattern::noise;
    if (tool == BakeTool::marble) f.octaves = "6";
    app.add_option("-o,--output", f.job.output,
                   "Output: an image (.png, .exr, .tif, ...; '-' with --format), a .vdb volume, or a name with one "
                   "%d for a stack of slices")
        ->required();
    app.add_option("-r,--resolution", f.resolution, "W, WxH (image) or WxHxD (volume) (default: 512)");
    add_solid_options(app, f);
    add_geometry_options(app, f);
    app.add_option_function<std::string>(
           "-d,--type", [&f](const std::string& s) { f.job.type = parse_enum<DataType>(s); },
           "Data type {" + enum_choice_list<DataType>() + "} (default: uint8; uint16 for TIFF, half for EXR, float for VDB)")
        ->type_name("NAME");
    app.add_option("--box-level", f.job.box_level,
                   "K: write level K of the bake's box pyramid in float (what mkmip's level K of the full bake "
                   "holds, from full-density texels; sides divisible by 2^K, a float --type)")
        ->check(CLI::Range(1, 20));
    add_compression(app, f.job.compression);
    add_format(app, f.job.format, "png");
    add_color(app, f.color, "The output's colour space, which the ramp's linear colours are taken to be in", false);
    add_streaming(app, f.job.streaming);
    add_max_memory(app, c, "resolutions");
    add_threads(app, c);
    add_cache(app, c);
    add_report(app, c, "octaves used, time, samples/s, error against the double-precision reference");
}

BakeJobOptions bake_job_options(const BakeFront& f, const Common& c) {
    BakeJobOptions o = f.job;
    o.solid.octaves = parse_octaves(f.octaves);
    if (!f.axis.empty()) o.solid.axis = parse_vec3("--axis", f.axis);
    if (!f.axis_point.empty()) o.solid.center = parse_vec3("--axis-point", f.axis_point);
    const std::string ramp = !f.ramp.empty() ? f.ramp : (f.tool == BakeTool::marble ? "marble" : "");
    if (!ramp.empty() && ramp != "none") o.bake.ramp = parse_ramp(ramp, f.interp);

    std::vector<int> res = parse_dims("resolution", f.resolution, 3, 1, 1 << 20);
    if (res.size() == 1) res.push_back(res[0]);
    const bool volume = res.size() == 3;
    o.width = res[0], o.height = res[1], o.depth = volume ? res[2] : 0;
    o.resolution_text = f.resolution;
    if (builtin_colorspace(f.color))
        throw UsageError("--colorspace " + f.color.space + ": a bake's encoding follows its type; name a config's space");
    o.color = color_conversion(f.color);
    check_bake_output(o);  // before the texts below, as the tools always did
    parse_placement(f, volume, o);
    if (o.mesh.empty() && o.surface.kind == SurfaceKind::mesh) throw UsageError("--surface mesh needs --mesh FILE.obj");
    if (volume && (o.surface.kind != SurfaceKind::plane || !o.mesh.empty()))
        throw UsageError("--surface applies to 2D textures; a volume bakes the box (--origin, --size)");
    // The solid refuses this too, but without naming the option that turned clamping off.
    if (o.solid.octaves == 0 && !o.solid.clamp)
        throw UsageError("automatic octaves need band-limiting (drop --no-clamp or give a count)");
    if (o.streaming == Streaming::on) {  // the job refuses these too, without the options' names
        const char* what = volume ? "a volume" : !o.mesh.empty() ? "--mesh" : o.box_level > 0 ? "--box-level"
                           : o.color ? "--colorspace" : nullptr;
        if (what) throw UsageError(fmt::format("--streaming on bakes a plain image: it takes no {}", what));
    }
    if (c.max_memory) o.max_memory = *c.max_memory;
    return o;
}

CacheFiles bake_files(const BakeJobOptions& o) {
    CacheFiles f;
    if (o.depth > 0 && o.output.find('%') != std::string::npos)
        for (int z = 0; z < o.depth; ++z) f.outputs.push_back(slice_path(o.output, z));
    else f.outputs.push_back(o.output);
    return f;
}

int run_bake_front(const BakeFront& f, const Common& c) {
    BakeJobOptions o = bake_job_options(f, c);
    return cached(c, bake_files(o), [&] {
        Progress progress(c, o.depth > 0 ? "baking voxels" : "baking texels");
        o.bake.progress = [&](double x) { progress(x); };
        const JobResult r = run_bake(o);
        progress(1.0);
        finish(c, r);
        if (c.verbose) fmt::print(stderr, "{}: {}\n", tool_name(), bake_summary(r));
        return 0;
    });
}

std::string bake_summary(const JobResult& r) {
    const Json& j = r.report;
    const Json& requested = j["octaves_requested"];
    return fmt::format("{} octaves of {} ({} below Nyquist), {:.3f} s, {:.1f} M samples/s", j["octaves_used"].get<int>(),
                       requested.is_string() ? requested.get<std::string>() : std::to_string(requested.get<int>()),
                       j["octaves_below_nyquist"].get<int>(), j["seconds"].get<double>(),
                       j["samples_per_s"].get<double>() / 1e6);
}

}  // namespace parvo::cli
