// parvo/bumpmap.h — the textures behind bump, normal and displacement mapping. (layer: render)
//
//   parvo::Texture slopes = parvo::bump_texture(height_image);     // ∂h/∂u, ∂h/∂v, h per texel
//   parvo::NormalMap nm = parvo::load_normal_map("normals.exr");   // mkmip --normal-map output
//   parvo::displace(scene, slopes, {.scale = 0.1});                  // moves vertices, new normals
//
// bump_texture: the height plane (raw values, never linearized) differentiated with the
// mknormal kernels (unit gain on a ramp), scaled to per-uv-unit slopes (∂h/∂u = ∂h/∂x · width,
// v down the rows), and MIP-mapped. Slopes are linear in h, so the pyramid of slopes is the
// slope of the filtered height: a lookup at the pixel footprint gives the band-limited gradient.
// Channel 3 (blue) keeps h for displacement.
// NormalMap: decoded unit normals (RGB, signed) and the length r of their average per level
// (grey), from a plain normal map (pyramid built here, build_normal_mip with `length`) or from
// an mkmip --normal-map file, whose toksvig/kappa channel is turned back into r.
// displace: each vertex moves along its unit normal by scale·h, h looked up (trilinear) at
// the footprint of one mesh cell, then normals are recomputed from the moved triangles
// (area-weighted, vertices at the same place share one normal, so seams stay closed).
//
// Pitfalls: a height map's wrap defaults to its `wrapmodes`, else periodic (the seed scenes
// repeat their textures). The plane scene is two huge triangles: displace refuses it.
#pragma once
#include <parvo/bump.h>
#include <parvo/normal.h>
#include <parvo/sample.h>

#include <string>

namespace parvo {

struct Scene;  // parvo/scene.h

struct BumpMapOptions {
    DerivKernel kernel = DerivKernel::scharr;
    HeightChannel channel = HeightChannel::luma;
    std::optional<Wrap> wrap;  // default: the image's wrapmodes, else periodic
    Filter filter = Filter::box;
};
Texture bump_texture(const Image& height, const BumpMapOptions& o = {});

struct NormalMap {
    Texture normals;  // RGB = unit normal, tangent space
    Texture length;   // grey = r, the average normal's length (1 at level 0)
    NormalConvention convention = NormalConvention::gl;
};
NormalMap normal_map(const Image& encoded, NormalConvention c = NormalConvention::gl, std::optional<Wrap> wrap = {});
// A plain image or an mkmip --normal-map pyramid (its parvo:normal_roughness metadata says how;
// `stored` says it for files that keep no such metadata, e.g. TIFF).
NormalMap load_normal_map(const std::string& path, NormalConvention c = NormalConvention::gl,
                          std::optional<Wrap> wrap = {}, const ReadOptions& ro = {},
                          std::optional<NormalRoughness> stored = {});

// A tangent-space normal (need not be unit) to world space (unit, or zero); see bump.h.
Vec3 tangent_normal(const Vec3& n, const Vec3& dpdu, const Vec3& dpdv, const Vec3& t, NormalConvention c);

// The inverse of roughness_from_length: r from a stored toksvig factor, kappa or length.
double length_from_roughness(double value, NormalRoughness m, double specular_power);

// Called by make_scene when it is given a displacement map.
void displace(Scene& s, const Texture& slopes, const DisplaceOptions& o);

}  // namespace parvo
