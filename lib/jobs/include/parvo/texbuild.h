// parvo/texbuild.h — the texneeds and texbuild jobs: what a scene reads, and the build graph
// that makes exactly that. (layer: jobs)
//
//   parvo::JobResult n = parvo::run_texneeds("scene.json");   // n.report: the needs; summary()
//   parvo::TexbuildOptions o;  o.scene = "scene.json";  o.output = "out/build.ninja";
//   parvo::JobResult b = parvo::run_texbuild(o);   // writes the graph and the built scene's JSON
//
// The graph rewrites itself when the scene changes (Ninja's generator rule, make's Makefile
// rule) with the same settings; it works from its own folder whatever paths were given (all
// paths in it are absolute). The report is what texneeds reports, the job count and the built
// scene's path. Pitfall: the output may not be the scene file.
// With `rules` (asset_rules.h) and `paths` instead of a scene, the graph builds an asset
// library: each file or UDIM set under the folders and files in `paths` by the first rule
// that matches it; the report lists the jobs and the files no rule matched ("skipped"). With
// a scene and rules, a texture's job gets its rule's options that the plan does not set.
// Every job's peak memory is predicted (job_memory.h; the JSON graph's peak_bytes); with
// `max_memory`, a Ninja graph puts the jobs in pools that keep them within it, and slurm
// writes a submit script (asset_schedule.h) whose logs go to OUTPUT's folder/STEM.logs. A job
// whose input header cannot be read gets no prediction (a warning; it fails when it runs).
#pragma once
#include <parvo/asset_graph.h>
#include <parvo/job.h>
#include <parvo/needs.h>

#include <optional>
#include <string>
#include <vector>

namespace parvo {

enum class GraphFormat { ninja, make, json, slurm };
template <> struct EnumNames<GraphFormat> {
    static constexpr std::string_view what = "graph format";
    static constexpr std::pair<GraphFormat, std::string_view> names[] = {
        {GraphFormat::ninja, "ninja"}, {GraphFormat::make, "make"}, {GraphFormat::json, "json"},
        {GraphFormat::slurm, "slurm"}};
};

// The needs as the report; `summary` gets the human-readable lines when not null.
JobResult run_texneeds(const std::string& scene, std::string* summary = nullptr);

struct TexbuildOptions {
    std::string scene, output;
    GraphFormat format = GraphFormat::ninja;
    std::optional<std::string> assets;  // default: the output's directory / assets
    std::string bin;                    // the tools' directory; default: this program's
    bool full = false;                  // every level, full-size bakes (for comparisons)
    BakeReduction bakes = BakeReduction::exact;  // reduced bakes: exact or band-limited (asset_graph.h)
    std::string rules;               // a rules file (asset_rules.h); "" = none
    std::vector<std::string> paths;  // with rules and no scene: the library's folders and files
    std::vector<std::string> job_args;  // appended to every job's command and to the regeneration (--cache DIR)
    std::size_t max_memory = 0;      // ninja: pools so the jobs running at once fit (0 = no pools)
    int cpus = 1;                    // slurm: each job's --cpus-per-task and -j
};

struct TexbuildResult : JobResult {
    std::size_t jobs = 0;
    std::string scene_built;  // the scene with the built files, written by the graph's last job
    std::vector<std::string> skipped;  // a library's files no rule matched
};
TexbuildResult run_texbuild(const TexbuildOptions& o);

}  // namespace parvo
