// --cache and --cache-max (parvo_cli/cache_options.h).
#include <parvo_cli/cache_options.h>

#include <parvo_cli/batch_options.h>

#include <parvo/build_key.h>
#include <parvo/cache.h>
#include <parvo/error.h>
#include <parvo/io.h>
#include <parvo/report.h>

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>

namespace parvo::cli {

namespace fs = std::filesystem;

namespace {

Json g_report;  // the running job's "cache" fields

bool names_file(const std::string& v) {
    std::error_code ec;
    return !v.empty() && v != "-" && fs::is_regular_file(v, ec);
}

// Values of the options that change the output which name files: the inputs the command line names.
std::vector<std::string> named_inputs(const CLI::App& app) {
    std::vector<std::string> out;
    for (const CLI::Option* opt : app.get_options())
        if (opt->count() > 0 && !changes_no_output(opt->get_name()))
            for (const std::string& v : opt->results())
                if (names_file(v)) out.push_back(v);
    return out;
}

}  // namespace

const Json& cache_report() { return g_report; }

void add_cache(CLI::App& app, Common& c) {
    auto* dir = app.add_option_function<std::string>(
           "--cache", [&c](const std::string& d) { c.cache = fs::absolute(d).lexically_normal().string(); },
           "Shared cache folder: serve the outputs from it when the same inputs and options built them before, "
           "else build and store them")
        ->type_name("DIR");
    app.add_option_function<std::string>(
           "--cache-max", [&c](const std::string& s) { c.cache_max = parse_memory_size(s); },
           "With --cache: evict least recently used entries beyond this total size (e.g. 10G; default: no limit)")
        ->type_name("SIZE")
        ->needs(dir);
}

std::string cache_key(const CLI::App& app, const CacheFiles& f) {
    std::map<std::string, std::string> known;  // each file read once: a positional input is also a declared one
    auto checksum = [&known](const std::string& path) -> const std::string& {
        auto [it, fresh] = known.try_emplace(path);
        if (fresh) it->second = file_checksum(path);
        return it->second;
    };
    std::vector<std::string> items;
    for (const CLI::Option* opt : app.get_options()) {
        const std::string name = opt->get_name();
        if (opt->count() == 0 || changes_no_output(name)) continue;
        std::string item = name;
        for (const std::string& v : opt->results()) item += "=" + (names_file(v) ? "@" + checksum(v) : v);
        items.push_back(item);
    }
    std::sort(items.begin(), items.end());
    std::string text;
    for (const std::string& i : items) text += i + "\n";
    for (const std::string& o : f.outputs) text += "output ." + file_extension(o) + "\n";
    static const std::string build = file_checksum("/proc/self/exe");  // a rebuilt tool of the same version
    text += "build=" + build + "\n";
    if (const char* ocio = std::getenv("OCIO"); ocio && names_file(ocio)) text += "$OCIO=@" + checksum(ocio) + "\n";
    BuildKey k{tool_name(), version_string(), text, {}};
    for (const std::string& in : f.inputs) k.input_checksums.push_back(checksum(in));
    return k.digest();
}

int cached(const Common& c, const CacheFiles& f, const std::function<int()>& build) {
    if (c.cache.empty() || !c.app) return build();
    const auto stdio = [](const std::string& s) { return s == "-"; };
    const auto unreadable = [](const std::string& s) { return !names_file(s); };
    // A pipe has no bytes to key or serve; a missing input gets the build's own error for that file.
    if (f.outputs.empty() || std::any_of(f.outputs.begin(), f.outputs.end(), stdio) ||
        std::any_of(f.inputs.begin(), f.inputs.end(), unreadable)) {
        g_report = {{"status", "bypassed"}, {"dir", c.cache}};
        return build();
    }
    std::vector<std::string> inputs = named_inputs(*c.app);
    inputs.insert(inputs.end(), f.inputs.begin(), f.inputs.end());
    for (const std::string& o : f.outputs) refuse_overwriting_input(inputs, o);  // as the build would, before a hit
    const std::string key = cache_key(*c.app, f);
    const BuildCache cache(c.cache, c.cache_max);
    if (cache.fetch(key, f.outputs)) {
        g_report = {{"status", "hit"}, {"key", key}, {"dir", c.cache}};
        if (c.verbose) fmt::print(stderr, "{}: cache hit {}\n", tool_name(), key);
        if (!c.report.empty()) {
            JobResult r;
            r.report["outputs"] = f.outputs;
            finish(c, r);
        }
        return 0;
    }
    g_report = {{"status", "miss"}, {"key", key}, {"dir", c.cache}};
    const int rc = build();
    if (rc != 0) return rc;
    try {
        cache.insert(key, f.outputs);
        if (c.verbose) fmt::print(stderr, "{}: cache miss {}: stored\n", tool_name(), key);
    } catch (const std::exception& e) {  // the outputs are built: a cache that cannot take them is a warning
        warn(c, std::string("cache: ") + e.what());
    }
    return rc;
}

}  // namespace parvo::cli
