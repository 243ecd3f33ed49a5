#include <parvo/bake.h>
#include <parvo/color.h>
#include <parvo/render.h>
#include <parvo/stopwatch.h>

#include "hash_internal.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <optional>

namespace parvo {

namespace {

constexpr int kBand = 16;  // rows per parallel task: each band owns its rows (deterministic)

// Rasterizes every triangle band by band in parallel; `done(y0, y1, nearest)` gets the nearest
// fragment per pixel of rows [y0, y1) (w == 0: background), row-major.
void for_each_band(const Scene& s, int width, int height, double sx, double sy,
                   const std::function<void(int, int, const std::vector<Fragment>&)>& done) {
    const double aspect = double(width) / height;
    std::vector<ClipVertex> clip(s.vertices.size());
    for (std::size_t i = 0; i < clip.size(); ++i) clip[i] = to_clip(s.camera, aspect, s.vertices[i]);
    Viewport vp;
    vp.width = width;
    vp.height = height;
    vp.sample_x = sx;
    vp.sample_y = sy;
    vp.near = s.camera.near;
    tbb::parallel_for(0, (height + kBand - 1) / kBand, [&](int b) {
        Viewport v = vp;
        v.row_begin = b * kBand;
        v.row_end = std::min(height, v.row_begin + kBand);
        std::vector<Fragment> nearest(std::size_t(v.row_end - v.row_begin) * width);
        for (std::size_t t = 0; t < s.triangles.size(); ++t) {
            const auto& tri = s.triangles[t];
            const ClipVertex c[3] = {clip[std::size_t(tri[0])], clip[std::size_t(tri[1])], clip[std::size_t(tri[2])]};
            rasterize(c, v, int(t), [&](const Fragment& f) {
                Fragment& o = nearest[std::size_t(f.y - v.row_begin) * width + f.x];
                if (f.w > o.w) o = f;
            });
        }
        done(v.row_begin, v.row_end, nearest);
    });
}

// dP/du, dP/dv at a fragment: the vertices' tangents blended by the fragment's barycentrics
// (from its perspective-correct position, which lies in the triangle's plane).
void tangents(const Scene& s, const Fragment& f, Vec3& dpdu, Vec3& dpdv) {
    const auto& t = s.triangles[std::size_t(f.primitive)];
    const MeshVertex &A = s.vertices[std::size_t(t[0])], &B = s.vertices[std::size_t(t[1])],
                     &C = s.vertices[std::size_t(t[2])];
    const Vec3 e0 = B.p - A.p, e1 = C.p - A.p, q = Vec3{f.a[5], f.a[6], f.a[7]} - A.p;
    const double d00 = dot(e0, e0), d01 = dot(e0, e1), d11 = dot(e1, e1), det = d00 * d11 - d01 * d01;
    double lb = 0, lc = 0;
    if (det > 0) lb = (d11 * dot(q, e0) - d01 * dot(q, e1)) / det, lc = (d00 * dot(q, e1) - d01 * dot(q, e0)) / det;
    const double la = 1 - lb - lc;
    dpdu = A.dpdu * la + B.dpdu * lb + C.dpdu * lc;
    dpdv = A.dpdv * la + B.dpdv * lb + C.dpdv * lc;
}

// One shading sample: where, with which footprint (reference: none, exact lookups).
struct Point {
    double u = 0, v = 0;
    Derivs d;
    Vec3 p, n, dpdu, dpdv;
};

Vec3 v3(const float* f) { return {f[0], f[1], f[2]}; }

// The maps' lookups: filtered by Samplers at the footprint, or the exact references.
class Lookups {
public:
    Lookups(const Maps& m, const SampleOptions* so) : m_(m), reference_(!so) {
        if (!so) return;
        auto make = [&](std::optional<Sampler>& s, const Texture* t) {
            if (t) s.emplace(*t, *so);
        };
        make(color_, m.solid ? nullptr : m.color), make(ks_, m.ks), make(shininess_, m.shininess);
        make(bump_, m.bump);
        if (m.normal) make(normal_, &m.normal->normals), make(length_, &m.normal->length);
    }
    bool reference() const { return reference_; }
    void get(const std::optional<Sampler>& s, const Texture& t, const Point& q, double out[4]) const {
        if (reference_) return t.reference(q.u, q.v, out);
        float f[4];
        (*s)(float(q.u), float(q.v), q.d, f);
        for (int c = 0; c < 4; ++c) out[c] = f[c];
    }
    // The colour (false: none), ks and shininess multipliers and the shading normal.
    Vec3 shade(const Scene& s, const Point& q, std::size_t& lookups, Vec3* normal_out) const;

private:
    const Maps& m_;
    bool reference_;
    std::optional<Sampler> color_, ks_, shininess_, bump_, normal_, length_;
};

Vec3 Lookups::shade(const Scene& s, const Point& q, std::size_t& lookups, Vec3* normal_out) const {
    const Material& mat = s.material;
    double t[4];
    Vec3 rgb, n = q.n;
    bool has_rgb = false;
    double ks_map = 1, n_map = 1;
    if (m_.solid) {
        const Vec3 o = object_point(s, q.p);
        // The footprint in the shape's own frame (a scene file's scale changes it).
        const Vec3 px = s.untransform.linear(q.dpdu * q.d.dudx + q.dpdv * q.d.dvdx),
                   py = s.untransform.linear(q.dpdu * q.d.dudy + q.dpdv * q.d.dvdy);
        const double fp = std::max(length(px), length(py));
        const double val = reference_ ? m_.solid->reference(o, 0.0) : m_.solid->value(o, fp);
        float c[3] = {float(val), float(val), float(val)};
        if (m_.ramp) {
            m_.ramp->eval(float(val), c);
            for (float& x : c) x = srgb_to_linear(x);  // ramps hold display colours
        }
        rgb = v3(c), has_rgb = true, ++lookups;
    } else if (m_.color) {
        get(color_, *m_.color, q, t), rgb = {t[0], t[1], t[2]}, has_rgb = true, ++lookups;
    }
    if (m_.ks) get(ks_, *m_.ks, q, t), ks_map = t[0], ++lookups;
    if (m_.shininess) get(shininess_, *m_.shininess, q, t), n_map = t[0], ++lookups;
    if (m_.bump) {
        get(bump_, *m_.bump, q, t), ++lookups;
        n = bump_normal(n, q.dpdu, q.dpdv, mat.bump.scale * t[0], mat.bump.scale * t[1]);
    }
    if (m_.normal) {
        get(normal_, m_.normal->normals, q, t);
        const Vec3 tn{t[0], t[1], t[2]};
        get(length_, m_.normal->length, q, t), lookups += 2;
        n = tangent_normal(n, q.dpdu, q.dpdv, tn, m_.normal->convention);
        const double base = mat.shininess * n_map, r = length(tn) * t[0];
        const Lobe lobe = filtered_shininess(base, r, mat.bump.specular);
        if (base > 0) n_map *= lobe.shininess / base, ks_map *= lobe.ks_scale;
    }
    if (normal_out) *normal_out = normalize(n);
    return phong(mat, s.lights, s.ambient, {q.p, n, s.camera.eye}, has_rgb ? &rgb : nullptr, ks_map, n_map);
}

Point point_of(const GSample& g) {
    Point q;
    q.u = g.u, q.v = g.v, q.d = g.d;
    q.p = v3(g.p), q.n = v3(g.n), q.dpdu = v3(g.dpdu), q.dpdv = v3(g.dpdv);
    return q;
}


}  // namespace

GBuffer rasterize_scene(const Scene& s, int width, int height, double sample_x, double sample_y) {
    GBuffer g;
    g.width = width;
    g.height = height;
    g.px.assign(std::size_t(width) * height, GSample{});
    for_each_band(s, width, height, sample_x, sample_y, [&](int y0, int y1, const std::vector<Fragment>& frags) {
        for (std::size_t i = 0; i < frags.size(); ++i) {
            const Fragment& f = frags[i];
            if (f.w <= 0) continue;
            GSample& o = g.px[std::size_t(y0) * width + i];
            o.w = float(f.w);
            o.u = float(f.a[0]);
            o.v = float(f.a[1]);
            o.d = {float(f.dudx), float(f.dvdx), float(f.dudy), float(f.dvdy)};
            for (int c = 0; c < 3; ++c) o.n[c] = float(f.a[2 + c]), o.p[c] = float(f.a[5 + c]);
            Vec3 tu, tv;
            tangents(s, f, tu, tv);
            for (int c = 0; c < 3; ++c) o.dpdu[c] = float(tu[c]), o.dpdv[c] = float(tv[c]);
        }
        (void)y1;
    });
    return g;
}

double surface_footprint(const GSample& g, const Affine& frame) {
    const Vec3 pu = v3(g.dpdu), pv = v3(g.dpdv);
    return std::max(length(frame.linear(pu * g.d.dudx + pv * g.d.dvdx)), length(frame.linear(pu * g.d.dudy + pv * g.d.dvdy)));
}

Image shade(const GBuffer& g, const Scene& s, const Maps& m, const SampleOptions& so, RenderStats* stats) {
    Stopwatch sw;
    const Lookups look(m, &so);
    Image img(g.width, g.height, 3, DataType::float32);
    std::atomic<std::size_t> lookups{0};
    tbb::parallel_for(0, g.height, [&](int y) {
        std::vector<float> row(std::size_t(g.width) * 3);
        std::size_t n = 0;
        for (int x = 0; x < g.width; ++x) {
            const GSample& p = g.at(x, y);
            const Vec3 I = p.w > 0 ? look.shade(s, point_of(p), n, nullptr) : s.background;
            for (int c = 0; c < 3; ++c) row[std::size_t(x) * 3 + c] = float(I[c]);
        }
        img.set_row(y, row.data());
        lookups += n;
    });
    if (stats) stats->shade_s = sw.seconds(), stats->lookups = lookups;
    return img;
}

Texture bake_for_scene(const SceneOptions& so, const Solid& solid, int width, const std::optional<ColorRamp>& ramp,
                       Filter filter) {
    Surface sf;
    sf.radius = 1;
    sf.height = 3;  // make_scene's cylinder and vase
    switch (so.shape) {
        case Shape::sphere: sf.kind = SurfaceKind::sphere; break;
        case Shape::cylinder: sf.kind = SurfaceKind::cylinder; break;
        case Shape::vase: sf.kind = SurfaceKind::revolution, sf.profile = so.profile; break;
        case Shape::plane: throw UsageError("a baked solid needs a sphere, cylinder or vase");
    }
    BakeOptions bo;
    bo.width = width;
    bo.height = std::max(1, width / 2);
    bo.ramp = ramp;
    bo.type = DataType::float32;
    bo.reference_samples = 0;
    PyramidOptions p;
    p.filter = filter;
    p.wrap = {WrapMode::periodic, WrapMode::clamp};
    return Texture(build_mip(bake_image(solid, sf, bo), p));
}

std::vector<Vec3> shading_normals(const GBuffer& g, const Scene& s, const Maps& m, const SampleOptions& so) {
    const Lookups look(m, &so);
    std::vector<Vec3> out(g.px.size());
    tbb::parallel_for(std::size_t(0), g.px.size(), [&](std::size_t i) {
        std::size_t n = 0;
        if (g.px[i].w > 0) look.shade(s, point_of(g.px[i]), n, &out[i]);
    });
    return out;
}

Image render(const Scene& s, int width, int height, const Maps& m, const SampleOptions& so, RenderStats* stats) {
    Stopwatch sw;
    const GBuffer g = rasterize_scene(s, width, height);
    const double raster_s = sw.seconds();
    Image img = shade(g, s, m, so, stats);
    if (stats) stats->raster_s = raster_s;
    return img;
}

Reference render_reference(const Scene& s, int width, int height, const Maps& m, const ReferenceOptions& o,
                           const std::function<void(double)>& progress) {
    const int n = std::max(1, o.strata), passes = n * n;
    std::vector<double> acc(std::size_t(width) * height * 3, 0.0);
    Reference ref;
    ref.hits.assign(std::size_t(width) * height, 0);
    ref.samples = passes;
    const Lookups look(m, nullptr);
    for (int k = 0; k < passes; ++k) {
        // One jittered sample in stratum (k mod n, k / n) of every pixel.
        const std::uint32_t h1 = detail::hash32(o.seed * 0x9e3779b9U + std::uint32_t(k) * 2 + 1), h2 = detail::hash32(h1 ^ 0x85ebca6bU);
        const double sx = (k % n + h1 / 4294967296.0) / n, sy = (k / n + h2 / 4294967296.0) / n;
        for_each_band(s, width, height, sx, sy, [&](int y0, int, const std::vector<Fragment>& frags) {
            for (std::size_t i = 0; i < frags.size(); ++i) {
                const Fragment& f = frags[i];
                const std::size_t px = std::size_t(y0) * width + i;
                Vec3 I = s.background;
                if (f.w > 0) {
                    Point q;
                    q.u = f.a[0], q.v = f.a[1];
                    q.p = {f.a[5], f.a[6], f.a[7]}, q.n = {f.a[2], f.a[3], f.a[4]};
                    tangents(s, f, q.dpdu, q.dpdv);
                    std::size_t unused = 0;
                    I = look.shade(s, q, unused, nullptr);
                    ++ref.hits[px];
                }
                acc[px * 3] += I.x, acc[px * 3 + 1] += I.y, acc[px * 3 + 2] += I.z;
            }
        });
        if (progress) progress(double(k + 1) / passes);
    }
    ref.image = Image(width, height, 3, DataType::float32);
    std::vector<float> row(std::size_t(width) * 3);
    for (int y = 0; y < height; ++y) {
        for (std::size_t i = 0; i < row.size(); ++i) row[i] = float(acc[std::size_t(y) * row.size() + i] / passes);
        ref.image.set_row(y, row.data());
    }
    return ref;
}

Image side_by_side(const std::vector<const Image*>& panels, int gap, Vec3 colour) {
    if (panels.empty()) throw Error("side_by_side: no panels");
    const int h = panels[0]->height(), nc = panels[0]->channels();
    int w = -gap;
    for (const Image* p : panels) {
        if (p->height() != h || p->channels() != nc) throw Error("side_by_side: panels differ in size");
        w += p->width() + gap;
    }
    Image out(w, h, nc, DataType::float32);
    out.spec().colorspace = panels[0]->spec().colorspace;
    std::vector<float> row(std::size_t(w) * nc), part;
    const double fill[3] = {colour.x, colour.y, colour.z};
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) row[std::size_t(x) * nc + c] = c < 3 ? float(fill[c]) : 1.f;
        int x0 = 0;
        for (const Image* p : panels) {
            part.resize(std::size_t(p->width()) * nc);
            p->get_row(y, part.data());
            std::copy(part.begin(), part.end(), row.begin() + std::ptrdiff_t(x0) * nc);
            x0 += p->width() + gap;
        }
        out.set_row(y, row.data());
    }
    return out;
}

Image to_display(const Image& linear) {
    Image f = linear.storage() == DataType::float32 ? linear : linear.converted(DataType::float32);
    f.spec().colorspace = ColorSpace::srgb;
    std::vector<float> row(std::size_t(f.width()) * f.channels());
    for (int y = 0; y < f.height(); ++y) {
        f.get_row(y, row.data());
        encode_row(f.spec(), row.data(), f.width(), false);
        f.set_row(y, row.data());
    }
    Image out = f.converted(DataType::uint8);
    out.spec().original_type = DataType::uint8;
    return out;
}

}  // namespace parvo
