// texbuild's plan and its Ninja / make / JSON forms.
#include <parvo/asset_graph.h>

#include <parvo/sample.h>

#include <fmt/format.h>

#include <filesystem>
#include <map>

namespace parvo {

namespace {

namespace fs = std::filesystem;

std::string absolute(const std::string& p) { return fs::absolute(fs::path(p)).lexically_normal().string(); }
}  // namespace

std::string AssetGraph::tool_path(const std::string& tool) const {
    const fs::path installed = fs::path(bin) / tool, built = fs::path(bin).parent_path() / tool / tool;
    std::error_code ec;
    return !fs::exists(installed, ec) && fs::exists(built, ec) ? built.string() : installed.string();
}

namespace {

void check_path(const std::string& p) {
    if (p.find_first_of(" \t\n$:#\"'\\") != std::string::npos)
        throw Error(p, "texbuild refuses paths with whitespace, quotes or any of $ : # \\ (Ninja and make split on them)");
}

}  // namespace

void refuse_odd_path(const std::string& p) { check_path(p); }

namespace {

std::string vec(const Vec3& v) { return fmt::format("{},{},{}", v.x, v.y, v.z); }

// "objects[0].material.texture" → "objects0_material_texture"
std::string file_stem(const std::string& key) {
    std::string s;
    for (char c : key)
        if (std::isalnum(static_cast<unsigned char>(c))) s += c;
        else if (c == '.' && !s.empty() && s.back() != '_') s += '_';
    return s;
}

std::vector<std::string> bake_args(const BakeSource& b, int resolution, const std::string& out) {
    const Solid& s = b.solid;
    std::vector<std::string> a = {"--pattern", std::string(to_string(b.pattern)), "--noise", std::string(to_string(s.noise)),
                                  "--seed", std::to_string(s.seed), "--frequency", fmt::format("{}", s.frequency),
                                  "--octaves", s.octaves == 0 ? "auto" : std::to_string(s.octaves),
                                  "--lacunarity", fmt::format("{}", s.lacunarity), "--gain", fmt::format("{}", s.gain),
                                  "--stripes", fmt::format("{}", s.stripes), "--amplitude", fmt::format("{}", s.amplitude),
                                  "--axis", vec(s.axis), "--ramp", b.ramp.empty() ? "none" : b.ramp,
                                  "--surface", std::string(to_string(b.surface.kind))};
    if (b.surface.kind == SurfaceKind::plane)
        a.insert(a.end(), {"--origin", vec(b.surface.origin), "--u", vec(b.surface.u_axis), "--v", vec(b.surface.v_axis)});
    else
        a.insert(a.end(), {"--center", vec(b.surface.center), "--radius", fmt::format("{}", b.surface.radius), "--height",
                           fmt::format("{}", b.surface.height)});
    if (b.surface.kind == SurfaceKind::revolution) {
        std::string radii;
        for (double r : b.surface.profile) radii += (radii.empty() ? "" : ",") + fmt::format("{}", r);
        a.insert(a.end(), {"--profile", radii});
    }
    if (b.tileable) a.push_back("--tileable");
    a.insert(a.end(), {"--resolution", std::to_string(resolution), "-o", out});
    return a;
}

std::string ninja_path(const std::string& p) {
    std::string s;
    for (char c : p) s += c == '$' ? std::string("$$") : std::string(1, c);
    return s;
}

std::string command(const AssetGraph& g, const AssetJob& j) {
    std::string c = shell_quote(g.tool_path(j.tool));
    c += " -q";
    for (const std::string& a : j.args) c.append(" ").append(shell_quote(a));
    return c;
}

}  // namespace

std::string regenerate_command(const AssetGraph& g, const std::string& self, const std::string& format,
                               const std::string& assets, bool full, BakeReduction bakes, const std::string& rules) {
    return shell_quote(g.tool_path("texbuild")) + " -q " + shell_quote(g.scene_file) + " -o " + shell_quote(self) +
           " --format " + format + " --assets " + shell_quote(absolute(assets)) + " --bin " + shell_quote(g.bin) +
           (full ? " --full" : "") + (bakes == BakeReduction::exact ? "" : " --bakes " + std::string(to_string(bakes))) +
           (rules.empty() ? "" : " --rules " + shell_quote(rules));
}

std::string shell_quote(const std::string& s) {
    if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=./,:@%") ==
                          std::string::npos)
        return s;
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

namespace {

// One texture's build: the files of its jobs and the levels mkmip keeps.
struct TextureBuild {
    std::string stem, out, input, table;  // mkmip makes `out` from `input`; mksat `table`
    int finest = 0, coarsest = -1;        // -1: down to 1×1
    int full_size = 0;                    // a reduced bake: the full bake's resolution
};

// TIFF: an OpenEXR MIP file must hold every level down to 1×1, a partial chain cannot be one.
TextureBuild levels_to_build(const TextureSource& t, const TextureNeeds& need, const AssetOptions& o,
                             const std::string& dir) {
    TextureBuild b;
    b.stem = dir + "/" + file_stem(t.key), b.out = b.stem + ".tif";
    b.input = t.file.empty() ? t.file : absolute(t.file);  // the graph runs from its own folder
    b.finest = o.full ? 0 : need.drop_finest;
    b.coarsest = o.full ? -1 : std::max(need.coarsest, b.finest);
    if (!o.full && need.finest < 0 && !need.rip) b.finest = b.coarsest = need.chain - 1;  // never read: 1×1
    return b;
}

// A baked texture: bake-noise makes mkmip's input at the finest level kept (AssetOptions::bakes).
void add_bake(AssetGraph& g, const TextureSource& t, const TextureNeeds& need, const AssetOptions& o, TextureBuild& b) {
    if (!t.bake) return;
    const int full = t.bake->resolution, f = b.finest;
    const bool exact = !o.full && o.bakes == BakeReduction::exact && f > 0;
    const bool box_level = exact && t.filter == Filter::box && full % (1 << f) == 0;
    int res = o.full || exact ? full : need.bake_resolution;
    b.input = b.stem + ".bake.exr";
    std::vector<std::string> args = bake_args(*t.bake, res, b.input);
    if (box_level) args.insert(args.end() - 2, {"--box-level", std::to_string(f)}), res = full >> f;
    g.jobs.push_back({"bake-noise", args, {}, {b.input}, t.key});
    if (exact && !box_level) return;  // the full bake, mkmip --finest F
    if (b.coarsest >= 0) b.coarsest -= b.finest;  // the bake is level `finest` already
    if (res < full) b.full_size = full;  // mkmip records which level it is
    b.finest = 0;
}

// Normals from heights: mknormal makes mkmip's input.
void add_normal(AssetGraph& g, const TextureSource& t, TextureBuild& b) {
    if (t.slot != MapSlot::normal || !t.heights) return;
    b.input = b.stem + ".normal.png";
    g.jobs.push_back({"mknormal",
                      {absolute(t.file), "-o", b.input, "--wrap", to_string(t.wrap), "--scale", fmt::format("{}", t.strength),
                       "--convention", std::string(to_string(t.convention))},
                      {absolute(t.file)},
                      {b.input},
                      t.key});
}

void add_mkmip(AssetGraph& g, const TextureSource& t, const TextureNeeds& need, const AssetOptions& o,
               const TextureBuild& b) {
    std::vector<std::string> a = {b.input, "-o", b.out, "--compression", "zip", "--wrap", to_string(t.wrap), "--filter",
                                  std::string(to_string(t.filter))};
    // TIFF keeps no parvo: metadata, so the built entry says what channel 3 holds.
    if (t.slot == MapSlot::normal) a.insert(a.end(), {"--normal-map", "--roughness", "length"});
    else if (t.raw) a.insert(a.end(), {"--colorspace", "raw"});
    if (need.rip) a.insert(a.end(), {"--layout", "rip"});
    else {
        if (b.finest > 0) a.insert(a.end(), {"--finest", std::to_string(b.finest)});
        if (b.coarsest >= 0) a.insert(a.end(), {"--coarsest", std::to_string(b.coarsest)});
        if (b.full_size > 0) a.insert(a.end(), {"--full-size", fmt::format("{},{}", b.full_size, b.full_size)});
        if (!o.full && !need.region_full && need.finest >= 0)
            a.insert(a.end(), {"--region", fmt::format("{},{},{},{}", need.region[0], need.region[1],
                                                       need.region[2], need.region[3])});
    }
    g.jobs.push_back({"mkmip", a, {b.input}, {b.out}, t.key});
}

// sat methods read level 0's summed-area table: mksat makes it (the same values the
// texture's lookups read), so texrender does not sum the texture at every load.
void add_mksat(AssetGraph& g, const SceneFile& f, const TextureSource& t, const TextureNeeds& need, TextureBuild& b) {
    if (!need.sat || t.slot == MapSlot::normal) return;
    b.table = b.stem + ".sat.exr";
    std::vector<std::string> s = {b.input, "-o", b.table, "--texture", "--order",
                                  std::to_string(sat_order(f.sample.method))};
    if (t.raw) s.insert(s.end(), {"--colorspace", "raw"});
    g.jobs.push_back({"mksat", s, {b.input}, {b.table}, t.key});
}

// The scene's entry now names the built file (same wrap and filter).
void rewrite_entry(Json& entry, const TextureSource& t, const TextureBuild& b) {
    if (t.slot == MapSlot::normal) {
        entry.erase("heights"), entry.erase("strength");
        entry["file"] = b.out, entry["roughness"] = "length", entry["wrap"] = to_string(t.wrap);
    } else {
        entry = {{"file", b.out}, {"wrap", to_string(t.wrap)}, {"filter", std::string(to_string(t.filter))}};
        if (!b.table.empty()) entry["sat"] = b.table;
    }
}

// Texture i's jobs, and its entry in the built scene.
void plan_texture(AssetGraph& g, const SceneFile& f, std::size_t i, const TextureNeeds& need, const AssetOptions& o,
                  const std::string& dir) {
    const TextureSource& t = f.textures[i];
    // The scene's entry for this texture, rewritten to name what the build makes.
    const std::size_t dot = t.key.rfind('.');
    const std::size_t lb = t.key.find('['), rb = t.key.find(']');
    Json& material = g.scene["objects"][std::stoul(t.key.substr(lb + 1, rb - lb - 1))]["material"];
    const std::string slot = t.key.substr(dot + 1);
    if (!o.full && !need.matters) {  // an unlit bump or normal map changes no pixel
        material.erase(slot);
        return;
    }
    if (t.slot == MapSlot::bump || t.slot == MapSlot::displace) {
        // Read whole and differentiated in memory (bumpmap.h): used as it is.
        check_path(t.file);
        material[slot]["file"] = absolute(t.file);
        return;
    }
    TextureBuild b = levels_to_build(t, need, o, dir);
    add_bake(g, t, need, o, b);
    check_path(b.input);
    add_normal(g, t, b);
    add_mkmip(g, t, need, o, b);
    add_mksat(g, f, t, need, b);
    rewrite_entry(material[slot], t, b);
}

}  // namespace

AssetGraph plan_assets(const SceneFile& f, const SceneNeeds& n, const AssetOptions& o) {
    AssetGraph g;
    g.scene_file = absolute(f.path);
    g.bin = absolute(o.bin);
    const std::string dir = absolute(o.assets);
    for (const std::string& p : {g.scene_file, g.bin, dir}) check_path(p);
    g.scene = f.json;
    g.scene_path = dir + "/" + fs::path(f.path).stem().string() + (o.full ? ".full" : "") + ".built.json";
    for (std::size_t i = 0; i < f.textures.size(); ++i) plan_texture(g, f, i, n.textures[i], o, dir);
    return g;
}

std::string AssetGraph::ninja(const std::string& self, const std::string& regenerate) const {
    std::string s = "# Written by texbuild from " + scene_file + "; `ninja -C " + fs::path(self).parent_path().string() + "` builds " + (scene.is_null() ? "the library" : "what the scene reads") + ".\n";
    s += "ninja_required_version = 1.5\n\n";
    s += "rule run\n  command = $cmd\n  description = $desc\n\n";
    s += "rule texbuild\n  command = " + ninja_path(regenerate) + "\n  description = texbuild " + ninja_path(scene_file) +
         "\n  generator = 1\n\n";
    // Ninja matches its manifest by the name it was given: run it in this directory (ninja -C).
    std::string watched;
    for (const std::string& w : watch) watched += " " + ninja_path(w);
    s += "build " + ninja_path(fs::path(self).filename().string()) + ": texbuild " + ninja_path(scene_file) + watched +
         " | " + ninja_path(tool_path("texbuild")) + "\n\n";
    for (const auto& [name, depth] : pools) s += fmt::format("pool {}\n  depth = {}\n\n", name, depth);
    std::string all;
    for (const AssetJob& j : jobs) {
        std::string ins, outs;
        for (const std::string& in : j.inputs) ins += fmt::format(" {}", ninja_path(in));
        for (const std::string& out : j.outputs) outs += fmt::format(" {}", ninja_path(out));
        s += fmt::format("build{}: run{} | {} {}\n  cmd = {}\n  desc = {} {}\n", outs, ins,
                         ninja_path(scene_file), ninja_path(tool_path(j.tool)), ninja_path(command(*this, j)), j.tool,
                         fs::path(j.outputs[0]).filename().string());
        if (!j.pool.empty()) s += "  pool = " + j.pool + "\n";
        all += outs;
    }
    s += "\nbuild all: phony" + all + "\ndefault all\n";
    return s;
}

std::string AssetGraph::makefile(const std::string& self, const std::string& regenerate) const {
    auto esc = [](const std::string& c) {
        std::string r;
        for (char ch : c) r += ch == '$' ? std::string("$$") : std::string(1, ch);
        return r;
    };
    std::string s = "# Written by texbuild from " + scene_file + "; `make -C " + fs::path(self).parent_path().string() + " -f " + fs::path(self).filename().string() + " -j` builds " + (scene.is_null() ? "the library" : "what the scene reads") + ".\n";
    s += ".DELETE_ON_ERROR:\n.PHONY: all\nall:";
    for (const AssetJob& j : jobs)
        for (const std::string& out : j.outputs) s += " " + out;
    std::string watched;
    for (const std::string& w : watch) watched += " " + w;
    s += "\n\n" + fs::path(self).filename().string() + ": " + scene_file + watched + " " + tool_path("texbuild") + "\n\t" + esc(regenerate) + "\n\n";
    for (const AssetJob& j : jobs) {
        for (std::size_t k = 0; k < j.outputs.size(); ++k) s += (k ? " " : "") + j.outputs[k];
        s += j.outputs.size() > 1 ? " &:" : ":";  // one recipe makes them all (GNU make 4.3)
        for (const std::string& in : j.inputs) s += " " + in;
        s += " " + scene_file + " " + tool_path(j.tool) + "\n\t" + esc(command(*this, j)) + "\n";
    }
    return s;
}

std::string AssetGraph::command_line(const AssetJob& j) const { return command(*this, j); }

std::vector<std::vector<std::size_t>> AssetGraph::waits() const {
    std::map<std::string, std::size_t> producer;
    for (std::size_t i = 0; i < jobs.size(); ++i)
        for (const std::string& out : jobs[i].outputs) producer[out] = i;
    std::vector<std::vector<std::size_t>> after(jobs.size());
    for (std::size_t i = 0; i < jobs.size(); ++i)
        for (const std::string& in : jobs[i].inputs)
            if (auto it = producer.find(in); it != producer.end()) after[i].push_back(it->second);
    return after;
}

Json AssetGraph::to_json() const {
    Json j;
    j["scene"] = scene_file;
    j["scene_built"] = scene_path;
    const std::vector<std::vector<std::size_t>> after = waits();
    Json list = Json::array();
    for (std::size_t i = 0; i < jobs.size(); ++i) {
        const AssetJob& job = jobs[i];
        Json argv = Json::array({tool_path(job.tool), "-q"});
        for (const std::string& a : job.args) argv.push_back(a);
        list.push_back({{"id", i}, {"texture", job.texture}, {"argv", argv}, {"inputs", job.inputs},
                        {"implicit", {scene_file, tool_path(job.tool)}}, {"outputs", job.outputs}, {"after", after[i]},
                        {"peak_bytes", job.peak}});
    }
    j["jobs"] = list;
    return j;
}

}  // namespace parvo
