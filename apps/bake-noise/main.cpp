// bake-noise — bake noise, turbulence, fBm, marble or wood to an image, a UV layout or a volume.
#include <parvo/bake_job.h>
#include <parvo_cli/bake_options.h>
#include <parvo_cli/cli.h>

#include <fmt/format.h>

int main(int argc, char** argv) {
    parvo::cli::BakeFront f;
    return parvo::cli::run(
        "bake-noise",
        "Bake a solid texture (noise, turbulence, fBm, marble, wood) to an image, a UV layout or a volume.", argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) { add_bake_options(app, c, f, parvo::cli::BakeTool::noise); },
        [&](const parvo::cli::Common& c) {
            parvo::BakeJobOptions o = parvo::cli::bake_job_options(f, c);
            return parvo::cli::cached(c, parvo::cli::bake_files(o), [&] {
                parvo::cli::Progress progress(c, o.depth > 0 ? "baking voxels" : "baking texels");
                o.bake.progress = [&](double x) { progress(x); };
                const parvo::JobResult r = parvo::run_bake(o);
                progress(1.0);
                parvo::cli::finish(c, r);
                if (c.verbose) fmt::print(stderr, "bake-noise: {}\n", parvo::cli::bake_summary(r));
                return 0;
            });
        });
}
