#include <parvo/lod.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace parvo {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// A footprint length that is NaN or overflows is unbounded: it asks for the coarsest level.
float finite_or_inf(float x) { return std::isfinite(x) ? x : kInf; }

// |(x, y)|; overflows to +inf (the coarsest level) instead of std::hypot's slower exact path.
inline float length(float x, float y) { return std::sqrt(x * x + y * y); }

float clamp_lod(float lambda, float lo, float hi) {
    if (std::isnan(lambda)) return hi;
    return std::clamp(lambda, lo, std::max(lo, hi));
}

}  // namespace

float footprint_texels(const Derivs& d, float width, float height, LodFormula f) {
    const float ux = d.dudx * width, vx = d.dvdx * height, uy = d.dudy * width, vy = d.dvdy * height;
    const float du = std::max(std::abs(ux), std::abs(uy)), dv = std::max(std::abs(vx), std::abs(vy));
    float rho = 0;
    switch (f) {
        case LodFormula::euclidean: rho = length(du, dv); break;
        case LodFormula::max: rho = std::max(du, dv); break;
        case LodFormula::footprint: rho = std::max(length(ux, vx), length(uy, vy)); break;
    }
    // std::max drops a NaN second argument; check every input as well as the result.
    if (!std::isfinite(ux) || !std::isfinite(vx) || !std::isfinite(uy) || !std::isfinite(vy)) return kInf;
    return finite_or_inf(rho);
}

float select_lod(float rho, int coarsest, const LodOptions& o, int finest) {
    const float lo = std::max(float(std::max(finest, 0)), o.min_lod), hi = std::min(float(std::max(coarsest, 0)), o.max_lod);
    return clamp_lod(std::log2(rho) + o.bias, lo, hi);  // log2(0) = -inf: magnification
}

RipLod select_rip_lod(const Derivs& d, float width, float height, int coarsest_u, int coarsest_v,
                      const LodOptions& o) {
    const float du = std::max(std::abs(d.dudx), std::abs(d.dudy)) * width;
    const float dv = std::max(std::abs(d.dvdx), std::abs(d.dvdy)) * height;
    const bool bad = !std::isfinite(du) || !std::isfinite(dv);
    return {select_lod(bad ? kInf : du, coarsest_u, o), select_lod(bad ? kInf : dv, coarsest_v, o)};
}

AnisoFootprint aniso_footprint(const Derivs& d, float width, float height, int coarsest, int max_aniso,
                               const LodOptions& o, int finest) {
    const float px = length(d.dudx * width, d.dvdx * height);
    const float py = length(d.dudy * width, d.dvdy * height);
    AnisoFootprint a;
    if (!std::isfinite(px) || !std::isfinite(py)) {  // unbounded: one probe at the coarsest level
        a.lod = select_lod(kInf, coarsest, o, finest);
        return a;
    }
    const bool x_major = px >= py;
    const float major = x_major ? px : py, minor = x_major ? py : px;
    const float ratio = minor > 0 ? std::ceil(major / minor) : (major > 0 ? kInf : 1.f);
    a.probes = int(std::clamp(ratio, 1.f, float(std::max(max_aniso, 1))));
    a.lod = select_lod(major / float(a.probes), coarsest, o, finest);
    a.du = x_major ? d.dudx : d.dudy;
    a.dv = x_major ? d.dvdx : d.dvdy;
    return a;
}

}  // namespace parvo
