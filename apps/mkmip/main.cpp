// mkmip — build texture pyramids (MIP/RIP maps) from an image.
#include <parvo/batch_tools.h>
#include <parvo/mkmip.h>
#include <parvo_cli/batch_options.h>
#include <parvo_cli/cli.h>
#include <parvo_cli/parse.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace {

struct Front {
    parvo::cli::Files files;
    std::string wrap = "clamp", type, compare, region, full_size;
    std::optional<float> coverage;
    parvo::cli::ColorChoice color = parvo::cli::ColorChoice::auto_;
    parvo::MakeTextureOptions o;
    std::optional<parvo::Layout> layout;
    bool udim_seams = false;
};

std::array<double, 4> parse_region(const std::string& text) {
    const auto v = parvo::cli::parse_numbers("--region", text, 4, 4);
    const std::array<double, 4> r{v[0], v[1], v[2], v[3]};
    const bool small = std::all_of(r.begin(), r.end(), [](double x) { return std::abs(x) < 1e6; });
    if (!(r[2] > r[0]) || !(r[3] > r[1]) || !small)
        throw parvo::UsageError("--region '" + text + "' is not U0,V0,U1,V1 with U1 > U0, V1 > V0 and |U|, |V| < 1e6");
    return r;
}

void add_options(CLI::App& app, parvo::cli::Common& c, Front& f) {
    auto& [files, wrap, type, compare, region, full_size, coverage, color, o, layout, udim_seams] = f;
    parvo::cli::add_file_options(app, files, "Input image ('-' for standard input)",
                                 "Output: .exr/.tx/.tif (tiled MIP), or a name with %d for one file per level ('-' for "
                                 "standard output, with --format)");
    parvo::cli::add_enum(app, "-f,--filter", o.pyramid.filter, "Prefilter");
    parvo::cli::add_enum(app, "--round", o.pyramid.rounding, "Level size rounding (OpenEXR's rule)");
    app.add_option("--wrap", wrap, "Wrap mode, one or 's,t': black, clamp, periodic, mirror (default: clamp)")
        ->check([](const std::string& s) -> std::string {
            try {
                parvo::parse_wrap(s);
            } catch (const parvo::UsageError& e) {
                return e.what();
            }
            return "";
        });
    auto* lay = app.add_option_function<std::string>(
        "--layout", [&](const std::string& s) { layout = parvo::parse_enum<parvo::Layout>(s); },
        "Output layout {" + parvo::enum_choice_list<parvo::Layout>() +
            "} (default: mip, or levels when the name has %d)");
    lay->type_name("NAME");
    parvo::cli::add_enum(app, "--colorspace", color, "Input colour space (raw: data, never linearized)");
    parvo::cli::add_enum(app, "--construction", o.pyramid.construction,
                         "Build each level from the previous one (cascade) or from level 0 (direct); auto "
                         "cascades box only");
    parvo::cli::add_enum(app, "--fixnan", o.pyramid.fix_nan, "Repair non-finite pixels (none: refuse them)");
    app.add_flag("--allow-negative", o.pyramid.allow_negative,
                 "Keep negative-lobe overshoot (lanczos3, kaiser, mitchell) instead of clamping to the local range");
    app.add_option("--coverage", coverage, "Preserve alpha-test coverage at this alpha threshold per level")
        ->check(parvo::cli::finite_range(1e-6, 1 - 1e-6));
    app.add_option("-d,--type", type, "Output data type: uint8, uint16, uint32, half, float (default: input's)")
        ->check(CLI::IsMember({"uint8", "uint16", "uint32", "half", "float"}));
    parvo::cli::add_compression(app, o.write.compression);
    app.add_option("--tile", o.write.tile, "Tile size in texels (default: 64)")->check(CLI::Range(8, 4096));
    app.add_option("--finest", o.pyramid.finest, "Finest level to keep (default: 0)")->check(CLI::Range(0, 30));
    app.add_option("--coarsest", o.pyramid.coarsest, "Coarsest level to keep (default: down to 1x1)")
        ->check(CLI::Range(0, 30));
    app.add_option("--region", region,
                   "Zero the texels of every level outside this uv rectangle U0,V0,U1,V1 (what texneeds "
                   "reports as read; periodic axes wrap)");
    app.add_option("--full-size", full_size,
                   "W,H: the input is a level of a W x H texture's chain (a reduced bake): the file records "
                   "its place, so lookups measure the level against W x H");
    parvo::cli::add_format(app, o.write.format, "exr");
    parvo::cli::add_max_memory(app, c, "inputs");
    parvo::cli::add_threads(app, c);
    parvo::cli::add_report(app, c, "per-level sizes, times and error against a double-precision direct reference");
    app.add_flag("--bumpslopes", o.bumpslopes,
                 "Input is a height map: build maketx's six bump-slope channels (h, dh/ds, dh/dt and their "
                 "products) in float, then their pyramid");
    app.add_flag("--normal-map", o.normal_map,
                 "Input is a normal map: average, renormalize each level, add a roughness channel");
    parvo::cli::add_enum(app, "--roughness", o.normal.roughness, "With --normal-map: the lost length r as");
    app.add_option("--specular-power", o.normal.specular_power,
                   "With --normal-map --roughness toksvig: the specular exponent (default: 32)")
        ->check(parvo::cli::finite_range(1e-6, 1e9));
    app.add_flag("--udim-seams", udim_seams,
                 "Filter each UDIM tile's levels with its neighbour tiles' texels beyond its edges, not the wrap mode");
    app.add_option("--compare", compare, "With --report: also measure this pyramid file (e.g. maketx's) against the reference");
}

int run(Front& f, const parvo::cli::Common& c) {
    auto& [files, wrap, type, compare, region, full_size, coverage, color, o, layout, udim_seams] = f;
    o.pyramid.wrap = parvo::parse_wrap(wrap);
    o.pyramid.coverage_alpha = coverage;
    if (!type.empty()) o.write.type = parvo::parse_enum<parvo::DataType>(type);
    if (auto cs = parvo::cli::colorspace(color)) o.read.colorspace = cs;
    if (c.max_memory) o.read.max_memory = *c.max_memory;
    o.write.layout = layout ? *layout : parvo::layout_for_path(files.output);
    if (o.write.layout == parvo::Layout::levels && files.output.find("%d") == std::string::npos)
        throw parvo::UsageError("--layout levels needs '%d' in the output name");
    if (!compare.empty() && c.report.empty()) throw parvo::UsageError("--compare needs --report");
    if (udim_seams && files.inputs.size() == 1 && parvo::udim_tiles(files.inputs[0]).empty())
        throw parvo::UsageError("--udim-seams needs a UDIM set input (NAME.<UDIM>.EXT)");
    if (!compare.empty() && files.inputs.size() > 1) throw parvo::UsageError("--compare takes one input");
    if (!region.empty()) {
        if (o.write.layout == parvo::Layout::rip) throw parvo::UsageError("--region applies to MIP layouts");
        o.region = parse_region(region);
    }
    if (!full_size.empty()) {
        const auto v = parvo::cli::parse_numbers("--full-size", full_size, 2, 2);
        if (!(v[0] >= 1 && v[1] >= 1 && v[0] <= 1 << 30 && v[1] <= 1 << 30) || v[0] != std::floor(v[0]) ||
            v[1] != std::floor(v[1]))
            throw parvo::UsageError("--full-size '" + full_size + "' is not W,H in whole texels");
        o.full_size = std::array<int, 2>{int(v[0]), int(v[1])};
    }
    o.measure = !c.report.empty();
    o.compare_with = compare;
    auto single = [&](const std::string& input, const std::string& output) {
        parvo::cli::Progress progress(c, "building levels");
        o.pyramid.progress = [&](double f) { progress(f); };
        const parvo::JobResult r = parvo::run_mkmip(input, output, o);
        parvo::cli::finish(c, r);
        if (c.verbose)
            fmt::print(stderr, "mkmip: {} levels in {:.3f} s\n", r.report["levels"].size(),
                       r.report["seconds"]["total"].get<double>());
        return 0;
    };
    return parvo::cli::run_files(c, files, o.write.format.empty() ? "exr" : o.write.format, single,
                                 [&](const auto& jobs, const std::string& key) { return parvo::mkmip_batch(o, key, jobs, udim_seams); });
}

}  // namespace

int main(int argc, char** argv) {
    Front f;
    return parvo::cli::run(
        "mkmip", "Build a MIP or RIP texture pyramid from an image.", argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) { add_options(app, c, f); },
        [&](const parvo::cli::Common& c) { return run(f, c); });
}
