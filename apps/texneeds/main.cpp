// texneeds — what a scene reads of each texture: MIP levels, texel regions, RIP/SAT, bake size.
#include <parvo_cli/cli.h>

#include <parvo/needs.h>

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
            const parvo::SceneNeeds n = parvo::scene_needs(parvo::load_scene_file(scene));
            parvo::cli::finish(c, {n.to_json(), {}});
            if (c.report != "-" && !c.quiet) fmt::print("{}", n.summary());
            return 0;
        });
}
