// parvo/solid.h — solid textures: noise octaves, turbulence, fBm, marble and wood. (layer: solid)
//
//   parvo::Solid s;  s.pattern = parvo::Pattern::marble;  s.octaves = 6;
//   parvo::SolidSampler m(s);                       // checks options, plans the octaves
//   float v = m.value({x, y, z}, footprint);        // in [0, 1], band-limited to `footprint`
//   m.values(xs, ys, zs, n, footprint, out);        // same bits for a row, several times faster
//
// Patterns, with octave i at lattice frequency f_i = frequency·lacunarity^i and weight gain^i:
//   noise       ½ + ½·n(f_0·p)                                  (one octave)
//   fbm         ½ + ½·Σ gain^i·n(f_i·p) / Σ gain^i
//   turbulence  Σ gain^i·|n(f_i·p)| / Σ gain^i                  (lecture: Σ |noise(2^i p)| / 2^i)
//   marble      ½ + ½·sin(2π·stripes·(axis·p + amplitude·T(p))), T = Σ gain^i·|n(f_i·p)|
//   wood        ½ + ½·sin(2π·stripes·(r(p) + amplitude·F(p))),   r = distance to the ring axis,
//               F = Σ gain^i·n(f_i·p)
// The lecture's marble sin(f·(x + A·turb(p))) is stripes = f/2π, amplitude = A, axis = x.
//
// Footprint: the spacing (world units) between the samples that will be taken, e.g. a texel
// or a pixel's footprint on the surface. Octaves whose lattice cells come within
// kNyquistCells samples fade out (noise.h, octave_weight); turbulence puts the mean of |n|
// back for them, so distant marble keeps its brightness. Marble and wood stripes fade to
// their mean the same way. footprint 0 means "no band limit".
//
// Tiles: tile.size[a] > 0 makes the texture periodic along world axis a with that period:
// every octave's frequency is rounded to whole lattice periods per tile, marble's stripe
// vector to whole stripes per tile (wood cannot tile: rings are not periodic).
//
// Pitfalls: octaves = 0 ("auto") needs clamp; frequencies above 2^40 cells per unit are
// refused (the lattice loses its meaning). |n| has kinks where n crosses 0, so turbulence and
// marble keep a little energy above Nyquist even with every octave below it. A volume's
// footprint is its longest voxel edge: a thin box of few slices gets few octaves. Each octave
// has its own seed and a fractional lattice offset (plan()), so slices at z = 0 show no
// lattice planes. Everything is deterministic (noise.h).
#pragma once
#include <parvo/enums.h>
#include <parvo/noise.h>
#include <parvo/vec.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace parvo {

enum class Pattern { noise, turbulence, fbm, marble, wood };
template <> struct EnumNames<Pattern> {
    static constexpr std::string_view what = "pattern";
    static constexpr std::pair<Pattern, std::string_view> names[] = {
        {Pattern::noise, "noise"}, {Pattern::turbulence, "turbulence"}, {Pattern::fbm, "fbm"},
        {Pattern::marble, "marble"}, {Pattern::wood, "wood"}};
};

struct Tile {
    Vec3 origin{0, 0, 0};
    Vec3 size{0, 0, 0};  // period along each world axis; 0 = not periodic on that axis
};

inline constexpr int kMaxOctaves = 32;

struct Solid {
    Pattern pattern = Pattern::marble;
    NoiseType noise = NoiseType::gradient;
    std::uint64_t seed = 0;
    double frequency = 4.0;    // lattice cells per unit, octave 0
    int octaves = 4;           // 1..kMaxOctaves, or 0 = as many as the footprint allows
    double lacunarity = 2.0;   // frequency ratio between octaves (> 1)
    double gain = 0.5;         // amplitude ratio between octaves (> 0)
    bool clamp = true;         // leave out octaves above the footprint's Nyquist frequency
    double stripes = 2.0;      // marble stripes / wood rings per unit
    double amplitude = 0.25;   // marble/wood displacement by noise, world units
    Vec3 axis{1, 0, 0};        // marble: across the stripes; wood: the ring axis
    Vec3 center{0, 0, 0};      // wood: a point on the ring axis
    Tile tile;
};

// What band-limiting did at one footprint.
struct Bands {
    int requested = 0;      // octaves asked for (0 = auto)
    int used = 0;           // octaves with a non-zero weight
    int below_nyquist = 0;  // octaves the footprint allows (whatever was asked)
    double last_weight = 1; // weight of the last used octave (1 = whole)
    double stripe_weight = 1;  // marble/wood: how much of the stripes survives
};

class SolidSampler {
public:
    explicit SolidSampler(const Solid& s);  // throws UsageError for bad options
    const Solid& solid() const { return s_; }

    float value(Vec3 p, double footprint) const;
    // n points; `footprints` may be null (then `footprint` applies to all).
    void values(const double* x, const double* y, const double* z, std::size_t n, double footprint, float* out,
                const double* footprints = nullptr) const;
    // The same pattern with noise_reference() and double sums, for error reports.
    double reference(Vec3 p, double footprint) const;

    Bands bands(double footprint) const;
    int octaves() const { return int(oct_.size()); }  // planned octaves (before band-limiting)

    struct Octave {
        double f[3];          // lattice frequency per axis (equal unless tiled)
        double offset[3];     // lattice coordinate = (p - tile.origin)·f + offset, offset in [0, 1)
        Lattice lattice;      // octave seed and periods
        double amp;           // gain^i
    };
    const std::vector<Octave>& plan() const { return oct_; }

private:
    template <class Acc> void accumulate(const double*, const double*, const double*, std::size_t, double,
                                         const double*, Acc&) const;
    Solid s_;
    std::vector<Octave> oct_;
    double norm_ = 1;           // 1 / Σ gain^i over the requested octaves
    double mean_abs_ = 0;       // E|n| of the noise type
    Vec3 k_{0, 0, 0};           // marble stripe vector (cycles per unit), rounded when tiled
    Vec3 axis_{1, 0, 0};        // normalised axis
};

// sin(2π·t), from basic operations only (bit-identical everywhere; |error| < 1e-15).
double sin_turns(double t);
double cos_turns(double t);

}  // namespace parvo
