// parvo/asset_rules.h — rules for an asset library: which tool, with which options, makes each
// file's built form; texbuild's graph for folders of textures. (layer: scene)
//
//   auto rules = parvo::load_rules("data/rules.json");
//   parvo::LibraryPlan p = parvo::plan_library(rules, {"textures/"}, {.assets = "out/assets"});
//   parvo::write_text("build.ninja", p.graph.ninja("build.ninja", regenerate));
//   for (auto& f : p.skipped) ...;   // files no rule matches
//
// A rules file is {"rules": [{"match": GLOBS, "tool": TOOL, "options": [...], "output": T}]}:
// `match` one glob or a list (fnmatch on the file name: "*_albedo.*"); `tool` one of mkmip,
// mknormal, mksat; `options` the tool's own, as words; `output` a name template ({stem},
// {name}; default "{stem}.EXT", EXT tx for mkmip, exr for mknormal, sat.exr for mksat) inside
// the assets folder, keeping the file's folder below the folder it was found in.
// The first rule that matches wins. A UDIM set (files NAME.1001.EXT, NAME.1002.EXT, ...,
// or NAME_1001.EXT) is matched as its pattern, "NAME.<UDIM>.EXT", and built by one job of
// all its tiles (so they share their level count). Folders are searched recursively (hidden
// files and folders left out), in name order; files no rule matches are `skipped`.
// Scene builds use the same rules through apply_rules: a texture whose file a rule of the
// same tool matches gets the rule's options the plan does not set itself.
// Errors: Error naming the rules file and the rule ("rules.json: rule 2: ..."), or a path.
#pragma once
#include <parvo/asset_graph.h>

#include <string>
#include <vector>

namespace parvo {

struct AssetRule {
    std::vector<std::string> match;    // globs on the file name
    std::string tool;                  // mkmip, mknormal, mksat
    std::vector<std::string> options;  // the tool's options, as words
    std::string output;                // name template; "" = "{stem}.EXT"
};

std::vector<AssetRule> load_rules(const std::string& path);
std::vector<AssetRule> parse_rules(const Json& j, const std::string& path);

// The first rule matching the file name `name` (a file or a UDIM pattern), or nullptr.
const AssetRule* match_rule(const std::vector<AssetRule>& rules, const std::string& name);

struct LibraryPlan {
    AssetGraph graph;                  // scene_file = the rules file; no scene to write
    std::vector<std::string> skipped;  // files no rule matches
};

// `paths`: folders (searched) and files. The graph rewrites itself when the rules file or a
// folder changes (ninja and make see a folder's time change when files come or go).
LibraryPlan plan_library(const std::vector<AssetRule>& rules, const std::string& rules_path,
                         const std::vector<std::string>& paths, const AssetOptions& o);

// The texbuild command that rewrites the library graph `self` (regenerate_command's twin).
std::string library_regenerate_command(const AssetGraph& g, const std::string& self, const std::string& format,
                                       const std::string& assets, const std::vector<std::string>& paths);

// Scene builds: adds each matching rule's options to the jobs of its tool.
void apply_rules(AssetGraph& g, const std::vector<AssetRule>& rules);

}  // namespace parvo
