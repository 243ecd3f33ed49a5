// texbuild — a Ninja (or make, JSON, SLURM) graph of the tool runs that make exactly what a scene reads.
#include <parvo/io.h>
#include <parvo/texbuild.h>
#include <parvo_cli/cache_options.h>
#include <parvo_cli/cli.h>

#include <fmt/format.h>

int main(int argc, char** argv) {
    parvo::TexbuildOptions o;
    std::vector<std::string> inputs;
    return parvo::cli::run(
        "texbuild", "write a Ninja/make/JSON build graph or a SLURM submit script that makes exactly the texture assets a scene file reads",
        argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) {
            app.add_option("inputs", inputs,
                           "Scene file (JSON, see texrender --scene); with --rules, or the asset library's folders "
                           "and files")
                ->required();
            app.add_option("--rules", o.rules,
                           "Rules file (JSON, data/rules.json): which tool and options build each file by name; "
                           "the first match wins");
            app.add_option("-o,--output", o.output, "Build file to write (build.ninja, Makefile, graph.json, submit.sh)")->required();
            parvo::cli::add_enum(app, "--format", o.format, "Graph form");
            app.add_option("--assets", o.assets, "Directory for the built files (default: OUTPUT's directory/assets)");
            app.add_option("--bin", o.bin, "Directory of the parvo tools (default: texbuild's own)");
            app.add_flag("--full", o.full, "Plan the unreduced assets: every level, full-size bakes (for comparisons)");
            parvo::cli::add_enum(app, "--bakes", o.bakes,
                                 "Reduced bakes: exact (level F of the full bake, its CPU time; no pixel changes) or "
                                 "band-limited (baked at level F's size: cheaper, pixels change)");
            parvo::cli::add_max_memory(app, c, "")
                ->description("Ninja: put the jobs in pools so those running at once fit in this much memory by "
                              "their predicted peaks (e.g. 8G; default: no pools)");
            app.add_option("--cpus-per-job", o.cpus, "SLURM: each job's --cpus-per-task and tool threads (default: 1)")
                ->check(CLI::Range(1, 4096));
            parvo::cli::add_report(app, c, "what texneeds reports, the job count and the built scene");
            parvo::cli::add_cache(app, c);  // passed to every job
        },
        [&](const parvo::cli::Common& c) {
            const bool scene = inputs.size() == 1 && parvo::file_extension(inputs[0]) == "json";
            if (!scene && o.rules.empty()) throw parvo::UsageError("folders and image files need --rules");
            if (!scene && (o.full || o.bakes != parvo::BakeReduction::exact))
                throw parvo::UsageError("--full and --bakes apply to scene builds");
            if (!c.cache.empty()) o.job_args = {"--cache", c.cache};
            if (c.cache_max) o.job_args.insert(o.job_args.end(), {"--cache-max", std::to_string(c.cache_max)});
            if (c.max_memory && o.format != parvo::GraphFormat::ninja)
                throw parvo::UsageError("--max-memory sets Ninja pools (SLURM jobs ask for their own memory)");
            if (o.cpus != 1 && o.format != parvo::GraphFormat::slurm) throw parvo::UsageError("--cpus-per-job is for --format slurm");
            o.max_memory = c.max_memory.value_or(0);
            if (scene) o.scene = inputs[0];
            else o.paths = inputs;
            const parvo::TexbuildResult r = parvo::run_texbuild(o);
            parvo::cli::finish(c, r);
            if (!c.quiet && scene) fmt::print(stderr, "texbuild: {} jobs; the built scene will be {}\n", r.jobs, r.scene_built);
            if (!c.quiet && !scene) fmt::print(stderr, "texbuild: {} jobs, {} files skipped\n", r.jobs, r.skipped.size());
            return 0;
        });
}
