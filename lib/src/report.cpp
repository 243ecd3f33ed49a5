#include <parvo/io.h>
#include <parvo/report.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <unistd.h>

namespace parvo {

const char* version_string() { return "0.1.0"; }

namespace {
struct Acc {
    double sq = 0, abs = 0, max = 0;
    std::size_t n = 0, bad = 0;
    void add(double a, double b) {
        if (!std::isfinite(a) || !std::isfinite(b)) {
            if (!(std::isinf(a) && a == b)) ++bad;  // equal infinities agree
            return;
        }
        const double d = std::abs(a - b);
        sq += d * d;
        abs += d;
        max = std::max(max, d);
        ++n;
    }
    ErrorStats stats(double peak) const {
        ErrorStats e;
        e.samples = n;
        e.nonfinite = bad;
        e.rmse = n ? std::sqrt(sq / double(n)) : 0.0;
        e.mean_abs = n ? abs / double(n) : 0.0;
        e.max_abs = max;
        e.psnr = e.rmse > 0 ? 20.0 * std::log10(peak / e.rmse) : std::numeric_limits<double>::infinity();
        return e;
    }
};
}  // namespace

ErrorStats compare(const Image& a, const Image& b, double peak) {
    if (a.width() != b.width() || a.height() != b.height() || a.channels() != b.channels())
        throw Error("cannot compare images of different sizes");
    Acc acc;
    std::vector<double> ra(std::size_t(a.width()) * a.channels()), rb(ra.size());
    for (int y = 0; y < a.height(); ++y) {
        a.get_row(y, ra.data());
        b.get_row(y, rb.data());
        for (std::size_t i = 0; i < ra.size(); ++i) acc.add(ra[i], rb[i]);
    }
    return acc.stats(peak);
}

ErrorStats compare(const float* a, const double* b, std::size_t n, double peak) {
    Acc acc;
    for (std::size_t i = 0; i < n; ++i) acc.add(a[i], b[i]);
    return acc.stats(peak);
}

Json to_json(const ErrorStats& e) {
    Json j;
    j["rmse"] = e.rmse;
    j["max_abs"] = e.max_abs;
    j["mean_abs"] = e.mean_abs;
    if (std::isfinite(e.psnr)) j["psnr_db"] = e.psnr;
    else j["psnr_db"] = nullptr;  // identical: JSON has no infinity
    j["samples"] = e.samples;
    j["nonfinite"] = e.nonfinite;
    return j;
}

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

}  // namespace parvo
