#include <parvo/io.h>
#include <parvo/job.h>
#include <parvo/report.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <unistd.h>

namespace parvo {

const char* version_string() { return "0.1.0"; }

double peak_memory_mib() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
    return 0.0;
}

Report::Report(const std::string& tool) {
    j_["tool"] = tool;
    j_["version"] = version_string();
}

void Report::write(const std::string& path) const {
    AtomicOutput out(path, "json");
    {
        std::ofstream f(out.path());
        f << j_.dump(2) << "\n";
        if (!f) throw Error(path, "cannot write report");
    }
    out.commit();
}

void merge_json(Json& into, const Json& from) {
    for (const auto& [k, v] : from.items()) into[k] = v;
}

void write_report(const std::string& tool, const JobResult& r, const std::string& path) {
    Report rep(tool);
    merge_json(rep.json(), r.report);
    rep.write(path);
}

}  // namespace parvo
