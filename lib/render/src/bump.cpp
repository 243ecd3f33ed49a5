// Bump mapping: Blinn's perturbed normal, normal maps in the tangent frame, specular filtering.
#include <parvo/bumpmap.h>
#include <parvo/scene.h>

#include <algorithm>
#include <cmath>

namespace parvo {

Vec3 bump_normal(const Vec3& n, const Vec3& dpdu, const Vec3& dpdv, double fu, double fv) {
    const Vec3 nn = normalize(n), j = cross(dpdu, dpdv);
    const double area = length(j), side = dot(j, nn) < 0 ? -1.0 : 1.0;  // orient like n
    // P'_u × P'_v = P_u × P_v + F_u·(N̂ × P_v) − F_v·(N̂ × P_u), with P_u × P_v = side·area·N̂.
    return nn * area + (cross(nn, dpdv) * fu - cross(nn, dpdu) * fv) * side;
}

Vec3 tangent_normal(const Vec3& n, const Vec3& dpdu, const Vec3& dpdv, const Vec3& t, NormalConvention c) {
    const Vec3 nn = normalize(n);
    const Vec3 tu = normalize(dpdu - nn * dot(nn, dpdu));
    Vec3 b = dpdv - nn * dot(nn, dpdv);
    b = normalize(b - tu * dot(tu, b));
    if (c == NormalConvention::gl) b = -b;  // +y points to row 0, against v
    return normalize(tu * t.x + b * t.y + nn * t.z);
}

Lobe filtered_shininess(double n, double r, SpecularFilter f) {
    if (!(r < 1) || f == SpecularFilter::none || !(n > 0)) return {n, 1};
    r = std::max(0.0, r);
    const double s = 4 * n;  // Phong's lobe about R, seen from the normals
    double e = n;
    if (f == SpecularFilter::toksvig) {
        e = n * roughness_from_length(r, NormalRoughness::toksvig, s);
    } else {
        const double kappa = roughness_from_length(r, NormalRoughness::vmf, s);
        e = n * kappa / (kappa + s);
    }
    return {e, (1 + e) / (1 + n)};
}

double length_from_roughness(double value, NormalRoughness m, double p) {
    if (!std::isfinite(value)) return value > 0 ? 1.0 : 0.0;
    switch (m) {
        case NormalRoughness::toksvig: {  // f = r / (r + p(1 − r))  ⇔  r = f·p / (1 − f + f·p)
            const double f = std::clamp(value, 0.0, 1.0);
            return f * p / (1 - f + f * p);
        }
        case NormalRoughness::vmf: {  // κ(r) = (3r − r³)/(1 − r²) increases on [0, 1): bisect
            if (value <= 0) return 0;
            double lo = 0, hi = 1;
            for (int i = 0; i < 60; ++i) {
                const double mid = 0.5 * (lo + hi);
                (roughness_from_length(mid, NormalRoughness::vmf, p) < value ? lo : hi) = mid;
            }
            return 0.5 * (lo + hi);
        }
        case NormalRoughness::length: return std::clamp(value, 0.0, 1.0);
        case NormalRoughness::none: break;
    }
    return 1;
}

}  // namespace parvo
