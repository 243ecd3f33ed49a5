#include <parvo/color.h>
#include <parvo/render.h>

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

SurfacePoint surface(const Scene& s, const RasterAttrs& a) {
    return {{a[5], a[6], a[7]}, {a[2], a[3], a[4]}, s.camera.eye};
}

std::uint32_t mix(std::uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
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
        }
        (void)y1;
    });
    return g;
}

Image shade(const GBuffer& g, const Scene& s, const Maps& m, const SampleOptions& so, RenderStats* stats) {
    Stopwatch sw;
    std::optional<Sampler> color, ks, shininess;
    if (m.color) color.emplace(*m.color, so);
    if (m.ks) ks.emplace(*m.ks, so);
    if (m.shininess) shininess.emplace(*m.shininess, so);
    Image img(g.width, g.height, 3, DataType::float32);
    std::atomic<std::size_t> lookups{0};
    tbb::parallel_for(0, g.height, [&](int y) {
        std::vector<float> row(std::size_t(g.width) * 3);
        std::size_t n = 0;
        for (int x = 0; x < g.width; ++x) {
            const GSample& p = g.at(x, y);
            Vec3 I = s.background;
            if (p.w > 0) {
                float t[4];
                Vec3 rgb;
                double ks_map = 1, n_map = 1;
                if (color) (*color)(p.u, p.v, p.d, t), rgb = {t[0], t[1], t[2]}, ++n;
                if (ks) (*ks)(p.u, p.v, p.d, t), ks_map = t[0], ++n;
                if (shininess) (*shininess)(p.u, p.v, p.d, t), n_map = t[0], ++n;
                const SurfacePoint sp{{p.p[0], p.p[1], p.p[2]}, {p.n[0], p.n[1], p.n[2]}, s.camera.eye};
                I = phong(s.material, s.lights, s.ambient, sp, color ? &rgb : nullptr, ks_map, n_map);
            }
            row[std::size_t(x) * 3] = float(I.x), row[std::size_t(x) * 3 + 1] = float(I.y);
            row[std::size_t(x) * 3 + 2] = float(I.z);
        }
        img.set_row(y, row.data());
        lookups += n;
    });
    if (stats) stats->shade_s = sw.seconds(), stats->lookups = lookups;
    return img;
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
    for (int k = 0; k < passes; ++k) {
        // One jittered sample in stratum (k mod n, k / n) of every pixel.
        const std::uint32_t h1 = mix(o.seed * 0x9e3779b9U + std::uint32_t(k) * 2 + 1), h2 = mix(h1 ^ 0x85ebca6bU);
        const double sx = (k % n + h1 / 4294967296.0) / n, sy = (k / n + h2 / 4294967296.0) / n;
        for_each_band(s, width, height, sx, sy, [&](int y0, int, const std::vector<Fragment>& frags) {
            for (std::size_t i = 0; i < frags.size(); ++i) {
                const Fragment& f = frags[i];
                const std::size_t px = std::size_t(y0) * width + i;
                Vec3 I = s.background;
                if (f.w > 0) {
                    double t[4];
                    Vec3 rgb;
                    double ks_map = 1, n_map = 1;
                    if (m.color) m.color->reference(f.a[0], f.a[1], t), rgb = {t[0], t[1], t[2]};
                    if (m.ks) m.ks->reference(f.a[0], f.a[1], t), ks_map = t[0];
                    if (m.shininess) m.shininess->reference(f.a[0], f.a[1], t), n_map = t[0];
                    I = phong(s.material, s.lights, s.ambient, surface(s, f.a), m.color ? &rgb : nullptr, ks_map, n_map);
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
