// Rules for asset libraries and texbuild's plan for folders of textures (parvo/asset_rules.h).
#include <parvo/asset_rules.h>

#include <parvo/error.h>

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fnmatch.h>
#include <fstream>
#include <map>
#include <set>

namespace parvo {

namespace fs = std::filesystem;

namespace {

const std::map<std::string, std::string> kToolExt = {{"mkmip", "tx"}, {"mknormal", "exr"}, {"mksat", "sat.exr"}};

std::string abs_path(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
    return s;
}

AssetRule parse_rule(const Json& r, const std::string& where) {
    if (!r.is_object()) throw Error(where, "is not an object");
    for (const auto& [k, v] : r.items())
        if (k != "match" && k != "tool" && k != "options" && k != "output") throw Error(where, "unknown key '" + k + "'");
    AssetRule rule;
    const Json& m = r.value("match", Json());
    if (m.is_string()) rule.match = {m.get<std::string>()};
    else if (m.is_array() && !m.empty() && std::all_of(m.begin(), m.end(), [](const Json& x) { return x.is_string(); }))
        rule.match = m.get<std::vector<std::string>>();
    else throw Error(where, "\"match\" must be a glob or a list of globs");
    rule.tool = r.value("tool", "");
    if (!kToolExt.count(rule.tool)) throw Error(where, "\"tool\" must be mkmip, mknormal or mksat");
    const Json& o = r.value("options", Json::array());
    if (!o.is_array() || !std::all_of(o.begin(), o.end(), [](const Json& x) { return x.is_string(); }))
        throw Error(where, "\"options\" must be a list of words");
    rule.options = o.get<std::vector<std::string>>();
    rule.output = r.value("output", "");
    if (!rule.output.empty() && rule.output.find("{stem}") == std::string::npos &&
        rule.output.find("{name}") == std::string::npos)
        throw Error(where, "\"output\" must hold {stem} or {name}");
    return rule;
}

// A UDIM tile's name "NAME.1001.EXT" / "NAME_1001.EXT" as its pattern and tile; {"", 0} if none.
std::pair<std::string, int> udim_of(const std::string& name) {
    const std::size_t dot = name.rfind('.');
    if (dot == std::string::npos || dot < 5) return {"", 0};
    const std::string digits = name.substr(dot - 4, 4);
    const char sep = name[dot - 5];
    if ((sep != '.' && sep != '_') || !std::all_of(digits.begin(), digits.end(), ::isdigit)) return {"", 0};
    const int tile = std::stoi(digits);
    if (tile < 1001 || tile > 1999) return {"", 0};
    return {name.substr(0, dot - 4) + "<UDIM>" + name.substr(dot), tile};
}

struct Entry {
    std::string dir, base, name;                     // folder, folder searched from, file or pattern name
    std::vector<std::pair<int, std::string>> tiles;  // a set's tiles (tile, file); empty for a file
};

// Every file under `paths`, UDIM tiles grouped into sets, in name order.
std::vector<Entry> find_entries(const std::vector<std::string>& paths) {
    std::vector<Entry> entries;
    std::map<std::pair<std::string, std::string>, std::size_t> sets;  // (dir, pattern) -> entry
    auto add = [&](const fs::path& file, const fs::path& base) {
        const std::string dir = abs_path(file.parent_path()), name = file.filename().string();
        const auto [pattern, tile] = udim_of(name);
        if (tile == 0) return entries.push_back({dir, abs_path(base), name, {}});
        auto [it, fresh] = sets.emplace(std::pair{dir, pattern}, entries.size());
        if (fresh) entries.push_back({dir, abs_path(base), pattern, {}});
        entries[it->second].tiles.emplace_back(tile, abs_path(file));
    };
    for (const std::string& p : paths) {
        std::error_code ec;
        if (fs::is_directory(p, ec)) {
            std::vector<fs::path> files;
            for (auto it = fs::recursive_directory_iterator(p, ec); !ec && it != fs::recursive_directory_iterator();
                 it.increment(ec)) {
                const std::string n = it->path().filename().string();
                if (!n.empty() && n[0] == '.') {
                    if (it->is_directory()) it.disable_recursion_pending();
                    continue;
                }
                if (it->is_regular_file()) files.push_back(it->path());
            }
            if (ec) throw Error(p, ec.message());
            std::sort(files.begin(), files.end());
            for (const fs::path& f : files) add(f, p);
        } else if (fs::is_regular_file(p, ec)) {
            add(p, fs::path(p).parent_path());
        } else {
            throw Error(p, "no such file or folder");
        }
    }
    for (Entry& e : entries) std::sort(e.tiles.begin(), e.tiles.end());
    return entries;
}

// The job of one file or set under its rule; its outputs in the assets folder.
AssetJob rule_job(const AssetRule& r, const Entry& e, const std::string& assets) {
    const fs::path name(e.name);
    std::string t = r.output.empty() ? "{stem}." + kToolExt.at(r.tool) : r.output;
    t = replace_all(replace_all(t, "{stem}", name.stem().string()), "{name}", e.name);
    const fs::path rel = fs::path(e.dir).lexically_relative(e.base);
    const std::string out = abs_path(fs::path(assets) / rel / t), in = (fs::path(e.dir) / e.name).string();
    AssetJob j{r.tool, {in, "-o", out}, {}, {}, e.name};
    j.args.insert(j.args.end(), r.options.begin(), r.options.end());
    if (e.tiles.empty()) {
        j.inputs = {in}, j.outputs = {out};
        return j;
    }
    if (out.find("<UDIM>") == std::string::npos)
        throw Error(in, "a UDIM set's output must hold {stem} or <UDIM>, not '" + t + "'");
    for (const auto& [tile, file] : e.tiles) {
        j.inputs.push_back(file);
        j.outputs.push_back(replace_all(out, "<UDIM>", std::to_string(tile)));
    }
    return j;
}

}  // namespace

std::vector<AssetRule> parse_rules(const Json& j, const std::string& path) {
    if (!j.is_object() || !j.contains("rules") || !j["rules"].is_array())
        throw Error(path, "a rules file is {\"rules\": [...]}");
    std::vector<AssetRule> rules;
    for (std::size_t i = 0; i < j["rules"].size(); ++i)
        rules.push_back(parse_rule(j["rules"][i], fmt::format("{}: rule {}", path, i + 1)));
    if (rules.empty()) throw Error(path, "no rules");
    return rules;
}

std::vector<AssetRule> load_rules(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error(path, "cannot open the rules file");
    Json j;
    try {
        j = Json::parse(in);
    } catch (const Json::exception& e) {
        throw Error(path, std::string("not JSON: ") + e.what());
    }
    return parse_rules(j, path);
}

const AssetRule* match_rule(const std::vector<AssetRule>& rules, const std::string& name) {
    for (const AssetRule& r : rules)
        for (const std::string& g : r.match)
            if (::fnmatch(g.c_str(), name.c_str(), 0) == 0) return &r;
    return nullptr;
}

LibraryPlan plan_library(const std::vector<AssetRule>& rules, const std::string& rules_path,
                         const std::vector<std::string>& paths, const AssetOptions& o) {
    LibraryPlan p;
    AssetGraph& g = p.graph;
    g.scene_file = abs_path(rules_path);
    g.bin = o.bin.empty() ? "" : abs_path(o.bin);
    const std::string assets = abs_path(o.assets);
    std::error_code ec;
    for (const std::string& path : paths)
        if (fs::is_directory(path, ec)) g.watch.push_back(abs_path(path));
    std::map<std::string, std::string> made;  // output -> input
    for (const Entry& e : find_entries(paths)) {
        const AssetRule* r = match_rule(rules, e.name);
        if (!r) {
            p.skipped.push_back((fs::path(e.dir) / e.name).string());
            continue;
        }
        AssetJob j = rule_job(*r, e, assets);
        for (const std::string& f : j.inputs) refuse_odd_path(f);
        for (const std::string& out : j.outputs) {
            refuse_odd_path(out);
            const auto [it, fresh] = made.emplace(out, j.args[0]);
            if (!fresh) throw Error(out, "made from both " + it->second + " and " + j.args[0]);
        }
        g.jobs.push_back(std::move(j));
    }
    return p;
}

std::string library_regenerate_command(const AssetGraph& g, const std::string& self, const std::string& format,
                                       const std::string& assets, const std::vector<std::string>& paths) {
    std::string words;
    for (const std::string& p : paths) words += " " + shell_quote(abs_path(p));
    return shell_quote(g.tool_path("texbuild")) + " -q --rules " + shell_quote(g.scene_file) + words + " -o " +
           shell_quote(self) + " --format " + format + " --assets " + shell_quote(abs_path(assets)) + " --bin " +
           shell_quote(g.bin);
}

void apply_rules(AssetGraph& g, const std::vector<AssetRule>& rules) {
    for (AssetJob& j : g.jobs) {
        if (j.inputs.empty()) continue;  // bakes read no file
        const AssetRule* r = match_rule(rules, fs::path(j.inputs[0]).filename().string());
        if (!r || r->tool != j.tool) continue;
        std::set<std::string> given;
        for (const std::string& a : j.args)
            if (a.rfind("-", 0) == 0) given.insert(a);
        for (std::size_t i = 0; i < r->options.size(); ++i) {
            const std::string& w = r->options[i];
            const bool takes_value = i + 1 < r->options.size() && r->options[i + 1].rfind("-", 0) != 0;
            if (w.rfind("-", 0) == 0 && given.count(w)) {
                i += takes_value;  // the plan's own setting stays
                continue;
            }
            j.args.push_back(w);
        }
    }
}

}  // namespace parvo
