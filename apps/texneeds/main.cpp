// texneeds — what a scene reads of each texture: MIP levels, texel regions, RIP/SAT, bake size.
#include <parvo/texbuild.h>
#include <parvo_cli/cli.h>

#include <fmt/format.h>

int main(int argc, char** argv) {
    std::string scene;
    return parvo::cli::run(
        "texneeds", "report which levels, texel regions, tables and bake sizes a scene file reads of each texture",
        argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) {
            app.add_option("scene", scene, "Scene file (JSON, see texrender --scene)")->required();
            parvo::cli::add_report(app, c, "the needs");
        },
        [&](const parvo::cli::Common& c) {
            std::string summary;
            parvo::cli::finish(c, parvo::run_texneeds(scene, &summary));
            if (c.report != "-" && !c.quiet) fmt::print("{}", summary);
            return 0;
        });
}
