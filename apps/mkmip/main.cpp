// mkmip — build texture pyramids (MIP/RIP maps) from an image.
#include <parvo_cli/mkmip_options.h>

int main(int argc, char** argv) {
    parvo::cli::MkmipFront f;
    return parvo::cli::run(
        "mkmip", "Build a MIP or RIP texture pyramid from an image.", argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) { add_mkmip_options(app, c, f); },
        [&](const parvo::cli::Common& c) { return run_mkmip_front(f, c); });
}
