// parvo/asset_graph.h — texbuild's plan: the tool runs that make exactly what a scene reads. (layer: scene)
//
//   parvo::SceneFile f = parvo::load_scene_file("scene.json");
//   parvo::AssetGraph g = parvo::plan_assets(f, parvo::scene_needs(f), {.assets = "out/assets"});
//   parvo::write_text("build.ninja", g.ninja("build.ninja", regenerate_command));
//   parvo::write_text(g.scene_path, g.scene.dump(2));      // the scene with the built files
//
// One job per tool run, chained through files: a texture file → mkmip (levels F..C and the uv
// region read, or RIP levels when the method reads them); a bake → bake-noise at the resolution that carries level
// F → mkmip; where the method reads a summed-area table, mksat --texture from the same input
// (the built scene's entry gets "sat", so texrender reads it instead of summing at load). Every job depends on its input files, on the scene file and on the tool's binary
// (implicit), so editing the scene or rebuilding a tool reruns exactly the jobs it affects.
// `full` plans the unreduced assets (every level, the bake at its full resolution) for
// comparisons.
// Reduced bakes (`bakes`): exact (default) bakes at the full density and keeps level F of its
// box pyramid (bake-noise --box-level F), so every texel is what the full bake's level F holds
// and the render does not change; the CPU time is the full bake's. band_limited bakes at level
// F's size with the octaves that grid carries: cheaper, but it band-limits the solid before
// its colour ramp where the full bake's level box-filters colours after it, so pixels change.
// An exact bake whose filter is not box or whose size 2^F does not divide is the full bake
// with mkmip --finest F (exact too, more bytes). Paths are absolute, so the same graph runs from any directory or host that
// mounts them at the same place.
//
// Pitfalls: Ninja and make both split on spaces; paths containing whitespace, '$', ':' or '#'
// are refused. The rewritten scene refers to the built files, which exist only after the
// build has run.
#pragma once
#include <parvo/needs.h>

#include <string>
#include <vector>

namespace parvo {

enum class BakeReduction { exact, band_limited };
template <> struct EnumNames<BakeReduction> {
    static constexpr std::string_view what = "bake reduction";
    static constexpr std::pair<BakeReduction, std::string_view> names[] = {
        {BakeReduction::exact, "exact"}, {BakeReduction::band_limited, "band-limited"}};
};

struct AssetOptions {
    std::string assets = "assets";  // directory for the built files (made absolute)
    std::string bin;                // directory of the tools ("" = texbuild's own directory)
    bool full = false;              // every level, full-size bakes (the comparison build)
    BakeReduction bakes = BakeReduction::exact;  // how reduced bakes are made (see above)
};

struct AssetJob {
    std::string tool;               // "mkmip", "bake-noise"
    std::vector<std::string> args;  // after the tool
    std::vector<std::string> inputs, outputs;
    std::string texture;            // the scene key it serves
    std::size_t peak = 0;           // predicted peak bytes (predict_asset_job; 0 = unknown)
    std::string pool{};             // its Ninja pool ("" = none; asset_schedule.h)
};

struct AssetGraph {
    std::string scene_file;         // absolute path of the source scene
    std::string bin;                // absolute tool directory
    std::vector<AssetJob> jobs;
    Json scene;                     // the scene with texture entries pointing at the outputs
    std::string scene_path;         // where texbuild writes it (inside the assets directory)
    std::vector<std::string> watch;  // more inputs of the graph itself (a library's folders)
    std::vector<std::pair<std::string, int>> pools;  // Ninja pools (name, depth); asset_schedule.h

    // bin/TOOL, or in a build tree (bin = apps/texbuild) the sibling apps/TOOL/TOOL.
    std::string tool_path(const std::string& tool) const;
    // Build files; `self` and `regenerate` let Ninja/make rerun texbuild when the scene changes.
    std::string ninja(const std::string& self, const std::string& regenerate) const;
    std::string makefile(const std::string& self, const std::string& regenerate) const;
    Json to_json() const;           // jobs with argv, inputs, outputs and the jobs they wait for
    // Job i's command line for a POSIX shell (what ninja and make run); and the jobs making its inputs.
    std::string command_line(const AssetJob& j) const;
    std::vector<std::vector<std::size_t>> waits() const;
};

AssetGraph plan_assets(const SceneFile& f, const SceneNeeds& n, const AssetOptions& o);

// Throws Error for a path Ninja or make would split (whitespace, quotes, $ : # \\).
void refuse_odd_path(const std::string& p);

// One word for a POSIX shell.
std::string shell_quote(const std::string& s);

// The texbuild command that rewrites the build file `self` (absolute) in `format` with the same
// assets directory, tools and reduction: what ninja() and makefile() take as `regenerate`.
std::string regenerate_command(const AssetGraph& g, const std::string& self, const std::string& format,
                               const std::string& assets, bool full, BakeReduction bakes = BakeReduction::exact,
                               const std::string& rules = "");

}  // namespace parvo
