// parvo/report.h — the JSON report every tool writes with --report (layer: jobs).
//
//   parvo::Report r("mkmip");  parvo::merge(r.json(), job_result.report);  r.write("report.json");
//
// A report is a JSON object with "tool", "version" and what the job adds; the fields of each
// tool are listed in docs/reports.md (and kept true by tests/cli/report_fields.sh). Error
// metrics come from parvo/metrics.h and become JSON through to_json (parvo/json.h).
#pragma once
#include <parvo/json.h>
#include <parvo/metrics.h>
#include <parvo/stopwatch.h>

#include <string>

namespace parvo {

// Peak resident memory of this process so far, in MiB (from /proc/self/status VmHWM).
double peak_memory_mib();

class Report {
public:
    explicit Report(const std::string& tool);
    Json& json() { return j_; }
    void write(const std::string& path) const;  // atomic; "-" = standard output

private:
    Json j_;
};

const char* version_string();  // "0.1.0"

}  // namespace parvo
