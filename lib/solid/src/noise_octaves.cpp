// Octave seeds and band-limiting weights.
#include <parvo/noise.h>

#include "noise_internal.h"

namespace parvo {

// Measured with tests' sampler: 10^9 uniform points in [-1e6, 1e6]^3, seed 1, fast path.
NoiseRange noise_range(NoiseType type) {
    using detail::kRawBound;
    switch (type) {
        case NoiseType::trilinear:
            return {kRawBound[0], 1.0, 0.9987336, 0.2552823,
                    "exact: a convex blend of lattice values in [-1, 1)"};
        case NoiseType::triquadratic:
            return {kRawBound[1], 1.0 / kRawBound[1], 0.9080278 / kRawBound[1], 0.1924557 / kRawBound[1],
                    "measured: max |raw| over 10^9 points (0.90803), rounded up; the B-spline weights are "
                    "positive, so no lattice can exceed raw 1"};
        case NoiseType::tricubic:
            return {kRawBound[2], 1.953125 / kRawBound[2], 1.4047310 / kRawBound[2], 0.3488969 / kRawBound[2],
                    "measured: max |raw| over 10^9 points (1.40473), rounded up; Catmull-Rom overshoots up "
                    "to (sum |w|)^3 = 1.25^3 only if all 64 values sit at +-1 with matching signs"};
        case NoiseType::gradient:
            return {kRawBound[3], 1.0363538112 / kRawBound[3], 1.0236292 / kRawBound[3], 0.2201712 / kRawBound[3],
                    "exact: max over the cell of sum_i w_i * (two largest |d_i| components) = 1.0363538, at "
                    "(0.355, 0.481, 0.5); every gradient choice occurs, so it is attained"};
    }
    return {1, 1, 1, 0, ""};
}

std::uint64_t octave_seed(std::uint64_t seed, int octave) {
    return detail::fmix64(seed ^ detail::fmix64(std::uint64_t(octave) + 0x632BE59BD9B4E019ull));
}

double octave_weight(double f, double w) { return detail::octave_weight_inline(f, w); }

int octaves_below_nyquist(double f0, double lacunarity, double w, int limit) {
    int n = 0;
    for (double f = f0; n < limit && octave_weight(f, w) > 0; f *= lacunarity) ++n;
    return n;
}

}  // namespace parvo
