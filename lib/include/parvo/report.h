// parvo/report.h — error metrics and timings, written as JSON reports.
//
// Every method that trades quality for speed reports both, against a reference:
//
//   parvo::Stopwatch sw;  ... work ...;  double s = sw.seconds();
//   parvo::ErrorStats e = parvo::compare(result, reference);   // RMSE, PSNR, max |diff|
//   parvo::Report r("mkmip");  r.set("levels", json_array);  r.write("report.json");
//
// Pitfalls: compare() skips nothing — a NaN in either image makes `nonfinite` count it and
// leaves it out of RMSE/max so one bad texel doesn't hide the rest. PSNR uses `peak` (1.0 for
// [0,1] data); for HDR data pass the reference's maximum.
#pragma once
#include <parvo/image.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstddef>
#include <string>

namespace parvo {

using Json = nlohmann::ordered_json;

class Stopwatch {
public:
    Stopwatch() : t0_(std::chrono::steady_clock::now()) {}
    double seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    }
    void reset() { t0_ = std::chrono::steady_clock::now(); }

private:
    std::chrono::steady_clock::time_point t0_;
};

struct ErrorStats {
    double rmse = 0, max_abs = 0, mean_abs = 0, psnr = 0;  // psnr = inf for identical images
    std::size_t samples = 0, nonfinite = 0;
};
// Images must have equal size and channel count; values compared as stored (no colour conversion).
ErrorStats compare(const Image& a, const Image& b, double peak = 1.0);
// Same on raw interleaved arrays of n values.
ErrorStats compare(const float* a, const double* b, std::size_t n, double peak = 1.0);
Json to_json(const ErrorStats& e);

// Peak resident memory of this process so far, in MiB (from /proc/self/status VmHWM).
double peak_memory_mib();

// A report: a JSON object with "tool", "version" and whatever the tool adds.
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
