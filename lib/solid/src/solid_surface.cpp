// UV layouts to 3D: the built-in parameterizations and mesh rasterization in UV space.
#include <parvo/bake.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace parvo {

namespace {

constexpr double kTwoPi = 6.283185307179586, kPi = 3.141592653589793;

bool finite(double v) { return v - v == 0; }
bool finite(Vec3 v) { return finite(v.x) && finite(v.y) && finite(v.z); }

struct Tri {
    double X[3], Y[3];  // texel-space UV corners (Y down)
    Vec3 P[3];
    double footprint;   // world units per texel: the longer of dP/dX, dP/dY
};

// Texels [first, last] of n whose centres a span [lo, hi] (finite) may reach: clamped before
// the conversion, since UVs far outside the layout overflow int.
std::pair<int, int> texel_span(double lo, double hi, int n) {
    return {int(std::ceil(std::clamp(lo, 0.0, double(n)))), int(std::floor(std::clamp(hi, -1.0, n - 1.0)))};
}

// Closest point of triangle t to (x, y) in texel space: squared distance and barycentrics.
double closest(const Tri& t, double x, double y, double l[3]) {
    const double d = (t.Y[1] - t.Y[2]) * (t.X[0] - t.X[2]) + (t.X[2] - t.X[1]) * (t.Y[0] - t.Y[2]);
    l[0] = ((t.Y[1] - t.Y[2]) * (x - t.X[2]) + (t.X[2] - t.X[1]) * (y - t.Y[2])) / d;
    l[1] = ((t.Y[2] - t.Y[0]) * (x - t.X[2]) + (t.X[0] - t.X[2]) * (y - t.Y[2])) / d;
    l[2] = 1 - l[0] - l[1];
    if (l[0] >= 0 && l[1] >= 0 && l[2] >= 0) return 0;
    double best = std::numeric_limits<double>::infinity();
    for (int e = 0; e < 3; ++e) {
        const int a = e, b = (e + 1) % 3;
        const double ex = t.X[b] - t.X[a], ey = t.Y[b] - t.Y[a], len2 = ex * ex + ey * ey;
        const double s = len2 > 0 ? std::clamp(((x - t.X[a]) * ex + (y - t.Y[a]) * ey) / len2, 0.0, 1.0) : 0.0;
        const double qx = t.X[a] + s * ex - x, qy = t.Y[a] + s * ey - y, dist = qx * qx + qy * qy;
        if (dist < best) {
            best = dist;
            l[a] = 1 - s, l[b] = s, l[3 - a - b] = 0;
        }
    }
    return best;
}

}  // namespace

struct SurfaceMap::MeshIndex {
    std::vector<Tri> tris;
    std::vector<std::vector<int>> rows;  // triangles whose padded box meets each row
};

SurfaceMap::~SurfaceMap() = default;

SurfaceMap::SurfaceMap(const Surface& s, int width, int height) : s_(s), w_(width), h_(height) {
    if (width < 1 || height < 1 || width > 1 << 20 || height > 1 << 20)
        throw UsageError(fmt::format("resolution {}x{} must be 1..1048576 on each side", width, height));
    if (!finite(s.origin) || !finite(s.u_axis) || !finite(s.v_axis) || !finite(s.center))
        throw UsageError("surface placement must be finite");
    if (!finite(s.radius) || s.radius <= 0 || !finite(s.height) || s.height <= 0)
        throw UsageError("radius and height must be finite and positive");
    if (s.kind == SurfaceKind::plane && (length(s.u_axis) == 0 || length(s.v_axis) == 0))
        throw UsageError("plane edges (u and v axes) must be non-zero");
    if (s.kind == SurfaceKind::revolution) {
        if (s.profile.size() < 2) throw UsageError("a surface of revolution needs a profile of at least two radii");
        for (double r : s.profile)
            if (!finite(r) || r < 0) throw UsageError("profile radii must be finite and >= 0");
    }
    if (s.kind != SurfaceKind::mesh) return;
    if (!s.mesh) throw UsageError("mesh surface without a mesh");
    if (s.padding < 0 || s.padding > 64) throw UsageError("padding must be 0..64 texels");
    mesh_ = std::make_unique<MeshIndex>();
    mesh_->rows.resize(std::size_t(height));
    const Mesh& m = *s.mesh;
    for (const auto& mt : m.triangles) {
        Tri t;
        for (int k = 0; k < 3; ++k) {
            t.X[k] = m.uvs[mt.uv[k]][0] * width;
            t.Y[k] = (1.0 - m.uvs[mt.uv[k]][1]) * height;
            t.P[k] = m.positions[mt.p[k]];
        }
        // dP/dX, dP/dY from the two edges: [dX1 dX2; dY1 dY2] is inverted.
        const double a = t.X[1] - t.X[0], b = t.X[2] - t.X[0], c = t.Y[1] - t.Y[0], d = t.Y[2] - t.Y[0];
        const double det = a * d - b * c;
        if (!(std::fabs(det) > 1e-12) || !finite(det)) continue;  // no area in UV: never covers a texel
        const Vec3 e1 = t.P[1] - t.P[0], e2 = t.P[2] - t.P[0];
        const Vec3 dX = (1.0 / det) * (d * e1 - c * e2), dY = (1.0 / det) * (a * e2 - b * e1);
        t.footprint = std::max(length(dX), length(dY));
        const double lo = std::min({t.Y[0], t.Y[1], t.Y[2]}) - s.padding - 0.5;
        const double hi = std::max({t.Y[0], t.Y[1], t.Y[2]}) + s.padding - 0.5;
        const auto [y0, y1] = texel_span(lo, hi, height);
        const int id = int(mesh_->tris.size());
        mesh_->tris.push_back(t);
        for (int y = y0; y <= y1; ++y) mesh_->rows[std::size_t(y)].push_back(id);
    }
    if (mesh_->tris.empty()) throw Error(m.path, "mesh has no triangle with area in its UV layout");
}

void revolution_profile(const std::vector<double>& r, double t, double& radius, double& slope) {
    const int n = int(r.size()), segs = n - 1;
    const double x = std::clamp(t, 0.0, 1.0) * segs;
    const int i = std::min(int(x), segs - 1);
    const double u = x - i;
    auto at = [&](int k) { return k < 0 ? 2 * r[0] - r[1] : (k >= n ? 2 * r[n - 1] - r[n - 2] : r[k]); };
    const double p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
    const double a = 3 * p1 - p0 - 3 * p2 + p3, b = 2 * p0 - 5 * p1 + 4 * p2 - p3, c = p2 - p0;
    radius = std::max(0.0, 0.5 * (2 * p1 + c * u + b * u * u + a * u * u * u));
    slope = 0.5 * (c + 2 * b * u + 3 * a * u * u) * segs;
}

void SurfaceMap::row(int y, double* px, double* py, double* pz, double* fp, unsigned char* covered) const {
    const double t = (y + 0.5) / h_;
    const Surface& s = s_;
    if (s.kind == SurfaceKind::mesh) {
        const double pad2 = double(s.padding) * s.padding;
        std::vector<double> best(std::size_t(w_), std::numeric_limits<double>::infinity());
        std::fill(covered, covered + w_, 0);
        for (int id : mesh_->rows[std::size_t(y)]) {
            const Tri& tr = mesh_->tris[std::size_t(id)];
            const double lo = std::min({tr.X[0], tr.X[1], tr.X[2]}) - s.padding - 0.5;
            const double hi = std::max({tr.X[0], tr.X[1], tr.X[2]}) + s.padding - 0.5;
            const auto [x0, x1] = texel_span(lo, hi, w_);
            for (int x = x0; x <= x1; ++x) {
                double l[3];
                const double d = closest(tr, x + 0.5, y + 0.5, l);
                if (d > pad2 || !(d < best[std::size_t(x)])) continue;  // first triangle wins ties
                best[std::size_t(x)] = d;
                const Vec3 p = l[0] * tr.P[0] + l[1] * tr.P[1] + l[2] * tr.P[2];
                px[x] = p.x, py[x] = p.y, pz[x] = p.z, fp[x] = tr.footprint, covered[x] = 1;
            }
        }
        for (int x = 0; x < w_; ++x)
            if (!covered[x]) px[x] = py[x] = pz[x] = fp[x] = 0;
        return;
    }
    std::fill(covered, covered + w_, 1);
    double radius = s.radius, slope = 0;
    if (s.kind == SurfaceKind::revolution) revolution_profile(s.profile, t, radius, slope);
    const double sin_theta = sin_turns(0.5 * t), cos_theta = cos_turns(0.5 * t);
    const double plane_fp = std::max(length(s.u_axis) / w_, length(s.v_axis) / h_);
    for (int x = 0; x < w_; ++x) {
        const double u = (x + 0.5) / w_;
        Vec3 p;
        switch (s.kind) {
            case SurfaceKind::plane:
                p = s.origin + u * s.u_axis + t * s.v_axis;
                fp[x] = plane_fp;
                break;
            case SurfaceKind::sphere:
                p = s.center + s.radius * Vec3{sin_theta * cos_turns(u), cos_theta, sin_theta * sin_turns(u)};
                fp[x] = std::max(kTwoPi * s.radius * sin_theta / w_, kPi * s.radius / h_);
                break;
            default:  // cylinder, revolution
                p = s.center + Vec3{radius * cos_turns(u), s.height * (0.5 - t), radius * sin_turns(u)};
                fp[x] = std::max(kTwoPi * radius / w_, std::sqrt(s.height * s.height + slope * slope) / h_);
                break;
        }
        px[x] = p.x, py[x] = p.y, pz[x] = p.z;
    }
}

}  // namespace parvo
