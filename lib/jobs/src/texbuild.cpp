// The texneeds and texbuild jobs.
#include <parvo/texbuild.h>

#include <parvo/io.h>
#include <parvo/plot.h>
#include <parvo/scene_file.h>

#include <filesystem>

namespace parvo {

namespace fs = std::filesystem;

JobResult run_texneeds(const std::string& scene, std::string* summary) {
    const SceneNeeds n = scene_needs(load_scene_file(scene));
    if (summary) *summary = n.summary();
    return {n.to_json(), {}};
}

TexbuildResult run_texbuild(const TexbuildOptions& o) {
    const fs::path out = fs::absolute(o.output).lexically_normal();
    AssetOptions ao;
    ao.assets = o.assets ? *o.assets : (out.parent_path() / "assets").string();
    ao.bin = o.bin.empty() ? fs::read_symlink("/proc/self/exe").parent_path().string() : o.bin;
    ao.full = o.full;
    ao.bakes = o.bakes;
    const SceneFile f = load_scene_file(o.scene);
    refuse_overwriting_input({o.scene}, o.output);
    const SceneNeeds needs = scene_needs(f);
    const AssetGraph g = plan_assets(f, needs, ao);
    const std::string regen = regenerate_command(g, out.string(), std::string(to_string(o.format)), ao.assets, o.full, o.bakes);
    fs::create_directories(fs::path(g.scene_path).parent_path());
    write_text(g.scene_path, g.scene.dump(2) + "\n");
    switch (o.format) {
        case GraphFormat::ninja: write_text(out.string(), g.ninja(out.string(), regen)); break;
        case GraphFormat::make: write_text(out.string(), g.makefile(out.string(), regen)); break;
        case GraphFormat::json: write_text(out.string(), g.to_json().dump(2) + "\n"); break;
    }
    TexbuildResult r;
    r.report = needs.to_json();
    r.report["jobs"] = g.jobs.size();
    r.report["scene_built"] = g.scene_path;
    r.jobs = g.jobs.size();
    r.scene_built = g.scene_path;
    return r;
}

}  // namespace parvo
