// bake-marble — bake the lecture's marble (stripes perturbed by turbulence, through a colour ramp).
#include <parvo/bake_job.h>
#include <parvo_cli/bake_options.h>
#include <parvo_cli/cli.h>

#include <fmt/format.h>

int main(int argc, char** argv) {
    parvo::cli::BakeFront f;
    return parvo::cli::run(
        "bake-marble",
        "Bake marble (stripes perturbed by turbulence, through a colour ramp) to an image, a UV layout or a volume.",
        argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) { add_bake_options(app, c, f, parvo::cli::BakeTool::marble); },
        [&](const parvo::cli::Common& c) {
            parvo::BakeJobOptions o = parvo::cli::bake_job_options(f, c);
            return parvo::cli::cached(c, parvo::cli::bake_files(o), [&] {
                parvo::cli::Progress progress(c, o.depth > 0 ? "baking voxels" : "baking texels");
                o.bake.progress = [&](double x) { progress(x); };
                const parvo::JobResult r = parvo::run_bake(o);
                progress(1.0);
                parvo::cli::finish(c, r);
                if (c.verbose) fmt::print(stderr, "bake-marble: {}\n", parvo::cli::bake_summary(r));
                return 0;
            });
        });
}
