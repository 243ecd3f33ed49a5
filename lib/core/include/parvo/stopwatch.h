// parvo/stopwatch.h — wall-clock seconds since construction (layer: core).
//
//   parvo::Stopwatch sw;  ... work ...;  double s = sw.seconds();
//
// steady_clock, so a clock change never makes a time negative.
#pragma once
#include <chrono>

namespace parvo {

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

}  // namespace parvo
