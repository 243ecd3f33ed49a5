#include "bake_front.h"

#include <parvo/bake.h>
#include <parvo/io.h>
#include <parvo/report.h>
#include <parvo_cli/cli.h>

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <cmath>
#include <memory>
#include <sstream>

namespace parvo::bake_cli {

namespace {

// Splits `text` at `sep` and parses each item with `parse` (which returns false when bad).
template <class T, class Parse, class Message>
std::vector<T> split(const std::string& text, char sep, Parse parse, Message bad_item) {
    std::vector<T> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, sep)) {
        T value{};
        std::size_t pos = 0;
        bool ok = false;
        try {
            ok = parse(item, value, pos) && pos == item.size();
        } catch (...) {
        }
        if (!ok) throw UsageError(bad_item(item));
        v.push_back(value);
    }
    return v;
}

std::vector<double> parse_numbers(const std::string& what, const std::string& text, std::size_t lo, std::size_t hi) {
    const auto v = split<double>(
        text, ',', [](const std::string& s, double& d, std::size_t& pos) { return std::isfinite(d = std::stod(s, &pos)); },
        [&](const std::string& item) { return what + " '" + text + "': '" + item + "' is not a finite number"; });
    if (v.size() < lo || v.size() > hi)
        throw UsageError(fmt::format("{} '{}' needs {} comma-separated numbers", what, text,
                                     lo == hi ? std::to_string(lo) : fmt::format("{} to {}", lo, hi)));
    return v;
}

Vec3 vec3(const std::string& what, const std::string& text) {
    const auto v = parse_numbers(what, text, 3, 3);
    return {v[0], v[1], v[2]};
}

// "512", "512x256" or "64x64x32".
std::vector<int> parse_resolution(const std::string& text) {
    const std::string bad = "resolution '" + text + "' must be W, WxH or WxHxD with sides 1..1048576";
    auto r = split<int>(
        text, 'x', [](const std::string& s, int& n, std::size_t& pos) { return (n = std::stoi(s, &pos)) >= 1 && n <= (1 << 20); },
        [&](const std::string& item) { return bad + " (not '" + item + "')"; });
    if (r.empty() || r.size() > 3) throw UsageError(bad);
    if (r.size() == 1) r.push_back(r[0]);
    return r;
}

DataType default_type(const std::string& out) {
    const std::string e = file_extension(out);
    if (e == "exr") return DataType::half;
    if (e == "hdr" || e == "pfm" || e == "vdb") return DataType::float32;
    if (e == "tif" || e == "tiff") return DataType::uint16;
    return DataType::uint8;
}

struct Options {
    Solid solid;
    Surface surface;
    BakeOptions bake;
    std::string output, resolution = "512", ramp, format, compression, mesh_path;
    std::string origin, u_axis, v_axis, size, region, center, axis, axis_point, profile, octaves = "4", max_memory;
    std::optional<DataType> type;
    RampInterp interp = RampInterp::catmull_rom;
    int threads = 0;
};

void setup(Tool tool, CLI::App& app, cli::Common& c, Options& o) {
    app.add_option("-o,--output", o.output,
                   "Output: an image (.png, .exr, .tif, ...; '-' with --format), a .vdb volume, or a name with one "
                   "%d for a stack of slices")
        ->required();
    app.add_option("-r,--resolution", o.resolution, "W, WxH (image) or WxHxD (volume) (default: 512)");
    if (tool == Tool::noise) cli::add_enum(app, "--pattern", o.solid.pattern, "Solid texture");
    cli::add_enum(app, "--noise", o.solid.noise, "Noise basis");
    app.add_option("--seed", o.solid.seed, "Seed: every seed is a different, reproducible texture (default: 0)");
    app.add_option("--frequency", o.solid.frequency, "Lattice cells per unit at octave 0 (default: 4)")
        ->check(cli::finite_range(1e-12, 1099511627776.0));
    app.add_option("--octaves", o.octaves,
                   "Octaves, or 'auto' for as many as the grid holds (default: " + o.octaves + ")");
    app.add_flag("--no-clamp", [&o](std::int64_t) { o.solid.clamp = false; },
                 "Keep octaves above the grid's Nyquist frequency (they alias)");
    app.add_option("--lacunarity", o.solid.lacunarity, "Frequency ratio between octaves (default: 2)")
        ->check(cli::finite_range(1.0 + 1e-9, 16));
    app.add_option("--gain", o.solid.gain, "Amplitude ratio between octaves (default: 0.5)")->check(cli::finite_range(1e-9, 4));
    app.add_option("--stripes", o.solid.stripes, "Marble stripes / wood rings per unit (default: 2)")
        ->check(cli::finite_range(0, 1e12));
    app.add_option("--amplitude", o.solid.amplitude, "Marble/wood displacement by noise, in units (default: 0.25)")
        ->check(cli::finite_range(-1e12, 1e12));
    app.add_option("--axis", o.axis, "Marble: across the stripes; wood: ring axis (X,Y,Z; default: 1,0,0)");
    app.add_option("--axis-point", o.axis_point, "Wood: a point on the ring axis (X,Y,Z; default: 0,0,0)");
    app.add_option("--ramp", o.ramp,
                   "Colour ramp: a preset (" + [] {
                       std::string s;
                       for (const auto& n : ramp_presets()) s += (s.empty() ? "" : ", ") + n;
                       return s;
                   }() + ") or stops T:RRGGBB,... (default: " + (tool == Tool::marble ? "marble" : "none, one channel") + ")");
    cli::add_enum(app, "--ramp-interp", o.interp, "Ramp interpolation");
    cli::add_enum(app, "--surface", o.surface.kind, "What the 2D texture is carved from (its UV layout)");
    app.add_option("--mesh", o.mesh_path, "OBJ mesh with UVs (implies --surface mesh)");
    app.add_option("--padding", o.surface.padding, "Mesh: texels around UV islands that get texture (default: 2)")
        ->check(CLI::Range(0, 64));
    app.add_option("--origin", o.origin, "Plane corner / volume corner (X,Y,Z; default: 0,0,0)");
    app.add_option("--u", o.u_axis, "Plane: edge along the image's rows (X,Y,Z; default: 1,0,0)");
    app.add_option("--v", o.v_axis, "Plane: edge down the image's columns (X,Y,Z; default: 0,1,0)");
    app.add_option("--size", o.size, "Volume: box size (X,Y,Z; default: 1,1,1)");
    app.add_option("--region", o.region,
                   "Shortcut: X0,Y0,X1,Y1[,Z] for an axis-aligned plane at Z, or X0,Y0,Z0,X1,Y1,Z1 for a volume");
    app.add_option("--center", o.center, "Sphere/cylinder/revolution centre (X,Y,Z; default: 0,0,0)");
    app.add_option("--radius", o.surface.radius, "Sphere/cylinder radius (default: 0.5)")->check(cli::finite_range(1e-12, 1e12));
    app.add_option("--height", o.surface.height, "Cylinder/revolution height (default: 1)")->check(cli::finite_range(1e-12, 1e12));
    app.add_option("--profile", o.profile, "Revolution: radii from top to bottom, equally spaced (R0,R1,...)");
    app.add_flag("--tileable", o.bake.tileable, "Make the texture repeat seamlessly (axis-aligned plane or volume)");
    app.add_option_function<std::string>(
           "-d,--type", [&o](const std::string& s) { o.type = parse_enum<DataType>(s); },
           "Data type {" + enum_choice_list<DataType>() + "} (default: uint8; uint16 for TIFF, half for EXR, float for VDB)")
        ->type_name("NAME");
    app.add_option("--compression", o.compression, "Image compression (EXR: zip, piz, ...; TIFF: zip, lzw)");
    app.add_option("--format", o.format, "Image format (extension) when the output is '-' (default: png)");
    app.add_option("--max-memory", o.max_memory, "Refuse resolutions needing more memory than this (e.g. 4G; default: half the RAM)");
    app.add_option("-j,--threads", o.threads, "Threads (default: all cores)")->check(CLI::Range(1, 1024));
    app.add_option("--report", c.report, "Write a JSON report: octaves used, time, samples/s, error against the "
                                         "double-precision reference");
}

int run(Tool tool, const cli::Common& c, Options& o) {
    Solid& s = o.solid;
    if (tool == Tool::marble) s.pattern = Pattern::marble;
    if (o.octaves == "auto") s.octaves = 0;
    else {
        try {
            std::size_t pos = 0;
            s.octaves = std::stoi(o.octaves, &pos);
            if (pos != o.octaves.size()) throw 0;
        } catch (...) {
            throw UsageError("--octaves '" + o.octaves + "' must be a count (1..32) or 'auto'");
        }
        if (s.octaves < 1) throw UsageError("--octaves must be at least 1 (or 'auto')");
    }
    if (!o.axis.empty()) s.axis = vec3("--axis", o.axis);
    if (!o.axis_point.empty()) s.center = vec3("--axis-point", o.axis_point);
    const std::string ramp = !o.ramp.empty() ? o.ramp : (tool == Tool::marble ? "marble" : "");
    if (!ramp.empty() && ramp != "none") o.bake.ramp = parse_ramp(ramp, o.interp);

    const std::vector<int> res = parse_resolution(o.resolution);
    const bool volume = res.size() == 3;
    const std::string ext = o.output == "-" ? (o.format.empty() ? "png" : o.format) : file_extension(o.output);
    const bool stack = o.output.find('%') != std::string::npos;
    if (volume && ext != "vdb" && !stack)
        throw UsageError("a volume (WxHxD) is written as .vdb or as slices named with %d, not '" + o.output + "'");
    if (!volume && (ext == "vdb" || stack))
        throw UsageError("'" + o.output + "' is a volume output: give the resolution as WxHxD");
    if (stack) slice_path(o.output, 0);  // checks the pattern before any work
    Box box;
    if (!o.origin.empty()) o.surface.origin = box.origin = vec3("--origin", o.origin);
    if (!o.u_axis.empty()) o.surface.u_axis = vec3("--u", o.u_axis);
    if (!o.v_axis.empty()) o.surface.v_axis = vec3("--v", o.v_axis);
    if (!o.size.empty()) box.size = vec3("--size", o.size);
    if (!o.center.empty()) o.surface.center = vec3("--center", o.center);
    if (!o.profile.empty()) o.surface.profile = parse_numbers("--profile", o.profile, 2, 1024);
    if (!o.region.empty()) {
        if (!o.origin.empty() || !o.u_axis.empty() || !o.v_axis.empty() || !o.size.empty())
            throw UsageError("--region replaces --origin, --u, --v and --size: give one or the other");
        const auto r = parse_numbers("--region", o.region, volume ? 6 : 4, volume ? 6 : 5);
        if (volume) {
            box.origin = {r[0], r[1], r[2]};
            box.size = {r[3] - r[0], r[4] - r[1], r[5] - r[2]};
        } else {
            o.surface.origin = {r[0], r[1], r.size() == 5 ? r[4] : 0.0};
            o.surface.u_axis = {r[2] - r[0], 0, 0};
            o.surface.v_axis = {0, r[3] - r[1], 0};
        }
    }
    std::unique_ptr<Mesh> mesh;
    if (!o.mesh_path.empty()) {
        refuse_overwriting_input({o.mesh_path}, o.output);
        mesh = std::make_unique<Mesh>(read_obj(o.mesh_path));
        o.surface.kind = SurfaceKind::mesh;
        o.surface.mesh = mesh.get();
        if (mesh->faces_without_uv) cli::warn(c, fmt::format("{}: {} faces without UVs skipped", o.mesh_path, mesh->faces_without_uv));
    } else if (o.surface.kind == SurfaceKind::mesh) {
        throw UsageError("--surface mesh needs --mesh FILE.obj");
    }
    if (volume && o.surface.kind != SurfaceKind::plane)
        throw UsageError("--surface applies to 2D textures; a volume bakes the box (--origin, --size)");

    // The baked texels (volumes as float), refused before anything is allocated.
    const std::size_t cap = o.max_memory.empty() ? default_memory_cap() : parse_memory_size(o.max_memory);
    const int nc = o.bake.ramp ? 3 : 1;
    const double texels = double(res[0]) * res[1] * (volume ? res[2] : 1);
    o.bake.type = o.type ? *o.type : default_type(o.output == "-" ? "x." + ext : o.output);
    require_memory(o.output == "-" ? "<stdout>" : o.output, texels * nc * (volume ? 4.0 : double(type_size(o.bake.type))), cap,
                   fmt::format("{} {} of {} channel{}", volume ? "a volume" : "an image", o.resolution, nc, nc > 1 ? "s" : ""));
    std::unique_ptr<tbb::global_control> threads;
    if (o.threads > 0)
        threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o.threads);
    cli::Progress progress(c, volume ? "baking voxels" : "baking texels");
    o.bake.progress = [&](double f) { progress(f); };
    Stopwatch total;
    BakeReport rep;
    std::vector<std::string> files{o.output};
    WriteOptions wo;
    wo.compression = o.compression;
    wo.format = ext;
    if (volume) {
        box.nx = res[0], box.ny = res[1], box.nz = res[2];
        const Volume v = bake_volume(s, box, o.bake, &rep);
        if (stack) files = write_slices(o.output, v, o.bake.type, wo);
        else write_vdb(o.output, v);
    } else {
        o.bake.width = res[0], o.bake.height = res[1];
        const Image img = bake_image(s, o.surface, o.bake, &rep);
        wo.type = o.bake.type;
        write_image(o.output, img, wo);
    }
    progress(1.0);
    if (c.verbose)
        fmt::print(stderr, "{}: {} octaves of {} ({} below Nyquist), {:.3f} s, {:.1f} M samples/s\n", cli::tool_name(),
                   rep.octaves_max, rep.bands.requested ? std::to_string(rep.bands.requested) : "auto",
                   rep.bands.below_nyquist, rep.seconds, rep.samples_per_s / 1e6);
    if (!c.report.empty()) {
        Report r(cli::tool_name());
        Json& j = r.json();
        j["pattern"] = to_string(s.pattern);
        j["noise"] = to_string(s.noise);
        j["seed"] = s.seed;
        j["resolution"] = res;
        j["kind"] = volume ? (stack ? "slices" : "vdb") : std::string(to_string(o.surface.kind));
        j["clamp"] = s.clamp;
        j["threads"] = o.threads > 0 ? o.threads : int(tbb::info::default_concurrency());
        const Json bake = to_json(rep);
        for (const auto& [k, v] : bake.items()) j[k] = v;
        j["seconds_total"] = total.seconds();
        j["outputs"] = files;
        r.write(c.report);
    }
    return 0;
}

}  // namespace

int main(Tool tool, int argc, char** argv) {
    Options o;
    if (tool == Tool::marble) o.octaves = "6";
    else o.solid.pattern = Pattern::noise;
    const char* name = tool == Tool::marble ? "bake-marble" : "bake-noise";
    const char* desc = tool == Tool::marble
                           ? "Bake marble (stripes perturbed by turbulence, through a colour ramp) to an image, a UV "
                             "layout or a volume."
                           : "Bake a solid texture (noise, turbulence, fBm, marble, wood) to an image, a UV layout or "
                             "a volume.";
    return cli::run(name, desc, argc, argv, [&](CLI::App& app, cli::Common& c) { setup(tool, app, c, o); },
                    [&](const cli::Common& c) { return run(tool, c, o); });
}

}  // namespace parvo::bake_cli
