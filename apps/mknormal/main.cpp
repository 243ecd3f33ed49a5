// mknormal — tangent-space normal maps (or slope maps) from height maps.
#include <parvo/batch_tools.h>
#include <parvo/mknormal.h>
#include <parvo_cli/batch_options.h>
#include <parvo_cli/cache_options.h>
#include <parvo_cli/cli.h>
#include <parvo_cli/color_options.h>
#include <parvo_cli/streaming_options.h>

#include <fmt/format.h>

namespace {

CLI::Validator wrap_check() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            try {
                parvo::parse_wrap(s);
            } catch (const parvo::UsageError& e) {
                return e.what();
            }
            return "";
        },
        "", "");
}

}  // namespace

int main(int argc, char** argv) {
    parvo::cli::Files files;
    std::string wrap, type;
    parvo::MakeNormalOptions o;
    parvo::NormalOptions& n = o.normal;
    parvo::cli::ColorFront color;
    return parvo::cli::run(
        "mknormal", "Convert a height map into a tangent-space normal map.", argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) {
            parvo::cli::add_file_options(app, files, "Height map ('-' for standard input); read as data, never linearized",
                                         "Output image ('-' for standard output, with --format)");
            parvo::cli::add_enum(app, "-k,--kernel", n.kernel, "Derivative kernel, all with unit gain on a ramp");
            parvo::cli::add_color(app, color, "The heights' colour space when they are a colour image, decoded to "
                                  "scene_linear first (default: data, as stored)", false, false);
            app.add_option("--sigma", n.sigma, "Gaussian kernel's sigma in texels (default: 1)")
                ->check(parvo::cli::finite_range(0.3, 64));
            app.add_option("--height-range", n.height_range, "World height spanned by heights 0..1 (default: 1)")
                ->check(parvo::cli::finite_range(-1e30, 1e30));
            auto* ts = app.add_option("--texel-size", n.texel_size, "World size of one texel (default: 1)")
                           ->check(parvo::cli::finite_range(1e-30, 1e30));
            app.add_option("--tile-size", n.tile_size, "World width of the whole texture (texel = tile / width)")
                ->check(parvo::cli::finite_range(1e-30, 1e30))
                ->excludes(ts);
            app.add_option("-s,--scale", n.scale, "Plain strength multiplier (default: 1)")
                ->check(parvo::cli::finite_range(-1e30, 1e30));
            app.add_option("--wrap", wrap,
                           "Edges, one or 's,t': periodic, clamp, mirror, black (default: the input's wrapmodes, "
                           "else clamp)")
                ->check(wrap_check());
            parvo::cli::add_enum(app, "--convention", n.convention, "Tangent frame: gl (+Y up, glTF) or dx (+Y down)");
            parvo::cli::add_enum(app, "-e,--encoding", n.encoding, "Normal encoding");
            parvo::cli::add_enum(app, "-c,--channel", n.channel, "Height channel (luma: Rec. 709 weights)");
            parvo::cli::add_enum(app, "--output-kind", n.output,
                                 "normal map, derivative map (dh/du, dh/dv) or maketx's 6-channel bumpslopes");
            app.add_option("-d,--type", type, "Output data type: uint8, uint16, half, float (default: by encoding)")
                ->check(CLI::IsMember({"uint8", "uint16", "half", "float"}));
            app.add_option("--facet-warning", n.facet_warning_degrees,
                           "Warn when one height quantization step tilts the normal more than this (degrees; "
                           "default: 1)")
                ->check(parvo::cli::finite_range(0, 90));
            parvo::cli::add_compression(app, o.write.compression);
            parvo::cli::add_format(app, o.write.format, "exr");
            parvo::cli::add_enum(app, "--fixnan", o.fix_nan, "Repair non-finite heights (none: refuse them)");
            parvo::cli::add_streaming(app, o.streaming);
            parvo::cli::add_max_memory(app, c, "inputs");
            parvo::cli::add_threads(app, c);
            parvo::cli::add_cache(app, c);
            app.add_flag("--check-analytic", o.check_analytic,
                         "With --report: also measure the kernel on analytic plane waves and a Gaussian bump "
                         "(max angle to the exact normals)");
            parvo::cli::add_report(app, c, "times, throughput and the angle error against a double-precision evaluation");
        },
        [&](const parvo::cli::Common& c) {
            if (!wrap.empty()) n.wrap = parvo::parse_wrap(wrap);
            if (!type.empty()) o.write.type = n.type = parvo::parse_enum<parvo::DataType>(type);
            if (c.max_memory) o.read.max_memory = *c.max_memory;
            if (parvo::cli::builtin_colorspace(color).value_or(parvo::ColorSpace::raw) != parvo::ColorSpace::raw)
                throw parvo::UsageError("--colorspace " + color.space + ": heights are data; name a config's space");
            o.color = parvo::cli::color_conversion(color);
            o.measure = !c.report.empty();
            if (o.streaming == parvo::Streaming::on && (o.fix_nan != parvo::FixNan::none || o.color))
                throw parvo::UsageError(fmt::format("--streaming on reads heights as they come: it takes no {}",
                                                    o.color ? "--colorspace" : "--fixnan"));
            if (o.check_analytic && c.report.empty()) throw parvo::UsageError("--check-analytic needs --report");
            auto single = [&](const std::string& input, const std::string& output) {
                const parvo::JobResult r = parvo::run_mknormal(input, output, o);
                parvo::cli::finish(c, r);
                if (c.verbose)
                    fmt::print(stderr, "mknormal: {:.1f} Mpixel/s, {:.3f} s total\n",
                               r.report["throughput_mpixel_s"].get<double>(), r.report["seconds"]["total"].get<double>());
                return 0;
            };
            return parvo::cli::run_files(c, files, o.write.format.empty() ? "exr" : o.write.format, single,
                                         [&](const auto&, const std::string& key) { return parvo::mknormal_batch(o, key); });
        });
}
