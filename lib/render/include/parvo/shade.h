// parvo/shade.h — the Phong model with texture maps. (layer: render)
//
//   I = ka·Ia + Σ_i Ii·(kd·(N·L) + ks·(V·R)^n)      (N·L ≤ 0: the light adds nothing)
//
// The texture either is the colour (TextureRole::replace, the "label" decal: I = texture, no
// lighting) or gives kd (TextureRole::diffuse; ka follows kd so shadows keep the texture's hue).
// Optional maps scale ks and the shininess n per texel (their first channel).
//
//   parvo::Material m;  m.role = parvo::TextureRole::diffuse;
//   parvo::Vec3 rgb = parvo::phong(m, lights, ambient, {p, n, eye}, &texel_rgb, ks_map, n_map);
//
// Typical values: ka 0.1–0.2, ks 0.2–0.5, shininess 8–64. Pitfalls: shading is two-sided (N is
// flipped to face the viewer); colours are linear light, not sRGB.
#pragma once
#include <parvo/bump.h>
#include <parvo/enums.h>
#include <parvo/vec.h>

#include <vector>

namespace parvo {

enum class TextureRole { replace, diffuse };
template <> struct EnumNames<TextureRole> {
    static constexpr std::string_view what = "texture role";
    static constexpr std::pair<TextureRole, std::string_view> names[] = {{TextureRole::replace, "replace"},
                                                                         {TextureRole::diffuse, "diffuse"}};
};

struct Light {
    Vec3 position{-4, 6, -2};
    Vec3 intensity{1, 1, 1};  // Ii, linear RGB
};

struct Material {
    TextureRole role = TextureRole::diffuse;
    double ka = 0.15;           // times kd
    Vec3 kd{0.8, 0.8, 0.8};     // used when there is no texture
    double ks = 0.25;
    double shininess = 24;      // n
    BumpOptions bump;           // used when a bump, normal or displacement map is given
};

struct SurfacePoint {
    Vec3 p, n, eye;  // position, normal (need not be unit), camera position
};

// texel: the texture's linear RGB at the point (nullptr: kd from the material).
// ks_map, n_map: multipliers from the ks and shininess maps (1 without maps).
Vec3 phong(const Material& m, const std::vector<Light>& lights, const Vec3& ambient, const SurfacePoint& s,
           const Vec3* texel, double ks_map = 1.0, double n_map = 1.0);

}  // namespace parvo
