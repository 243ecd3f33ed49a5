// texneeds — what a scene reads of each texture: MIP levels, texel regions, RIP/SAT, bake size.
#include <parvo_cli/cli.h>
#include <parvo/report.h>

#include <parvo/needs.h>

#include <fmt/format.h>

int main(int argc, char** argv) {
    std::string scene;
    return parvo::cli::run(
        "texneeds", "report which levels, texel regions, tables and bake sizes a scene file reads of each texture",
        argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) {
            app.add_option("scene", scene, "Scene file (JSON, see texrender --scene)")->required();
            app.add_option("--report", c.report, "Write the needs as JSON ('-' for standard output)");
        },
        [&](const parvo::cli::Common& c) {
            const parvo::SceneNeeds n = parvo::scene_needs(parvo::load_scene_file(scene));
            if (!c.report.empty()) {
                parvo::Report r("texneeds");
                const parvo::Json j = n.to_json();
                for (const auto& [k, v] : j.items()) r.json()[k] = v;
                r.write(c.report);
            }
            if (c.report != "-" && !c.quiet) fmt::print("{}", n.summary());
            return 0;
        });
}
