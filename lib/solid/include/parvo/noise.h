// parvo/noise.h — lattice noise: value noise and gradient noise, seeded and deterministic. (layer: solid)
//
//   parvo::Lattice l;  l.seed = 7;
//   float n = parvo::noise(parvo::NoiseType::gradient, l, x, y, z);   // in [-1, 1]
//   parvo::noise(parvo::NoiseType::gradient, l, xs, ys, zs, count, out);  // same bits, faster
//
// Coordinates are in lattice cells: multiply world positions by a frequency first. Types:
//   trilinear     random values at lattice points, trilinear interpolation (C0; hits them)
//   triquadratic  quadratic B-spline over the 3×3×3 neighbourhood (C1; smooths the values)
//   tricubic      Catmull-Rom over 4×4×4 (C1; hits the lattice values, overshoots between)
//   gradient      Perlin 2002: 12 edge gradients, quintic fade (C2; zero at lattice points)
// Lattice values and gradients come from a 64-bit hash of (seed, cell); index and fraction
// are computed in int64/double, so |p| up to 1e12 (indeed 2^52) stays finite and continuous.
// Non-finite coordinates give NaN.
//
// Range: every type is divided by a bound so that its output lies in [-1, 1] — see
// noise_range() for how each bound was obtained and what range is seen in practice.
//
// Determinism: only IEEE basic operations (no libm), no FMA (-ffp-contract=off), no
// reassociation: the same seed gives the same bits on any x86-64 build, scalar or SIMD, any
// thread count. The batch call and the point call agree bit for bit.
//
// Periodic variants: Lattice::period[a] > 0 makes the noise repeat every period[a] cells on
// axis a (integer periods, for tileable bakes).
//
// Band-limiting: octave_weight(f, w) says how much of an octave of lattice frequency f
// (cells per unit) survives sampling at spacing w (units): 1 well below Nyquist, fading
// smoothly to 0 where its cells shrink to kNyquistCells samples. Pitfall: dropping octaves
// removes their mean too; turbulence (Σ|n|) adds noise_range().mean_abs back for them.
#pragma once
#include <parvo/enums.h>

#include <cstddef>
#include <cstdint>

namespace parvo {

enum class NoiseType { trilinear, triquadratic, tricubic, gradient };
template <> struct EnumNames<NoiseType> {
    static constexpr std::string_view what = "noise type";
    static constexpr std::pair<NoiseType, std::string_view> names[] = {
        {NoiseType::trilinear, "trilinear"}, {NoiseType::triquadratic, "triquadratic"},
        {NoiseType::tricubic, "tricubic"},   {NoiseType::gradient, "gradient"}};
};

struct Lattice {
    std::uint64_t seed = 0;
    std::int64_t period[3] = {0, 0, 0};  // > 0: repeat every period[a] cells along axis a
};

// One point, lattice coordinates. Normalised to [-1, 1].
float noise(NoiseType type, const Lattice& lattice, double x, double y, double z);

// n points given as three coordinate arrays; consecutive points in the same cell share the
// cell's hashing (rows of a bake), so this is several times faster than n point calls.
void noise(NoiseType type, const Lattice& lattice, const double* x, const double* y, const double* z,
           std::size_t n, float* out);

// Reference: the same noise with the interpolation in double (the fast paths use float after
// the exact double split into cell and fraction). Differences are below 1e-6.
double noise_reference(NoiseType type, const Lattice& lattice, double x, double y, double z);

// Kernels run with AVX2 when the CPU has it, else baseline x86-64; both give the same bits.
// noise_simd(false) forces the baseline (tests, benchmarks); returns whether AVX2 was in use.
bool noise_simd(bool allow);

struct NoiseRange {
    double raw_bound;       // the raw interpolant is divided by this (output = raw / raw_bound)
    double worst_case;      // largest |output| any lattice could produce (proof, see noise.cpp)
    double measured;        // largest |output| seen over 10^9 random points (seed 1)
    double mean_abs;        // E|output| (10^8 points): what a dropped |noise| octave averages to
    const char* how;        // how raw_bound was chosen
};
NoiseRange noise_range(NoiseType type);

// The 64-bit lattice hash: a seed for octave `i` of a noise seeded `seed` (octaves must not
// share a lattice, or every octave is zero at the origin together).
std::uint64_t octave_seed(std::uint64_t seed, int octave);

// An octave's lattice spacing (1/f units) below this many sample spacings is dropped; it is
// kept whole above twice that, with a smoothstep fade between.
inline constexpr double kNyquistCells = 2.0;

// Weight in [0, 1] of an octave of lattice frequency f (cells per unit) sampled at spacing w.
double octave_weight(double f, double w);

// How many octaves of a series f0·L^i (L > 1) get a non-zero weight at spacing w, at most
// `limit`; the last of them may be fractional (see octave_weight).
int octaves_below_nyquist(double f0, double lacunarity, double w, int limit = 64);

}  // namespace parvo
