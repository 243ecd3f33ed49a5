// parvo/sample.h — texture lookups: nearest, bilinear, MIP, trilinear, RIP, anisotropic, EWA,
// summed-area tables (layer: sample).
//
//   parvo::Texture tex = parvo::Texture::load("bricks.exr");   // parvo/texture.h
//   parvo::SampleOptions so;  so.method = parvo::Method::ewa;
//   parvo::Sampler sample(tex, so);                            // validates, precomputes tables
//   float rgba[4];
//   sample(u, v, parvo::Derivs{dudx, dvdx, dudy, dvdy}, rgba);
//
// Coordinates: u right, v down, [0,1]² covers the texture (v = 0 is the first row, as in OIIO);
// texel centres at (i + 0.5)/width. Derivatives are per screen pixel, in uv units.
// Methods (each one short function in sample.cpp):
//   nearest      level 0, the nearest texel: no filtering, aliases under minification
//   bilinear     level 0, bilinear: still aliases
//   mip-nearest  the nearest MIP level (λ rounded), bilinear inside it
//   trilinear    bilinear in levels ⌊λ⌋ and ⌊λ⌋+1, blended by frac(λ) (Williams)
//   ripmap       separate levels along u and v (needs RIP levels): sharper on axis-aligned tilt
//   aniso        up to max_aniso trilinear probes along the footprint's major axis
//   ewa          Heckbert's elliptical weighted average: a Gaussian over the footprint ellipse
//                at the two levels around log2(minor axis / 2), eccentricity capped at max_aniso
//   sat          Crow's summed-area table: the exact average of the box-reconstructed level 0
//                over the bounding box of the pixel footprint, centre ± (|du/dx|+|du/dy|)/2,
//                at least one texel wide (so bilinear when magnified); any wrap mode
//   sat-tent     Heckbert's repeated integration: a separable tent (order-2 B-spline) whose
//                variance along u and v matches the pixel footprint's, at least a texel's;
//                wrap black, clamp or periodic
// The sat methods read summed-area tables of level 0 that the texture builds on first use and
// keeps (none exists until a sat Sampler asks): sat a float32 mean-offset table (4 bytes per
// texel and channel, error ~1e-7 of the values), sat-tent a fixed-point one, exact64 (8 bytes,
// unit <= 2^-20 of the largest value) up to about 1024² texels, else exact128 (16 bytes). Only
// channels that vary are summed (not a constant alpha, nor grey's copies of R).
// Pitfalls: wrap modes come from the file's "wrapmodes" (as OIIO writes them) unless
// TextureOptions::wrap overrides them. Non-finite (u, v) return the texture's mean; NaN texels
// are replaced by 0 at load (nonfinite_texels() counts them) and values are clamped to ±1e38 so
// that differences of texels cannot overflow. A Sampler must not outlive its Texture.
#pragma once
#include <parvo/lod.h>
#include <parvo/texture.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace parvo {

enum class Method { nearest, bilinear, mip_nearest, trilinear, ripmap, aniso, ewa, sat, sat_tent };
template <> struct EnumNames<Method> {
    static constexpr std::string_view what = "sampling method";
    static constexpr std::pair<Method, std::string_view> names[] = {
        {Method::nearest, "nearest"},     {Method::bilinear, "bilinear"}, {Method::mip_nearest, "mip-nearest"},
        {Method::trilinear, "trilinear"}, {Method::ripmap, "ripmap"},     {Method::aniso, "aniso"},
        {Method::ewa, "ewa"},             {Method::sat, "sat"},           {Method::sat_tent, "sat-tent"}};
};

// The summed-area table order a method reads: 1 sat, 2 sat-tent, 0 for the others.
constexpr int sat_order(Method m) { return m == Method::sat ? 1 : m == Method::sat_tent ? 2 : 0; }

struct SampleOptions {
    Method method = Method::trilinear;
    LodOptions lod;
    int max_aniso = 16;     // aniso: most probes; ewa: largest major/minor ratio
    float ewa_alpha = 6.f;  // ewa: Gaussian exp(-alpha r²) over the unit ellipse; 6 matches
                            // the variance of a box pixel (1/12), pbrt's 2 is blurrier
};

// Lookups with fixed options. Throws UsageError when the texture cannot serve the method
// (ripmap without RIP levels) or an option is out of range.
class Sampler {
public:
    Sampler(const Texture& tex, const SampleOptions& opt);
    void operator()(float u, float v, const Derivs& d, float out[4]) const;
    const SampleOptions& options() const { return opt_; }

private:
    const Texture* tex_;
    SampleOptions opt_;
    std::vector<float> gauss_;  // EWA weights by r² in [0,1)
    const detail::SatTable* sat_ = nullptr;  // sat methods
};

}  // namespace parvo
