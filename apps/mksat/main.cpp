// mksat — build a summed-area table (or an order-2/3 repeated-integration table) of an image.
#include <parvo/batch_tools.h>
#include <parvo/mksat.h>
#include <parvo_cli/batch_options.h>
#include <parvo_cli/cache_options.h>
#include <parvo_cli/cli.h>
#include <parvo_cli/color_options.h>
#include <parvo_cli/streaming_options.h>

#include <fmt/format.h>

#include <algorithm>

int main(int argc, char** argv) {
    parvo::cli::Files files;
    parvo::MakeSatOptions o;
    parvo::cli::ColorFront color;
    return parvo::cli::run(
        "mksat", "Build a summed-area table that stays exact (or within a stated bound) from an image.", argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) {
            parvo::cli::add_file_options(app, files, "Input image ('-' for standard input)",
                                         "Output table, OpenEXR ('-' for standard output)");
            parvo::cli::add_enum(app, "--mode", o.sat.storage,
                                 "Storage: exact integers (modular), float64, or float32 of mean-offset values");
            app.add_option("--order", o.sat.order,
                           "1: box (Crow), 2: tent, 3: quadratic B-spline by repeated integration (default: 1)")
                ->check(CLI::IsMember({1, 2, 3}));
            parvo::cli::add_enum(app, "--fixnan", o.sat.fix_nan, "Repair non-finite pixels (none: refuse them)");
            auto* tex = app.add_flag("--texture", o.sat.texture_values,
                                     "Sum what texrender's sat lookups read (colour decoded to linear light, alpha "
                                     "premultiplied; float32 or exact fixed point) so texrender --sat and scene "
                                     "files can use the table; without it the stored values are summed");
            parvo::cli::add_color(app, color, "With --texture: the input's colour space")->needs(tex);
            parvo::cli::add_streaming(app, o.streaming);
            parvo::cli::add_max_memory(app, c, "inputs or tables");
            parvo::cli::add_threads(app, c);
            parvo::cli::add_cache(app, c);
            parvo::cli::add_report(app, c, "storage, bounds, times and the error measured against brute-force sums on "
                                           "sample boxes");
            app.add_option("--samples", o.check.boxes, "Random boxes per size in the report (default: 200)")
                ->check(CLI::Range(1, 100000));
            app.add_option("--seed", o.check.seed, "Seed of the report's random boxes (default: 1)");
        },
        [&](const parvo::cli::Common& c) {
            if (o.sat.texture_values) o.read.colorspace = parvo::cli::builtin_colorspace(color);  // as texrender decodes
            if (!color.convert.empty() && !o.sat.texture_values) throw parvo::UsageError("--colorconvert needs --texture");
            o.color = parvo::cli::color_conversion(color);
            if (c.max_memory) o.read.max_memory = o.sat.max_memory = *c.max_memory;
            else o.sat.max_memory = o.read.max_memory;
            o.measure = !c.report.empty();
            if (o.streaming == parvo::Streaming::on && o.sat.texture_values && o.color)
                throw parvo::UsageError("--streaming on decodes texture values by the built-in colour spaces: it "
                                        "takes no OpenColorIO colour space or --colorconvert");
            o.check.footprints = std::max(10, o.check.boxes / 2);
            auto single = [&](const std::string& input, const std::string& output) {
                parvo::cli::Progress progress(c, "summing");
                o.sat.progress = [&](double f) { progress(f); };
                const parvo::JobResult r = parvo::run_mksat(input, output, o);
                parvo::cli::finish(c, r);
                const parvo::Json& rep = r.report;
                if (c.verbose)
                    fmt::print(stderr, "mksat: {} order {} table in {:.3f} s ({:.2f} Gpixel/s)\n",
                               rep["storage"].get<std::string>(), rep["order"].get<int>(),
                               rep["seconds"]["build"].get<double>(), rep["build_gpix_per_s"].get<double>());
                return 0;
            };
            return parvo::cli::run_files(c, files, "exr", single,
                                         [&](const auto&, const std::string& key) { return parvo::mksat_batch(o, key); });
        });
}
