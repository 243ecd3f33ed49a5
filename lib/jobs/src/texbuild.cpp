// The texneeds and texbuild jobs.
#include <parvo/texbuild.h>

#include <parvo/asset_rules.h>
#include <parvo/asset_schedule.h>
#include <parvo/io.h>
#include <parvo/job_memory.h>
#include <parvo/plot.h>
#include <parvo/scene_file.h>

#include <fmt/format.h>

#include <filesystem>

namespace parvo {

namespace fs = std::filesystem;

JobResult run_texneeds(const std::string& scene, std::string* summary) {
    const SceneNeeds n = scene_needs(load_scene_file(scene));
    if (summary) *summary = n.summary();
    return {n.to_json(), {}};
}

namespace {

// Every job, and the command that rewrites the graph, get the options the caller passes through.
std::string pass_through(AssetGraph& g, const std::vector<std::string>& args) {
    std::string words;
    for (AssetJob& j : g.jobs) j.args.insert(j.args.end(), args.begin(), args.end());
    for (const std::string& a : args) words += " " + shell_quote(a);
    return words;
}

// Predicted peaks and, for Ninja with a budget, the pools; the regenerate command keeps the budget.
void schedule(AssetGraph& g, const TexbuildOptions& o, std::string& regen, JobResult& r) {
    for (const std::string& m : predict_job_memory(g, o.format == GraphFormat::slurm ? o.cpus : 0))
        r.warn(WarningKind::skipped, m + ": its job's memory is not predicted");
    if (o.max_memory == 0) return;
    for (std::size_t i : assign_pools(g, o.max_memory))
        r.warn(WarningKind::skipped, fmt::format("{}: predicted {} MiB, over the whole memory budget; it runs alone in its pool",
                                                 g.jobs[i].outputs.at(0), g.jobs[i].peak >> 20));
    regen += budget_words(o.max_memory);
}

void write_graph(const AssetGraph& g, const TexbuildOptions& o, const std::string& out, const std::string& regen) {
    switch (o.format) {
        case GraphFormat::ninja: write_text(out, g.ninja(out, regen)); break;
        case GraphFormat::make: write_text(out, g.makefile(out, regen)); break;
        case GraphFormat::json: write_text(out, g.to_json().dump(2) + "\n"); break;
        case GraphFormat::slurm: {
            const fs::path p(out);
            SlurmOptions so;
            so.logs = (p.parent_path() / (p.stem().string() + ".logs")).string();
            so.cpus = o.cpus;
            write_text(out, slurm_script(g, so));
            fs::permissions(out, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                            fs::perm_options::add);
            break;
        }
    }
}

TexbuildResult run_library(const TexbuildOptions& o, const fs::path& out) {
    AssetOptions ao;
    ao.assets = fs::absolute(o.assets ? *o.assets : (out.parent_path() / "assets").string()).lexically_normal().string();
    ao.bin = o.bin.empty() ? fs::read_symlink("/proc/self/exe").parent_path().string() : o.bin;
    std::vector<std::string> inputs = o.paths;
    inputs.push_back(o.rules);
    refuse_overwriting_input(inputs, o.output);
    LibraryPlan p = plan_library(load_rules(o.rules), o.rules, o.paths, ao);
    fs::create_directories(out.parent_path());
    for (const AssetJob& j : p.graph.jobs)  // make does not create them (ninja does)
        for (const std::string& f : j.outputs) fs::create_directories(fs::path(f).parent_path());
    TexbuildResult r;
    std::string regen = library_regenerate_command(p.graph, out.string(), std::string(to_string(o.format)), ao.assets, o.paths) +
                        pass_through(p.graph, o.job_args);
    schedule(p.graph, o, regen, r);
    write_graph(p.graph, o, out.string(), regen);
    Json jobs = Json::array();
    for (const AssetJob& j : p.graph.jobs) jobs.push_back({{"tool", j.tool}, {"inputs", j.inputs}, {"outputs", j.outputs}});
    r.report = {{"rules", p.graph.scene_file}, {"jobs", p.graph.jobs.size()}, {"library", jobs}, {"skipped", p.skipped}};
    r.jobs = p.graph.jobs.size();
    r.skipped = p.skipped;
    for (const std::string& s : p.skipped) r.warn(WarningKind::skipped, s + ": no rule matches it");
    return r;
}

}  // namespace

TexbuildResult run_texbuild(const TexbuildOptions& o) {
    const fs::path out = fs::absolute(o.output).lexically_normal();
    if (!o.rules.empty() && o.scene.empty()) return run_library(o, out);
    AssetOptions ao;
    ao.assets = o.assets ? *o.assets : (out.parent_path() / "assets").string();
    ao.bin = o.bin.empty() ? fs::read_symlink("/proc/self/exe").parent_path().string() : o.bin;
    ao.full = o.full;
    ao.bakes = o.bakes;
    const SceneFile f = load_scene_file(o.scene);
    refuse_overwriting_input({o.scene}, o.output);
    const SceneNeeds needs = scene_needs(f);
    AssetGraph g = plan_assets(f, needs, ao);
    if (!o.rules.empty()) {
        apply_rules(g, load_rules(o.rules));
        g.watch.push_back(fs::absolute(o.rules).lexically_normal().string());  // edited rules regenerate the graph
    }
    std::string regen = regenerate_command(g, out.string(), std::string(to_string(o.format)), ao.assets, o.full,
                                           o.bakes, g.watch.empty() ? "" : g.watch[0]) +
                        pass_through(g, o.job_args);
    fs::create_directories(fs::path(g.scene_path).parent_path());
    write_text(g.scene_path, g.scene.dump(2) + "\n");
    TexbuildResult r;
    schedule(g, o, regen, r);
    write_graph(g, o, out.string(), regen);
    r.report = needs.to_json();
    r.report["jobs"] = g.jobs.size();
    r.report["scene_built"] = g.scene_path;
    r.jobs = g.jobs.size();
    r.scene_built = g.scene_path;
    return r;
}

}  // namespace parvo
