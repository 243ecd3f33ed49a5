// bake-marble — bake the lecture's marble (stripes perturbed by turbulence, through a colour ramp).
#include <parvo/bake_job.h>
#include <parvo_cli/bake_options.h>
#include <parvo_cli/cli.h>

int main(int argc, char** argv) {
    parvo::cli::BakeFront f;
    return parvo::cli::run(
        "bake-marble",
        "Bake marble (stripes perturbed by turbulence, through a colour ramp) to an image, a UV layout or a volume.",
        argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) { add_bake_options(app, c, f, parvo::cli::BakeTool::marble); },
        [&](const parvo::cli::Common& c) { return parvo::cli::run_bake_front(f, c); });
}
