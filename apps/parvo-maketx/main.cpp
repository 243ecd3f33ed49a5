// parvo-maketx — maketx's command line, run as mkmip: a pipeline swaps the binary.
#include "maketx_table.h"

#include <parvo_cli/cache_options.h>

int main(int argc, char** argv) {
    parvo::cli::MkmipFront f;
    parvo::maketx::Said said;
    return parvo::cli::run(
        "parvo-maketx", "Build a tiled MIP texture from maketx's command line (maketx 2.4 options).", argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) {
            app.add_option("input", f.files.inputs, "Input image")->required()->expected(1);
            f.files.app = &app;  // -u's build key: the maketx options given
            add_maketx_options(app, f, said);
            parvo::cli::add_threads(app, c);
            parvo::cli::add_cache(app, c);  // parvo's: maketx has none
        },
        [&](const parvo::cli::Common& c) {
            if (f.files.output.empty()) throw parvo::UsageError("no output file (-o FILE)");
            resolve(said, f);
            return run_mkmip_front(f, c);
        });
}
