// parvo/job.h — what every job (run_mkmip, run_mksat, ...) returns. (layer: jobs)
//
//   parvo::JobResult r = parvo::run_mksat("in.png", "in.sat.exr", o);
//   for (const parvo::Warning& w : r.warnings) if (w.kind == parvo::WarningKind::wrap) ...;
//   parvo::write_report("mksat", r, "report.json");   // {"tool", "version", ...r.report}
//
// Warnings are typed so a caller decides on their kind, never on their text; the message is
// for people. The report holds the job's fields (docs/reports.md lists them per tool).
#pragma once
#include <parvo/enums.h>
#include <parvo/report.h>

#include <string>
#include <vector>

namespace parvo {

enum class WarningKind {
    overflow,      // a sum or value beyond its storage (kept, or stored modulo)
    wrap,          // exact storage that wraps: boxes larger than stated differ from the true sums
    nonfinite,     // non-finite values were read as 0 or repaired
    quantization,  // the output's precision loses detail (facets, banding)
    skipped,       // input left out (faces without UVs, ...)
};
template <> struct EnumNames<WarningKind> {
    static constexpr std::string_view what = "warning kind";
    static constexpr std::pair<WarningKind, std::string_view> names[] = {
        {WarningKind::overflow, "overflow"},         {WarningKind::wrap, "wrap"},
        {WarningKind::nonfinite, "nonfinite"},       {WarningKind::quantization, "quantization"},
        {WarningKind::skipped, "skipped"}};
};

struct Warning {
    WarningKind kind;
    std::string message;
};

struct JobResult {
    Json report;  // the job's report fields (an object)
    std::vector<Warning> warnings;
    void warn(WarningKind k, std::string message) { warnings.push_back({k, std::move(message)}); }
};

// Copies every key of the object `from` into `into` (later keys win).
void merge_json(Json& into, const Json& from);

// A Report of `tool` with the result's fields, written atomically ("-": standard output).
void write_report(const std::string& tool, const JobResult& r, const std::string& path);

}  // namespace parvo
