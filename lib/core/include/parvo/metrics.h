// parvo/metrics.h — error of a result against a reference: RMSE, PSNR, max and mean |diff|
// (layer: core).
//
//   parvo::ErrorStats e = parvo::compare(result, reference);   // values as stored
//   parvo::ErrorStats f = parvo::compare(floats, doubles, n);   // against a double reference
//
// Pitfalls: a NaN or infinity in either input is counted in `nonfinite` and left out of RMSE,
// mean and max, so one bad texel doesn't hide the rest (equal infinities agree). PSNR uses
// `peak` (1.0 for [0,1] data); for HDR data pass the reference's maximum. psnr is +inf for
// identical inputs.
#pragma once
#include <parvo/image.h>

#include <cstddef>

namespace parvo {

struct ErrorStats {
    double rmse = 0, max_abs = 0, mean_abs = 0, psnr = 0;  // psnr = inf for identical images
    std::size_t samples = 0, nonfinite = 0;
};
// Images must have equal size and channel count; values compared as stored (no colour conversion).
ErrorStats compare(const Image& a, const Image& b, double peak = 1.0);
// Same on raw interleaved arrays of n values.
ErrorStats compare(const float* a, const double* b, std::size_t n, double peak = 1.0);

}  // namespace parvo
