// bake-noise — bake noise, turbulence, fBm, marble or wood to an image, a UV layout or a volume.
#include <parvo/bake_job.h>
#include <parvo_cli/bake_options.h>
#include <parvo_cli/cli.h>

int main(int argc, char** argv) {
    parvo::cli::BakeFront f;
    return parvo::cli::run(
        "bake-noise",
        "Bake a solid texture (noise, turbulence, fBm, marble, wood) to an image, a UV layout or a volume.", argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) { add_bake_options(app, c, f, parvo::cli::BakeTool::noise); },
        [&](const parvo::cli::Common& c) { return parvo::cli::run_bake_front(f, c); });
}
