#include <parvo_cli/batch_options.h>
#include <parvo_cli/cache_options.h>
#include <parvo_cli/cli.h>

#include <parvo/error.h>
#include <parvo/report.h>

#include <parvo/io.h>

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <new>
#include <unistd.h>

namespace parvo::cli {

namespace {
const char* g_tool = "parvo";

// What each Remedy is called on the command line; `option` (when set) must be one of the tool's.
struct Hint {
    Remedy remedy;
    const char* option;
    const char* text;
};
constexpr Hint kHints[] = {
    {Remedy::memory_cap, "--max-memory", " (--max-memory)"},
    {Remedy::repair_nonfinite, "--fixnan", " (--fixnan black|box3)"},
    {Remedy::float64_table, "--mode", " (--mode float64)"},
    {Remedy::texture_table, nullptr, " (make it with mksat --texture)"},
    {Remedy::table_colorspace, nullptr, " (mksat --colorspace)"},
    {Remedy::table_order2, nullptr, " (mksat --texture --order 2)"},
    {Remedy::partial_chain, "--coarsest", " (--coarsest)"},
};

std::string hint(const CLI::App& app, Remedy r) {
    for (const Hint& h : kHints)
        if (h.remedy == r) return !h.option || app.get_option_no_throw(h.option) ? h.text : "";
    return "";
}

int usage_error(const CLI::App& app, const char* tool, const UsageError& e) {
    fmt::print(stderr, "{}: usage error: {}{}\n", tool, e.what(), hint(app, e.remedy()));
    return 2;
}

// The body, with --threads applied for its whole run.
int run_body(const Common& c, const std::function<int(const Common&)>& body) {
    std::unique_ptr<tbb::global_control> limit;
    if (c.threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, c.threads);
    return body(c);
}
}  // namespace

const char* tool_name() { return g_tool; }

std::string remedy_hint(const CLI::App& app, Remedy r) { return hint(app, r); }

bool Common::progress_tty() const { return !quiet && ::isatty(2); }

void warn(const Common& c, const std::string& msg) {
    if (!c.quiet) fmt::print(stderr, "{}: warning: {}\n", g_tool, msg);
}

int run(const char* tool, const char* description, int argc, char** argv,
        const std::function<void(CLI::App&, Common&)>& setup, const std::function<int(const Common&)>& body) {
    g_tool = tool;
    CLI::App app(description, tool);
    Common common;
    common.app = &app;
    app.set_version_flag("--version", std::string(tool) + " (parvo) " + version_string());
    app.add_flag("-q,--quiet", common.quiet, "No progress and no warnings on stderr");
    app.add_flag("-v,--verbose", common.verbose, "More detail on stderr (repeat for more)");
    try {
        setup(app, common);
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        fmt::print(stderr, "{}: usage error: {}\nRun '{} --help' for the options.\n", tool, e.what(), tool);
        return 2;
    } catch (const UsageError& e) {
        return usage_error(app, tool, e);
    }
    try {
        return run_body(common, body);
    } catch (const UsageError& e) {
        return usage_error(app, tool, e);
    } catch (const Error& e) {
        fmt::print(stderr, "{}: error: {}{}\n", tool, e.what(), hint(app, e.remedy()));
    } catch (const std::bad_alloc&) {
        fmt::print(stderr, "{}: error: out of memory (try{} a smaller input)\n", tool,
                   app.get_option_no_throw("--max-memory") ? " --max-memory or" : "");
    } catch (const std::exception& e) {
        fmt::print(stderr, "{}: error: {}\n", tool, e.what());
    }
    return 1;
}

CLI::Option* add_threads(CLI::App& app, Common& c) {
    return app.add_option("-j,--threads", c.threads, "Worker threads (default: 0, all cores)")->check(CLI::Range(0, 4096));
}

CLI::Option* add_max_memory(CLI::App& app, Common& c, const std::string& what) {
    auto* opt = app.add_option_function<std::string>(
        "--max-memory", [&c](const std::string& s) { c.max_memory = parse_memory_size(s); },
        "Refuse " + what + " needing more memory than this (e.g. 4G; default: half the RAM)");
    opt->type_name("SIZE");
    return opt;
}

CLI::Option* add_report(CLI::App& app, Common& c, const std::string& what) {
    return app.add_option("--report", c.report, "Write a JSON report ('-' for standard output): " + what);
}

CLI::Option* add_format(CLI::App& app, std::string& ext, const std::string& fallback) {
    return app.add_option("--format", ext, "File format (extension) when the output is '-' (default: " + fallback + ")")
        ->type_name("EXT");
}

void add_compression(CLI::App& app, std::string& out) {
    struct Choice {
        std::string name;
        int level = 0;
    };
    auto ch = std::make_shared<Choice>();
    auto combine = [ch, &out] {
        if (ch->level == 0) return void(out = ch->name);
        if (ch->name.find(':') != std::string::npos)
            throw CLI::ValidationError("--compression-level", "the level is already in --compression " + ch->name);
        if (ch->name == "none" || ch->name == "lzw" || ch->name == "piz" || ch->name == "rle")
            throw CLI::ValidationError("--compression-level", ch->name + " has no compression level");
        out = (ch->name.empty() ? "zip" : ch->name) + ":" + std::to_string(ch->level);
    };
    app.add_option_function<std::string>(
           "--compression", [ch, combine](const std::string& v) { ch->name = v, combine(); },
           "Compression (EXR: zip, zips, piz, dwaa, none, ...; TIFF: zip, lzw, none; PNG: zip, none; "
           "default: zip, none to '-')")
        ->type_name("NAME");
    app.add_option_function<int>(
           "--compression-level", [ch, combine](int v) { ch->level = v, combine(); },
           "Compression level where the codec has one (zip: 1 fastest ... 9 smallest; default: TIFF 1, EXR 4 (1 plain), "
           "PNG run-length)")
        ->type_name("N")
        ->check(CLI::Range(1, 100));
}

void finish(const Common& c, const JobResult& r) {
    for (const Warning& w : r.warnings) warn(c, w.message);
    if (c.report.empty()) return;
    if (cache_report().is_null()) return write_report(g_tool, r, c.report);
    JobResult with = r;
    with.report["cache"] = cache_report();
    write_report(g_tool, with, c.report);
}

Progress::Progress(const Common& c, std::string what) : on_(c.progress_tty()), what_(std::move(what)) {}

void Progress::operator()(double f) {
    if (!on_) return;
    const int pct = int(std::lround(std::clamp(f, 0.0, 1.0) * 100));
    if (pct == last_) return;
    last_ = pct;
    fmt::print(stderr, "\r{}: {} {:3d}%", g_tool, what_, pct);
    if (pct == 100) fmt::print(stderr, "\n");
    std::fflush(stderr);
}

Progress::~Progress() {
    if (on_ && last_ >= 0 && last_ < 100) fmt::print(stderr, "\n");
}

CLI::Validator finite_range(double lo, double hi) {
    return CLI::Validator(
        [lo, hi](std::string& s) -> std::string {
            double v = 0;
            std::size_t pos = 0;
            try {
                v = std::stod(s, &pos);
            } catch (...) {
                return "'" + printable(s) + "' is not a number";
            }
            if (pos != s.size()) return "'" + printable(s) + "' is not a number";
            if (!std::isfinite(v)) return "'" + printable(s) + "' is not finite";
            if (v < lo || v > hi) return fmt::format("{} is outside [{}, {}]", printable(s), lo, hi);
            return "";
        },
        fmt::format("in [{}, {}]", lo, hi), "finite_range");
}

}  // namespace parvo::cli
