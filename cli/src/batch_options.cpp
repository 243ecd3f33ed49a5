// Many inputs, output templates and -u for the tools that read images (parvo_cli/batch_options.h).
#include <parvo_cli/batch_options.h>
#include <parvo_cli/cache_options.h>

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>

#include <unistd.h>

namespace parvo::cli {

namespace fs = std::filesystem;

void add_file_options(CLI::App& app, Files& f, const std::string& input_desc, const std::string& output_desc) {
    f.app = &app;
    app.add_option("input", f.inputs,
                   input_desc + "; several, or UDIM sets (NAME.<UDIM>.png, <UVTILE>, %(UDIM)d), each to its own output")
        ->required();
    app.add_option("-o,--output", f.output,
                   output_desc + "; for many inputs a folder or a template with {stem}, {name}, {dir} or the UDIM "
                                 "token")
        ->required();
    app.add_flag("-u,--update", f.update,
                 "Skip inputs whose output is newer and records the same options, version and input checksum");
}

bool changes_no_output(const std::string& option) {
    static const std::set<std::string> names = {"--output",  "--threads", "--quiet",   "--verbose", "--report",
                                                "--max-memory", "--update", "--compare", "--help",    "--version",
                                                "--cache",   "--cache-max", "--streaming",
                                                // parvo-maketx's spellings (maketx's command line)
                                                "-o", "-u", "-v", "--runstats"};
    return names.count(option) > 0;
}

std::string key_options(const CLI::App& app) {
    std::vector<std::string> items;
    for (const CLI::Option* opt : app.get_options()) {
        const std::string name = opt->get_name();
        if (!opt->nonpositional() || opt->count() == 0 || changes_no_output(name)) continue;
        std::string item = name;
        for (const std::string& v : opt->results()) item += "=" + v;
        items.push_back(item);
    }
    std::sort(items.begin(), items.end());
    std::string s;
    for (const std::string& i : items) s += i + "\n";
    return s;
}

namespace {

// The batch report and its warnings (each naming its file).
JobResult batch_result(const BatchResult& b) {
    JobResult r;
    r.report = b.to_json();
    for (const FileOutcome& f : b.files)
        for (const Warning& w : f.result.warnings)
            r.warn(w.kind, w.message.rfind(f.job.input, 0) == 0 ? w.message : f.job.input + ": " + w.message);
    return r;
}

// stderr as it is before any file is read: while a codec runs, the library points fd 2 at a
// scratch file (io.cpp), and in a batch other files are being read while one reports.
std::unique_ptr<FILE, int (*)(FILE*)> console() {
    const int fd = ::dup(2);
    FILE* f = fd >= 0 ? ::fdopen(fd, "w") : nullptr;
    if (!f && fd >= 0) ::close(fd);
    if (f) std::setvbuf(f, nullptr, _IONBF, 0);
    return {f, [](FILE* p) { return p ? std::fclose(p) : 0; }};
}

// Several files (or -u): every one through run_batch.
int run_many(const Common& c, const Files& f, const std::vector<FileJob>& jobs,
             const std::function<BatchTool(const std::vector<FileJob>& jobs, const std::string& key)>& tool) {
    const BatchTool t = tool(jobs, key_options(*f.app));
    const auto con = console();
    FILE* err = con ? con.get() : stderr;
    const bool tty = c.progress_tty();
    BatchOptions bo;
    bo.max_memory = c.max_memory.value_or(0);
    bo.update = f.update;
    bo.on_done = [&](const FileOutcome& o, std::size_t done, std::size_t total) {
        if (tty) std::fputs("\r\033[K", err);
        if (o.status == FileStatus::failed)
            fmt::print(err, "{}: error: {}{}\n", tool_name(), o.error, remedy_hint(*f.app, o.remedy));
        else if (c.verbose && o.status == FileStatus::up_to_date)
            fmt::print(err, "{}: {}: up to date\n", tool_name(), o.job.output);
        if (tty && done < total) fmt::print(err, "{}: {} of {} files\r", tool_name(), done, total);
    };
    const BatchResult b = run_batch(jobs, t, bo);
    finish(c, batch_result(b));
    if (c.verbose)
        fmt::print(stderr, "{}: {} files: {} built, {} up to date, {} failed in {:.3f} s\n", tool_name(), b.files.size(),
                   b.files.size() - b.failed - b.up_to_date, b.up_to_date, b.failed, b.seconds);
    if (b.failed == 0) return 0;
    fmt::print(stderr, "{}: error: {} of {} failed\n", tool_name(), b.failed, b.files.size());
    return 1;
}

}  // namespace

int run_files(const Common& c, const Files& f, const std::string& ext,
              const std::function<int(const std::string& in, const std::string& out)>& single,
              const std::function<BatchTool(const std::vector<FileJob>& jobs, const std::string& key)>& tool) {
    const std::vector<FileJob> jobs = plan_files(f.inputs, f.output, ext);
    CacheFiles files;  // with --cache, all the command's outputs are one entry
    for (const FileJob& j : jobs) files.inputs.push_back(j.input), files.outputs.push_back(j.output);
    for (const FileJob& j : jobs)  // mkmip --layout levels: one file per level, not known before the build
        if (j.output.find('%') != std::string::npos) files.outputs.clear();
    if (jobs.size() == 1 && !f.update && !is_output_template(f.output))
        return cached(c, files, [&] { return single(jobs[0].input, jobs[0].output); });
    for (const FileJob& j : jobs)  // a template's folders are made, as a folder output's is
        if (const fs::path dir = fs::path(j.output).parent_path(); !dir.empty()) fs::create_directories(dir);
    return cached(c, files, [&] { return run_many(c, f, jobs, tool); });
}

}  // namespace parvo::cli
