// parvo_cli/batch_options.h — many inputs, output templates and -u, shared by mkmip, mknormal, mksat.
//
//   parvo::cli::Files files;
//   setup:  parvo::cli::add_file_options(app, files, "Input image", "Output ...");
//   body:   return parvo::cli::run_files(c, files, "exr",
//               [&](const std::string& in, const std::string& out) { ...today's one-file run...; return 0; },
//               [&](const std::vector<parvo::FileJob>& jobs, const std::string& key) { return parvo::mkmip_batch(o, key, jobs); });
//
// One input with a plain output name and no -u runs `single` exactly as before (its report,
// its progress, its errors). Anything else (several inputs, a UDIM set, a template or folder,
// -u) runs every file through parvo::run_batch: one error line per failed file as it fails,
// a progress line on a terminal, "N of M failed" and exit 1 if any failed, the batch report.
// The build key's option text is every option given but those that change no output bit
// (changes_no_output, and the files), sorted by name.
#pragma once
#include <parvo/batch.h>
#include <parvo_cli/cli.h>

#include <functional>
#include <string>
#include <vector>

namespace parvo::cli {

struct Files {
    std::vector<std::string> inputs;
    std::string output;
    bool update = false;
    const CLI::App* app = nullptr;  // for the build key's option text and remedy hints
};

void add_file_options(CLI::App& app, Files& f, const std::string& input_desc, const std::string& output_desc);

// True for the options that change no output bit (-o, -j, -q, -v, --report, --max-memory, -u,
// --compare, --cache, --cache-max): left out of build keys and cache keys.
bool changes_no_output(const std::string& option);

// The options that change outputs, canonical: "--filter=lanczos3\n--wrap=periodic\n...".
std::string key_options(const CLI::App& app);

// What cli::run appends to an error with this remedy (" (--max-memory)"), or "".
std::string remedy_hint(const CLI::App& app, Remedy r);

int run_files(const Common& c, const Files& f, const std::string& ext,
              const std::function<int(const std::string& in, const std::string& out)>& single,
              const std::function<BatchTool(const std::vector<FileJob>& jobs, const std::string& key)>& tool);

}  // namespace parvo::cli
