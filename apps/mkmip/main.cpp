// mkmip — build texture pyramids (MIP/RIP maps) from an image.
#include <parvo/mktex.h>
#include <parvo_cli/cli.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

int main(int argc, char** argv) {
    std::string input, output, wrap = "clamp", type, max_memory, compare, region;
    std::optional<float> coverage;
    parvo::cli::ColorChoice color = parvo::cli::ColorChoice::auto_;
    parvo::MakeTextureOptions o;
    std::optional<parvo::Layout> layout;
    return parvo::cli::run(
        "mkmip", "Build a MIP or RIP texture pyramid from an image.", argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) {
            app.add_option("input", input, "Input image ('-' for standard input)")->required();
            app.add_option("-o,--output", output,
                           "Output: .exr/.tx/.tif (tiled MIP), or a name with %d for one file per level ('-' for "
                           "standard output, with --format)")
                ->required();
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
            app.add_option("--compression", o.write.compression, "Compression (EXR: zip, piz, none, ...; TIFF: none, zip, lzw)");
            app.add_option("--tile", o.write.tile, "Tile size in texels (default: 64)")->check(CLI::Range(8, 4096));
            app.add_option("--finest", o.pyramid.finest, "Finest level to keep (default: 0)")->check(CLI::Range(0, 30));
            app.add_option("--coarsest", o.pyramid.coarsest, "Coarsest level to keep (default: down to 1x1)")
                ->check(CLI::Range(0, 30));
            app.add_option("--region", region,
                           "Zero the texels of every level outside this uv rectangle U0,V0,U1,V1 (what texneeds "
                           "reports as read; periodic axes wrap)");
            app.add_option("--format", o.write.format, "File format (extension) when the output is '-' (default: exr)");
            app.add_option("--max-memory", max_memory, "Refuse inputs needing more memory than this (e.g. 4G; default: half the RAM)");
            app.add_option("--report", c.report, "Write a JSON report: per-level sizes, times and error against a "
                                                 "double-precision direct reference");
            app.add_flag("--normal-map", o.normal_map,
                         "Input is a normal map: average, renormalize each level, add a roughness channel");
            parvo::cli::add_enum(app, "--roughness", o.normal.roughness, "With --normal-map: the lost length r as");
            app.add_option("--specular-power", o.normal.specular_power,
                           "With --normal-map --roughness toksvig: the specular exponent (default: 32)")
                ->check(parvo::cli::finite_range(1e-6, 1e9));
            app.add_option("--compare", compare, "With --report: also measure this pyramid file (e.g. maketx's) against the reference");
        },
        [&](const parvo::cli::Common& c) {
            o.pyramid.wrap = parvo::parse_wrap(wrap);
            o.pyramid.coverage_alpha = coverage;
            if (!type.empty()) o.write.type = parvo::parse_enum<parvo::DataType>(type);
            if (auto cs = parvo::cli::colorspace(color)) o.read.colorspace = cs;
            if (!max_memory.empty()) o.read.max_memory = parvo::parse_memory_size(max_memory);
            o.write.layout = layout ? *layout : parvo::layout_for_path(output);
            if (o.write.layout == parvo::Layout::levels && output.find("%d") == std::string::npos)
                throw parvo::UsageError("--layout levels needs '%d' in the output name");
            if (!compare.empty() && c.report.empty()) throw parvo::UsageError("--compare needs --report");
            if (!region.empty()) {
                std::array<double, 4> r{};
                char sep[3] = {0, 0, 0};
                int used = 0;
                if (std::sscanf(region.c_str(), "%lf%c%lf%c%lf%c%lf%n", &r[0], &sep[0], &r[1], &sep[1], &r[2], &sep[2], &r[3],
                                &used) != 7 ||
                    used != int(region.size()) || sep[0] != ',' || sep[1] != ',' || sep[2] != ',' ||
                    !std::all_of(r.begin(), r.end(), [](double v) { return std::isfinite(v) && std::abs(v) < 1e6; }) ||
                    !(r[2] > r[0]) || !(r[3] > r[1]))
                    throw parvo::UsageError("--region '" + region + "' is not U0,V0,U1,V1 with U1 > U0 and V1 > V0");
                if (o.write.layout == parvo::Layout::rip) throw parvo::UsageError("--region applies to MIP layouts");
                o.region = r;
            }
            o.measure = !c.report.empty();
            o.compare_with = compare;
            parvo::cli::Progress progress(c, "building levels");
            o.pyramid.progress = [&](double f) { progress(f); };
            parvo::Json rep = parvo::make_texture(input, output, o);
            if (!c.report.empty()) {
                parvo::Report r("mkmip");
                for (auto& [k, v] : rep.items()) r.json()[k] = v;
                r.write(c.report);
            }
            if (c.verbose)
                fmt::print(stderr, "mkmip: {} levels in {:.3f} s\n", rep["levels"].size(),
                           rep["seconds"]["total"].get<double>());
            return 0;
        });
}
