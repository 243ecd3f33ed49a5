#include <parvo/shade.h>

#include <algorithm>
#include <cmath>

namespace parvo {

Vec3 phong(const Material& m, const std::vector<Light>& lights, const Vec3& ambient, const SurfacePoint& s,
           const Vec3* texel, double ks_map, double n_map) {
    const Vec3 kd = texel ? *texel : m.kd;
    if (texel && m.role == TextureRole::replace) return kd;
    const Vec3 v = normalize(s.eye - s.p);
    Vec3 n = normalize(s.n);
    if (dot(n, v) < 0) n = -n;  // two-sided: the side we see
    Vec3 I = kd * ambient * m.ka;
    const double ks = m.ks * ks_map, shininess = std::max(0.0, m.shininess * n_map);
    for (const Light& light : lights) {
        const Vec3 l = normalize(light.position - s.p);
        const double nl = dot(n, l);
        if (nl <= 0) continue;
        const double vr = std::max(0.0, dot(v, reflect(l, n)));
        I += light.intensity * (kd * nl + Vec3{1, 1, 1} * (ks * std::pow(vr, shininess)));
    }
    return I;
}

}  // namespace parvo
