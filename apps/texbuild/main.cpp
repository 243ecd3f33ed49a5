// texbuild — a Ninja (or make, or JSON) graph of the tool runs that make exactly what a scene reads.
#include <parvo_cli/cli.h>

#include <parvo/asset_graph.h>
#include <parvo/io.h>
#include <parvo/plot.h>

#include <fmt/format.h>

#include <filesystem>

namespace {

enum class GraphFormat { ninja, make, json };

}  // namespace

template <> struct parvo::EnumNames<GraphFormat> {
    static constexpr std::string_view what = "graph format";
    static constexpr std::pair<GraphFormat, std::string_view> names[] = {
        {GraphFormat::ninja, "ninja"}, {GraphFormat::make, "make"}, {GraphFormat::json, "json"}};
};

int main(int argc, char** argv) {
    namespace fs = std::filesystem;
    std::string scene, output;
    std::optional<std::string> assets;
    GraphFormat format = GraphFormat::ninja;
    parvo::AssetOptions o;
    return parvo::cli::run(
        "texbuild", "write a Ninja/make/JSON build graph that makes exactly the texture assets a scene file reads",
        argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) {
            app.add_option("scene", scene, "Scene file (JSON, see texrender --scene)")->required();
            app.add_option("-o,--output", output, "Build file to write (build.ninja, Makefile, graph.json)")->required();
            parvo::cli::add_enum(app, "--format", format, "Graph form");
            app.add_option("--assets", assets, "Directory for the built files (default: OUTPUT's directory/assets)");
            app.add_option("--bin", o.bin, "Directory of the parvo tools (default: texbuild's own)");
            app.add_flag("--full", o.full, "Plan the unreduced assets: every level, full-size bakes (for comparisons)");
            parvo::cli::add_report(app, c, "what texneeds reports, the job count and the built scene");
        },
        [&](const parvo::cli::Common& c) {
            const fs::path out = fs::absolute(output).lexically_normal();
            o.assets = assets ? *assets : (out.parent_path() / "assets").string();
            if (o.bin.empty()) o.bin = fs::read_symlink("/proc/self/exe").parent_path().string();
            const parvo::SceneFile f = parvo::load_scene_file(scene);
            parvo::refuse_overwriting_input({scene}, output);
            const parvo::SceneNeeds needs = parvo::scene_needs(f);
            const parvo::AssetGraph g = parvo::plan_assets(f, needs, o);
            // The command that rewrites this graph when the scene changes (Ninja's generator rule).
            std::string regen = parvo::shell_quote(g.tool_path("texbuild")) + " -q " +
                                parvo::shell_quote(g.scene_file) + " -o " + parvo::shell_quote(out.string()) +
                                " --format " + std::string(parvo::to_string(format)) + " --assets " +
                                parvo::shell_quote(fs::absolute(o.assets).lexically_normal().string()) + " --bin " +
                                parvo::shell_quote(g.bin) + (o.full ? " --full" : "");
            fs::create_directories(fs::path(g.scene_path).parent_path());
            parvo::write_text(g.scene_path, g.scene.dump(2) + "\n");
            switch (format) {
                case GraphFormat::ninja: parvo::write_text(out.string(), g.ninja(out.string(), regen)); break;
                case GraphFormat::make: parvo::write_text(out.string(), g.makefile(out.string(), regen)); break;
                case GraphFormat::json: parvo::write_text(out.string(), g.to_json().dump(2) + "\n"); break;
            }
            parvo::JobResult r{needs.to_json(), {}};
            r.report["jobs"] = g.jobs.size();
            r.report["scene_built"] = g.scene_path;
            parvo::cli::finish(c, r);
            if (!c.quiet)
                fmt::print(stderr, "texbuild: {} jobs; the built scene will be {}\n", g.jobs.size(), g.scene_path);
            return 0;
        });
}
