// parvo/batch.h — many files in one command: inputs and UDIM sets become (input, output)
// jobs, which run concurrently on the shared thread pool within a memory budget. (layer: jobs)
//
//   auto jobs = parvo::plan_files({"a.png", "c.<UDIM>.png"}, "out/", "tx");
//   // a.png → out/a.tx, c.1001.png → out/c.1001.tx, c.1002.png → out/c.1002.tx, ...
//   parvo::BatchTool t{"mkmip", options, predict, run_one};
//   parvo::BatchResult r = parvo::run_batch(jobs, t, {.max_memory = 4ull << 30});
//
// Inputs: a name, or a UDIM pattern whose file name holds one token: <UDIM> (1001 + u + 10 v),
// <UVTILE> (u1_v1: u + 1, v + 1) or %(UDIM)d; it expands to the tiles that exist, in tile
// order. A pattern with no tile is an Error naming it.
// Output template: {stem} (the input's file name without its last extension), {name} (its
// file name), {dir} (its folder, "." if none) and a UDIM token (the tile, in that token's
// spelling); an existing folder, or a name ending in '/', means FOLDER/{stem}.EXT with the
// tool's extension. One input and a plain name is the plain single-file job.
// Usage errors, before any work: a UDIM set whose output carries neither a token nor {stem} /
// {name}; a token in the output of a plain input; standard input ("-") beside other inputs
// or with a template; two inputs mapping to one output.
//
// run_batch starts files biggest predicted first while the predicted bytes of the running
// ones fit under max_memory (a file predicted over the whole budget runs alone); each file's
// kernels share the one TBB arena with the others. A file that throws is recorded as failed
// and the rest go on. With `update`, a file whose output exists, is newer than its input and
// records the same build key (build_key.h) is skipped as up to date. A tool with run_set runs
// each UDIM set as one unit: admitted by the sum of its tiles' predictions, up to date when
// every tile is, failed as a whole.
#pragma once
#include <parvo/build_key.h>
#include <parvo/error.h>
#include <parvo/job.h>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace parvo {

struct FileJob {
    std::string input, output;
    std::string set;  // the UDIM pattern the input came from ("" for a plain input)
    int udim = 0;     // its tile, 1001 + u + 10 v (0 for a plain input)
};

// The jobs for `inputs` and `output` (see above); `ext` is the tool's default extension.
std::vector<FileJob> plan_files(const std::vector<std::string>& inputs, const std::string& output, const std::string& ext);

// True when `output` is a template or folder rather than one file's name (the batch report).
bool is_output_template(const std::string& output);

// The UDIM tiles matching `pattern` that exist (tile number, file), sorted by tile; empty if
// the name holds no token.
std::vector<std::pair<int, std::string>> udim_tiles(const std::string& pattern);

enum class FileStatus { built, up_to_date, failed };
template <> struct EnumNames<FileStatus> {
    static constexpr std::string_view what = "file status";
    static constexpr std::pair<FileStatus, std::string_view> names[] = {
        {FileStatus::built, "built"}, {FileStatus::up_to_date, "up-to-date"}, {FileStatus::failed, "failed"}};
};

struct FileOutcome {
    FileJob job;
    FileStatus status = FileStatus::built;
    std::string error;             // failed: the one-line reason ("FILE: reason")
    Remedy remedy = Remedy::none;  // failed: what would help
    bool usage = false;            // failed with a UsageError
    JobResult result;              // built: the tool's report and warnings
    double seconds = 0;
    std::size_t predicted_bytes = 0;
};

struct BatchTool {
    std::string tool;     // the build key's tool name
    std::string options;  // canonical text of the options that change outputs (the key)
    // Peak bytes one file is expected to need (from its header; 0 if unknown).
    std::function<std::size_t(const FileJob&)> predict;
    // The tool's job for one file; `key` is to be recorded in the output (stamp_build_key).
    std::function<JobResult(const FileJob&, const std::string& key)> run;
    // Optional: all tiles of a UDIM set in one run (mkmip's seams), one result per tile; a
    // tile's key then covers every tile of its set (its own bytes first).
    std::function<std::vector<JobResult>(const std::vector<FileJob>& tiles, const std::vector<std::string>& keys)> run_set;
};

struct BatchOptions {
    std::size_t max_memory = 0;  // 0: default_memory_cap()
    bool update = false;
    // After each file, under a lock, in completion order (done of total so far).
    std::function<void(const FileOutcome&, std::size_t done, std::size_t total)> on_done;
};

struct BatchResult {
    std::vector<FileOutcome> files;  // in the jobs' order
    std::size_t failed = 0, up_to_date = 0;
    double seconds = 0;
    std::size_t max_memory = 0, peak_predicted = 0;  // budget; most predicted bytes running at once
    Json to_json() const;  // the batch report (docs/reports.md, "batch runs")
};

BatchResult run_batch(const std::vector<FileJob>& jobs, const BatchTool& tool, const BatchOptions& o);

}  // namespace parvo
