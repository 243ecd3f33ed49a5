#include <parvo_cli/cli.h>

#include <parvo/error.h>
#include <parvo/report.h>

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <new>
#include <unistd.h>

namespace parvo::cli {

namespace {
const char* g_tool = "parvo";
}

const char* tool_name() { return g_tool; }

bool Common::progress_tty() const { return !quiet && ::isatty(2); }

void warn(const Common& c, const std::string& msg) {
    if (!c.quiet) fmt::print(stderr, "{}: warning: {}\n", g_tool, msg);
}

int run(const char* tool, const char* description, int argc, char** argv,
        const std::function<void(CLI::App&, Common&)>& setup, const std::function<int(const Common&)>& body) {
    g_tool = tool;
    CLI::App app(description, tool);
    Common common;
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
        fmt::print(stderr, "{}: usage error: {}\n", tool, e.what());
        return 2;
    }
    try {
        return body(common);
    } catch (const UsageError& e) {
        fmt::print(stderr, "{}: usage error: {}\n", tool, e.what());
        return 2;
    } catch (const Error& e) {
        fmt::print(stderr, "{}: error: {}\n", tool, e.what());
    } catch (const std::bad_alloc&) {
        fmt::print(stderr, "{}: error: out of memory (try --max-memory or a smaller input)\n", tool);
    } catch (const std::exception& e) {
        fmt::print(stderr, "{}: error: {}\n", tool, e.what());
    }
    return 1;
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
