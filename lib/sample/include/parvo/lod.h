// parvo/lod.h — which pyramid level a pixel's texture footprint needs. (layer: sample)
//
// A pixel maps to a footprint in the texture, known from the screen-space derivatives of the
// texture coordinates. Measured in level-0 texels (derivatives times the texture size):
//   du = max(|du/dx|, |du/dy|),  dv = max(|dv/dx|, |dv/dy|)       (per texture axis)
//   euclidean:  λ = log2 sqrt(du² + dv²)                            (lecture, formula 1)
//   max:        λ = log2 max(du, dv)                                 (lecture, formula 2)
//   footprint:  λ = log2 max(|(du/dx, dv/dx)|, |(du/dy, dv/dy)|)     (OpenGL's ρ, default)
// then λ += bias and is clamped to [min_lod, max_lod] and to the levels that exist.
//
//   parvo::Derivs d{dudx, dvdx, dudy, dvdy};            // in uv units (texture = [0,1]²)
//   float lod = parvo::select_lod(parvo::footprint_texels(d, w, h, f), coarsest, opts);
//
// Typical values: bias 0 (negative sharpens and aliases, +0.5 blurs); max_aniso 8–16.
// Pitfalls: derivatives of 0 (magnification) give λ = min_lod; ±∞ or NaN derivatives give the
// coarsest allowed level (the footprint is unbounded), never NaN. euclidean is up to √2 blurrier
// than max on diagonal footprints; footprint lies between them.
#pragma once
#include <parvo/enums.h>

namespace parvo {

enum class LodFormula { footprint, euclidean, max };
template <> struct EnumNames<LodFormula> {
    static constexpr std::string_view what = "LOD formula";
    static constexpr std::pair<LodFormula, std::string_view> names[] = {
        {LodFormula::footprint, "footprint"}, {LodFormula::euclidean, "euclidean"}, {LodFormula::max, "max"}};
};

// Screen-space derivatives of (u, v) per pixel, in uv units.
struct Derivs {
    float dudx = 0, dvdx = 0, dudy = 0, dvdy = 0;
};

struct LodOptions {
    LodFormula formula = LodFormula::footprint;
    float bias = 0;       // added to λ before clamping
    float min_lod = 0;    // finest level allowed
    float max_lod = 1e9f; // coarsest level allowed (also clamped to the pyramid)
};

// The footprint size ρ in level-0 texels of a width×height texture; +∞ when not finite.
float footprint_texels(const Derivs& d, float width, float height, LodFormula f);

// λ = log2 ρ + bias, clamped to [max(finest, min_lod), min(coarsest, max_lod)]. Levels count
// from the full chain's level 0 (ρ measured in its texels); `finest` is the finest one stored.
float select_lod(float rho, int coarsest, const LodOptions& o, int finest = 0);

// Separate levels along u and v for RIP maps: λu = log2 du, λv = log2 dv (each clamped).
struct RipLod {
    float u = 0, v = 0;
};
RipLod select_rip_lod(const Derivs& d, float width, float height, int coarsest_u, int coarsest_v,
                      const LodOptions& o);

// Anisotropic probing (EXT_texture_filter_anisotropic): the longer screen-axis footprint is
// split into `probes` = min(ceil(major/minor), max_aniso) trilinear probes at level
// λ = log2(major / probes), spaced along the major axis `(du, dv)` (uv units, whole length).
struct AnisoFootprint {
    int probes = 1;
    float lod = 0;
    float du = 0, dv = 0;
};
AnisoFootprint aniso_footprint(const Derivs& d, float width, float height, int coarsest, int max_aniso,
                               const LodOptions& o, int finest = 0);

}  // namespace parvo
