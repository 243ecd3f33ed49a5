// parvo_cli/cli.h — what every tool's main() shares: parse, run, report errors, exit codes.
//
//   int main(int argc, char** argv) {
//       Options o;
//       return parvo::cli::run("mkmip", "build texture pyramids", argc, argv,
//           [&](CLI::App& app) { app.add_option("input", o.in)->required(); ... },
//           [&](const parvo::cli::Common& c) { ...one library call...; return 0; });
//   }
//
// Exit status: 0 success, 1 runtime error ("tool: error: FILE: reason"), 2 usage error. An
// error's Remedy becomes a hint naming this tool's option for it (" (--max-memory)"), only
// when the tool has that option.
//
// Options several tools share are added here, so they have one spelling and one meaning:
// -q/-v (every tool), add_threads, add_max_memory, add_report, add_format, add_compression,
// add_cache (cache_options.h). Their values land in Common; run() applies --threads to the
// whole body.
#pragma once
#include <parvo/enums.h>
#include <parvo/image.h>
#include <parvo/job.h>

#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace parvo::cli {

// --colorspace: the file's own (auto) or an override.
enum class ColorChoice { auto_, linear, srgb, raw };
inline std::optional<ColorSpace> colorspace(ColorChoice c) {
    if (c == ColorChoice::auto_) return std::nullopt;
    return c == ColorChoice::linear ? ColorSpace::linear : c == ColorChoice::srgb ? ColorSpace::srgb : ColorSpace::raw;
}

struct Common {
    bool quiet = false;
    int verbose = 0;
    std::string report;                     // --report FILE.json ("" = none)
    int threads = 0;                        // -j,--threads (0: all cores)
    std::optional<std::size_t> max_memory;  // --max-memory (none: the library's default)
    std::string cache;                      // --cache DIR, absolute ("" = none; cache_options.h)
    std::uint64_t cache_max = 0;            // --cache-max SIZE in bytes (0: no limit)
    const CLI::App* app = nullptr;          // the parsed command line (set by run())
    bool progress_tty() const;              // stderr is a terminal and not --quiet
};

// -j,--threads N: worker threads, 0 (the default) for all cores.
CLI::Option* add_threads(CLI::App& app, Common& c);
// --max-memory SIZE: "Refuse <what> needing more memory than this (e.g. 4G; default: half the RAM)".
CLI::Option* add_max_memory(CLI::App& app, Common& c, const std::string& what);
// --report FILE.json: "Write a JSON report: <what>" ('-' for standard output).
CLI::Option* add_report(CLI::App& app, Common& c, const std::string& what);
// --format EXT: the file format when the output is '-'.
CLI::Option* add_format(CLI::App& app, std::string& ext, const std::string& fallback);
// --compression NAME and --compression-level N, in either order: `out` gets the writers'
// spelling, "zip:4" for `--compression zip --compression-level 4` (a level alone levels the
// format's default, zip). Unset: "" (the format's default; uncompressed to '-').
void add_compression(CLI::App& app, std::string& out);

// A job's end: its warnings on stderr (unless --quiet) and, with --report, its report file.
void finish(const Common& c, const JobResult& r);

int run(const char* tool, const char* description, int argc, char** argv,
        const std::function<void(CLI::App&, Common&)>& setup, const std::function<int(const Common&)>& body);

// Prints "tool: warning: msg" unless quiet.
void warn(const Common& c, const std::string& msg);

// A progress line on stderr when it is a terminal: "tool: what 42%". Call with 1.0 to finish.
class Progress {
public:
    Progress(const Common& c, std::string what);
    void operator()(double fraction);
    ~Progress();

private:
    bool on_;
    std::string what_;
    int last_ = -1;
};

// A validator for finite numbers in [lo, hi] (CLI::Range lets NaN through).
CLI::Validator finite_range(double lo, double hi);

// An option whose value is one of the enum's names, listed in --help from the library.
template <class E>
CLI::Option* add_enum(CLI::App& app, const std::string& name, E& value, const std::string& desc) {
    std::string choices = enum_choice_list<E>();
    auto* opt = app.add_option_function<std::string>(
        name, [&value](const std::string& s) { value = parse_enum<E>(s); },
        desc + " {" + choices + "} (default: " + std::string(to_string(value)) + ")");
    opt->check(CLI::Validator(
        [](std::string& s) -> std::string {
            for (const auto& c : enum_choices<E>())
                if (c == s) return "";
            return "'" + s + "' is not one of: " + enum_choice_list<E>();
        },
        "", ""));
    opt->type_name("NAME");
    return opt;
}

const char* tool_name();  // set by run()

}  // namespace parvo::cli

template <> struct parvo::EnumNames<parvo::cli::ColorChoice> {
    static constexpr std::string_view what = "colour space";
    static constexpr std::pair<parvo::cli::ColorChoice, std::string_view> names[] = {
        {parvo::cli::ColorChoice::auto_, "auto"},
        {parvo::cli::ColorChoice::linear, "linear"},
        {parvo::cli::ColorChoice::srgb, "srgb"},
        {parvo::cli::ColorChoice::raw, "raw"}};
};
