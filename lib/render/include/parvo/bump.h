// parvo/bump.h — bump mapping and normal mapping through a surface's tangent frame. (layer: render)
//
//   parvo::Vec3 n2 = parvo::bump_normal(n, dpdu, dpdv, scale * hu, scale * hv);   // Blinn 1978
//   parvo::Lobe l = parvo::filtered_shininess(64, r, parvo::SpecularFilter::toksvig);  // r = |avg n|
//
// Bump: the surface P(u, v) moved by F(u, v) along its unit normal N̂ has, to first order,
//   P'_u × P'_v = P_u × P_v + F_u·(N̂ × P_v) − F_v·(N̂ × P_u)
// (Blinn, "Simulation of wrinkled surfaces"). bump_normal returns that, oriented like N̂, so
// the silhouette stays (only the shading normal moves) while lighting follows the relief.
// F = scale · h with h the height map's 0..1 value: `scale` is the world height of the relief.
// Normal maps: tangent-space (x, y, z) in the orthonormal frame T = P_u ⟂ N̂, B = up the
// texture (−P_v in gl, where +y points to row 0; +P_v in dx), N̂; result x·T + y·B + z·N̂.
//
// Specular anti-aliasing: averaging unit normals over a footprint shortens them to r ≤ 1; the
// spread they stand for widens the highlight. Phong's V·R turns twice as far as the normal,
// so its lobe is, in the normal's domain, one of exponent s = 4n. With σ² = (1 − r)/r:
//   none     n (plain renormalization: distant bumps shine like a mirror and sparkle)
//   toksvig  n' = n·f,  f = 1 / (1 + s·σ²) = r / (r + s·(1 − r))       (Toksvig 2005)
//   vmf      n' = n·κ / (κ + s),  κ = (3r − r³)/(1 − r²): the normals' vMF lobe convolved
//            with the Phong lobe (Han et al. 2007)
// and ks scaled by (1 + n')/(1 + n), Toksvig's factor that keeps the highlight's energy: a
// wider lobe is dimmer. Without it the filtered highlight is far too bright.
// Pitfalls: at a parameterization pole (P_u = 0) a bump has no defined direction; the result
// is then N̂'s multiple plus whatever the map says, finite. Zero vectors stay zero (no NaN).
#pragma once
#include <parvo/enums.h>
#include <parvo/vec.h>

namespace parvo {

enum class SpecularFilter { none, toksvig, vmf };
template <> struct EnumNames<SpecularFilter> {
    static constexpr std::string_view what = "specular filter";
    static constexpr std::pair<SpecularFilter, std::string_view> names[] = {
        {SpecularFilter::none, "none"}, {SpecularFilter::toksvig, "toksvig"}, {SpecularFilter::vmf, "vmf"}};
};

// What a scene-file parser fills for a bumped material (textures are given separately).
struct BumpOptions {
    double scale = 0.05;  // world height of the height map's 0..1 (bump and displacement maps)
    SpecularFilter specular = SpecularFilter::toksvig;  // normal maps: roughness from the pyramid
};

struct DisplaceOptions {
    double scale = 0.1;      // world height of the displacement map's 0..1
    int tessellation = 512;  // segments around; rings follow so cells stay square
};

// Blinn's perturbed normal (not unit): F_u, F_v in world height per unit of u and v.
Vec3 bump_normal(const Vec3& n, const Vec3& dpdu, const Vec3& dpdv, double fu, double fv);

// The Phong lobe for normals whose average has length r (1: a single normal).
struct Lobe {
    double shininess = 0;  // n'
    double ks_scale = 1;   // (1 + n') / (1 + n)
};
Lobe filtered_shininess(double n, double r, SpecularFilter f);

}  // namespace parvo
