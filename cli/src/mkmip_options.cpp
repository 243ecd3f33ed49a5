// mkmip's options (and parvo-maketx's, which fills the same MkmipFront).
#include <parvo_cli/mkmip_options.h>
#include <parvo_cli/streaming_options.h>
#include <parvo/batch_tools.h>
#include <parvo_cli/cache_options.h>
#include <parvo_cli/parse.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace parvo::cli {

namespace {

std::array<double, 4> parse_region(const std::string& text) {
    const auto v = parse_numbers("--region", text, 4, 4);
    const std::array<double, 4> r{v[0], v[1], v[2], v[3]};
    const bool small = std::all_of(r.begin(), r.end(), [](double x) { return std::abs(x) < 1e6; });
    if (!(r[2] > r[0]) || !(r[3] > r[1]) || !small)
        throw UsageError("--region '" + text + "' is not U0,V0,U1,V1 with U1 > U0, V1 > V0 and |U|, |V| < 1e6");
    return r;
}

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::size_t from = 0;
    for (std::size_t at; (at = s.find(',', from)) != std::string::npos; from = at + 1) out.push_back(s.substr(from, at - from));
    out.push_back(s.substr(from));
    return out;
}

void add_io_options(CLI::App& app, MkmipFront& f) {
    auto& o = f.o;
    add_file_options(app, f.files, "Input image ('-' for standard input)",
                     "Output: .exr/.tx/.tif (tiled MIP), or a name with %d for one file per level ('-' for "
                     "standard output, with --format)");
    add_enum(app, "-f,--filter", o.pyramid.filter, "Prefilter");
    add_enum(app, "--round", o.pyramid.rounding, "Level size rounding (OpenEXR's rule)");
    app.add_option("--wrap", f.wrap, "Wrap mode, one or 's,t': black, clamp, periodic, mirror (default: clamp)")
        ->check([](const std::string& s) -> std::string {
            try {
                parse_wrap(s);
            } catch (const UsageError& e) {
                return e.what();
            }
            return "";
        });
    app.add_option_function<std::string>(
           "--layout", [&f](const std::string& s) { f.layout = parse_enum<Layout>(s); },
           "Output layout {" + enum_choice_list<Layout>() + "} (default: mip, or levels when the name has %d)")
        ->type_name("NAME");
    add_color(app, f.color, "Input colour space");
    add_enum(app, "--construction", o.pyramid.construction,
             "Build each level from the previous one (cascade) or from level 0 (direct); auto cascades box only");
    add_enum(app, "--fixnan", o.pyramid.fix_nan, "Repair non-finite pixels (none: refuse them)");
    app.add_flag("--highlight-compression", o.pyramid.highlight_compress,
                 "Filter range-compressed values and expand each level (maketx --hicomp): HDR highlights "
                 "neither dominate averages nor ring");
    app.add_option("--sharpen", o.pyramid.sharpen,
                   "Unsharp-mask each level after filtering, at its own texel scale: v + A (v - G*v), G a 3x3 "
                   "Gaussian (0: none)")
        ->type_name("A")
        ->check(finite_range(0, 100));
    app.add_flag("--allow-negative", o.pyramid.allow_negative,
                 "Keep negative-lobe overshoot (lanczos3, kaiser, mitchell) instead of clamping to the local range");
    app.add_option("--coverage", f.coverage, "Preserve alpha-test coverage at this alpha threshold per level")
        ->check(finite_range(1e-6, 1 - 1e-6));
    app.add_option("-d,--type", f.type, "Output data type: uint8, uint16, uint32, half, float (default: input's)")
        ->check(CLI::IsMember({"uint8", "uint16", "uint32", "half", "float"}));
    add_compression(app, o.write.compression);
    app.add_option("--tile", f.tile, "Tile size in texels, N or WxH (default: 64)")->type_name("N|WxH");
    app.add_flag("--prman", o.prman,
                 "PRMan's files (maketx --prman): tiles by type (8-bit 64x64, half/float 32x32), separate TIFF "
                 "planes, --prman-metadata");
    app.add_flag("--prman-metadata", o.prman_metadata,
                 "Write PixarTextureFormat and, in TIFF, no Exif directory (maketx --prman-metadata)");
    app.add_option("--finest", o.pyramid.finest, "Finest level to keep (default: 0)")->check(CLI::Range(0, 30));
    app.add_option("--coarsest", o.pyramid.coarsest, "Coarsest level to keep (default: down to 1x1)")
        ->check(CLI::Range(0, 30));
}

void add_source_options(CLI::App& app, MkmipFront& f) {
    auto& o = f.o;
    app.add_option("--detect", f.detect,
                   "Rewrite the source when it is so (comma-separated): constant (one tile of its colour), opaque "
                   "(drop an alpha of 1 everywhere), monochrome (RGB with R = G = B: one channel)")
        ->type_name("LIST");
    app.add_option("--channels", o.shape.channels, "Keep the first N channels (new ones 0); no --detect opaque/monochrome")
        ->check(CLI::Range(1, 1024));
    app.add_option("--channel-names", f.channel_names, "Rename the channels in order (comma-separated; empty keeps one)")
        ->type_name("LIST");
    app.add_option("--attrib", f.attributes, "Write a string attribute NAME=VALUE into every level (repeatable)")
        ->type_name("NAME=VALUE");
    app.add_option("--region", f.region,
                   "Zero the texels of every level outside this uv rectangle U0,V0,U1,V1 (what texneeds "
                   "reports as read; periodic axes wrap)");
    app.add_option("--full-size", f.full_size,
                   "W,H: the input is a level of a W x H texture's chain (a reduced bake): the file records "
                   "its place, so lookups measure the level against W x H");
    app.add_flag("--latlong", o.latlong,
                 "The input is a lat-long environment map: periodic in s, clamped in t, filtered by the solid "
                 "angle of its rows (OpenEXR: border-sampled poles, as maketx --envlatl)");
    app.add_flag("--bumpslopes", o.bumpslopes,
                 "Input is a height map: build maketx's six bump-slope channels (h, dh/ds, dh/dt and their "
                 "products) in float, then their pyramid");
    app.add_flag("--normal-map", o.normal_map,
                 "Input is a normal map: average, renormalize each level, add a roughness channel");
    add_enum(app, "--roughness", o.normal.roughness, "With --normal-map: the lost length r as");
    app.add_option("--specular-power", o.normal.specular_power,
                   "With --normal-map --roughness toksvig: the specular exponent (default: 32)")
        ->check(finite_range(1e-6, 1e9));
}

void apply_source_options(MkmipFront& f, MakeTextureOptions& o) {
    if (!f.detect.empty())
        for (const std::string& d : split(f.detect)) {
            if (d == "constant") o.shape.constant = true;
            else if (d == "opaque") o.shape.opaque = true;
            else if (d == "monochrome") o.shape.monochrome = true;
            else throw UsageError("--detect '" + d + "' is not one of: constant, opaque, monochrome");
        }
    if (o.shape.channels > 0 && (o.shape.opaque || o.shape.monochrome))
        throw UsageError("--channels sets the channel count: --detect opaque or monochrome would change it again");
    if (!f.channel_names.empty()) o.shape.names = split(f.channel_names);
    for (const std::string& a : f.attributes) {
        const auto eq = a.find('=');
        if (eq == std::string::npos || eq == 0) throw UsageError("--attrib '" + a + "' is not NAME=VALUE");
        o.attributes[a.substr(0, eq)] = a.substr(eq + 1);
    }
    if (!f.full_size.empty()) {
        const auto v = parse_numbers("--full-size", f.full_size, 2, 2);
        if (!(v[0] >= 1 && v[1] >= 1 && v[0] <= 1 << 30 && v[1] <= 1 << 30) || v[0] != std::floor(v[0]) ||
            v[1] != std::floor(v[1]))
            throw UsageError("--full-size '" + f.full_size + "' is not W,H in whole texels");
        o.full_size = std::array<int, 2>{int(v[0]), int(v[1])};
    }
}

}  // namespace

void add_mkmip_options(CLI::App& app, Common& c, MkmipFront& f) {
    add_io_options(app, f);
    add_source_options(app, f);
    add_format(app, f.o.write.format, "exr");
    add_max_memory(app, c, "inputs");
    add_streaming(app, f.o.streaming);
    add_threads(app, c);
    add_cache(app, c);
    add_report(app, c, "per-level sizes, times and error against a double-precision direct reference");
    app.add_flag("--udim-seams", f.udim_seams,
                 "Filter each UDIM tile's levels with its neighbour tiles' texels beyond its edges, not the wrap mode");
    app.add_option("--compare", f.compare, "With --report: also measure this pyramid file (e.g. maketx's) against the reference");
}

MakeTextureOptions mkmip_job_options(MkmipFront& f, const Common& c) {
    MakeTextureOptions o = f.o;
    if (o.latlong && !f.wrap.empty()) throw UsageError("--latlong wraps periodic in s and clamps t: no --wrap");
    o.pyramid.wrap = parse_wrap(f.wrap.empty() ? "clamp" : f.wrap);
    o.pyramid.coverage_alpha = f.coverage;
    if (!f.type.empty()) o.write.type = parse_enum<DataType>(f.type);
    if (auto cs = builtin_colorspace(f.color)) o.read.colorspace = cs;
    o.color = color_conversion(f.color);
    if (c.max_memory) o.read.max_memory = *c.max_memory;
    o.write.layout = f.layout ? *f.layout : layout_for_path(f.files.output);
    if (o.write.layout == Layout::levels && f.files.output.find("%d") == std::string::npos)
        throw UsageError("--layout levels needs '%d' in the output name");
    if (!f.compare.empty() && c.report.empty()) throw UsageError("--compare needs --report");
    if (f.udim_seams && f.files.inputs.size() == 1 && udim_tiles(f.files.inputs[0]).empty())
        throw UsageError("--udim-seams needs a UDIM set input (NAME.<UDIM>.EXT)");
    if (!f.compare.empty() && f.files.inputs.size() > 1) throw UsageError("--compare takes one input");
    if (f.udim_seams && o.streaming == Streaming::on)
        throw UsageError("--udim-seams filters a UDIM set whole in memory: not with --streaming on");
    if (!f.region.empty()) {
        if (o.write.layout == Layout::rip) throw UsageError("--region applies to MIP layouts");
        o.region = parse_region(f.region);
    }
    if (o.prman && !f.tile.empty()) throw UsageError("--prman sets the tile size by type: no --tile");
    if (o.prman && f.type == "uint16" && file_extension(f.files.output) != "exr")
        throw UsageError("--prman: PRMan's 16-bit textures are signed (maketx writes int16), a type parvo does not store");
    if (!f.tile.empty()) {
        const auto t = parse_dims("--tile", f.tile, 2, 8, 4096);
        o.write.tile = t[0], o.write.tile_h = t.size() > 1 ? t[1] : 0;
    }
    apply_source_options(f, o);
    o.measure = !c.report.empty();
    o.compare_with = f.compare;
    return o;
}

int run_mkmip_front(MkmipFront& f, const Common& c) {
    MakeTextureOptions o = mkmip_job_options(f, c);
    auto single = [&](const std::string& input, const std::string& output) {
        Progress progress(c, "building levels");
        o.pyramid.progress = [&](double x) { progress(x); };
        const JobResult r = run_mkmip(input, output, o);
        finish(c, r);
        const Json& s = r.report["seconds"];
        if (c.verbose || f.runstats)
            fmt::print(stderr, "{}: {} levels in {:.3f} s (read {:.3f}, source {:.3f}, build {:.3f}, write {:.3f}), peak {:.0f} MiB\n",
                       tool_name(), r.report["levels"].size(), s["total"].get<double>(), s["read"].get<double>(),
                       r.report["source"]["seconds"].get<double>(), s["build"].get<double>(), s["write"].get<double>(),
                       r.report["peak_mib"].get<double>());
        return 0;
    };
    return run_files(c, f.files, o.write.format.empty() ? "exr" : o.write.format, single,
                     [&](const auto& jobs, const std::string& key) { return mkmip_batch(o, key, jobs, f.udim_seams); });
}

}  // namespace parvo::cli
