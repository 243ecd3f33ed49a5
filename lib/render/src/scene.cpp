#include <parvo/bake.h>
#include <parvo/bumpmap.h>
#include <parvo/scene.h>

#include "hash_internal.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <numeric>

namespace parvo {

namespace {

constexpr double kPi = std::numbers::pi;

void add_quad(Scene& s, int a, int b, int c, int d) {  // a b / d c, counter-clockwise
    s.triangles.push_back({a, b, c});
    s.triangles.push_back({a, c, d});
}

// A plane through c with axes e1 (u) and e2 (up, v runs down the texture), big enough to reach
// the horizon and to pass behind the camera when tilted.
void plane(Scene& s, const SceneOptions& o, const Vec3& c) {
    const double a = o.angle * kPi / 180;
    const Vec3 e1{1, 0, 0}, e2{0, std::cos(a), std::sin(a)}, n{0, std::sin(a), -std::cos(a)};
    const double half_width = 400, below = 2 * o.distance, above = 4000;
    const double s1[4] = {-half_width, half_width, half_width, -half_width}, s2[4] = {-below, -below, above, above};
    for (int i = 0; i < 4; ++i)
        s.vertices.push_back({c + e1 * s1[i] + e2 * s2[i], n, s1[i] * o.tiles, -s2[i] * o.tiles, e1 * (1 / o.tiles),
                              e2 * (-1 / o.tiles)});
    add_quad(s, 0, 1, 2, 3);
}

// The meridian of a surface of revolution at t in [0, 1] (top to bottom): radius, height and
// their derivatives along t.
struct Meridian {
    double r, y, dr, dy;
};

// A surface of revolution about the vertical axis through c; v = v_scale·t.
template <class Profile>
void revolve(Scene& s, const SceneOptions& o, const Vec3& c, int rings, double v_scale, Profile profile) {
    const int n = std::max(3, o.segments);
    const double turn = o.angle * kPi / 180;
    const int base = int(s.vertices.size());
    for (int j = 0; j <= rings; ++j) {
        const double t = double(j) / rings;
        const Meridian m = profile(t);
        const Vec3 up{0, 1, 0};
        for (int i = 0; i <= n; ++i) {
            const double phi = 2 * kPi * i / n + turn;
            const Vec3 radial{std::sin(phi), 0, -std::cos(phi)}, around{std::cos(phi), 0, std::sin(phi)};
            MeshVertex v;
            v.p = c + radial * m.r + up * m.y;
            v.n = normalize(radial * -m.dy + up * m.dr);  // outward: the meridian's tangent turned
            v.u = o.tiles * double(i) / n;
            v.v = v_scale * t;
            v.dpdu = around * (m.r * 2 * kPi / o.tiles);
            v.dpdv = (radial * m.dr + up * m.dy) * (1 / v_scale);
            s.vertices.push_back(v);
        }
    }
    for (int j = 0; j < rings; ++j)
        for (int i = 0; i < n; ++i) {
            const int a = base + j * (n + 1) + i;
            add_quad(s, a, a + 1, a + n + 2, a + n + 1);
        }
}


}  // namespace

Scene make_scene(const SceneOptions& o, const Texture* displacement) {
    Scene s;
    s.camera = o.camera;
    s.lights = o.lights;
    s.ambient = o.ambient;
    s.background = o.background;
    s.material = o.material;
    s.shape = o.shape;
    s.center = {0, 0, o.distance};
    s.turn = o.angle * kPi / 180;
    SceneOptions g = o;
    if (displacement && o.shape != Shape::plane) g.segments = std::max(3, o.displace.tessellation);
    const double h = 3;  // cylinder and vase height
    // Rings: square cells at the equator (sphere), along the height (cylinder, vase).
    const int rings_h = std::max(1, int(std::lround(g.segments * h / (2 * kPi))));
    switch (o.shape) {
        case Shape::plane: plane(s, g, s.center); break;
        case Shape::sphere:
            revolve(s, g, s.center, std::max(2, g.segments / 2), o.unit_v ? o.tiles : o.tiles / 2, [](double t) {
                const double th = kPi * t;
                return Meridian{std::sin(th), std::cos(th), kPi * std::cos(th), -kPi * std::sin(th)};
            });
            break;
        case Shape::cylinder:
            revolve(s, g, s.center, displacement ? rings_h : 1, o.unit_v ? o.tiles : o.tiles * h / (2 * kPi),
                    [h](double t) { return Meridian{1.0, h / 2 - h * t, 0.0, -h}; });
            break;
        case Shape::vase: {
            if (o.profile.size() < 2) throw UsageError("a vase needs a profile of at least two radii");
            for (double r : o.profile)
                if (!(r >= 0 && r < 1e6)) throw UsageError("vase profile radii must be finite and >= 0");
            const double mean_r = std::accumulate(o.profile.begin(), o.profile.end(), 0.0) / double(o.profile.size());
            revolve(s, g, s.center, rings_h, o.unit_v ? o.tiles : o.tiles * h / (2 * kPi * std::max(mean_r, 1e-3)),
                    [&](double t) {
                        Meridian m{0, h / 2 - h * t, 0, -h};
                        revolution_profile(o.profile, t, m.r, m.dr);
                        return m;
                    });
            break;
        }
    }
    if (displacement) {
        if (o.shape == Shape::plane) throw UsageError("displacement needs a sphere, cylinder or vase (the plane is two triangles)");
        displace(s, *displacement, o.displace);
    }
    return s;
}

Vec3 object_point(const Scene& s, const Vec3& p) {
    const Vec3 d = s.untransform(p) - s.center;
    if (s.shape == Shape::plane) return d;
    // Un-turn, then swap so that longitude u·360° runs from +x towards +z (bake.h's sphere).
    const double c = std::cos(s.turn), sn = std::sin(s.turn);
    const Vec3 q{c * d.x + sn * d.z, d.y, -sn * d.x + c * d.z};  // rotated by −turn about y
    return {-q.z, q.y, q.x};
}

ClipVertex to_clip(const Camera& c, double aspect, const MeshVertex& v) {
    const Vec3 f = normalize(c.target - c.eye), r = normalize(cross(c.up, f)), u = cross(f, r);
    const Vec3 d = v.p - c.eye;
    const double fy = 1.0 / std::tan(c.fov * kPi / 360);
    ClipVertex out;
    out.x = dot(d, r) * fy / aspect;
    out.y = dot(d, u) * fy;
    out.cw = dot(d, f);
    out.a = {v.u, v.v, v.n.x, v.n.y, v.n.z, v.p.x, v.p.y, v.p.z};
    return out;
}

Image brick_texture(const BrickOptions& o) {
    Image img(o.size, o.size, 3, DataType::float32);
    img.spec().metadata["wrapmodes"] = "periodic,periodic";
    const double aspect = double(o.rows) / o.columns;  // brick length in brick heights
    const int ss = 4;
    tbb::parallel_for(0, o.size, [&](int y) {
        std::vector<float> row(std::size_t(o.size) * 3);
        for (int x = 0; x < o.size; ++x) {
            Vec3 sum;
            for (int j = 0; j < ss; ++j)
                for (int i = 0; i < ss; ++i) {
                    const double ty = (y + (j + 0.5) / ss) / o.size * o.rows;
                    const int brick_row = int(ty);
                    const double tx = (x + (i + 0.5) / ss) / o.size * o.columns + (brick_row % 2 ? 0.5 : 0.0);
                    const int brick_col = int(tx);
                    const double fy = ty - brick_row, fx = (tx - brick_col) * aspect, half = o.mortar / 2;
                    const bool mortar = fy < half || fy > 1 - half || fx < half || fx > aspect - half;
                    const std::uint32_t id = detail::hash32(o.seed * 7919u + brick_row * 131u + brick_col % o.columns);
                    const double shade = 1 + o.variation * (2 * (id / 4294967295.0) - 1);
                    sum += mortar ? o.mortar_colour : o.brick * shade;
                }
            float* out = row.data() + std::size_t(x) * 3;
            out[0] = float(sum.x / (ss * ss)), out[1] = float(sum.y / (ss * ss)), out[2] = float(sum.z / (ss * ss));
        }
        img.set_row(y, row.data());
    });
    return img;
}

}  // namespace parvo
