// texneeds' analysis: every pixel's lookups replayed on texel marks instead of texels.
#include <parvo/needs.h>

#include <parvo/filter.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace parvo {

namespace {

// Columns and rows read per level; a texel (x, y) is read when both are marked (a box bound).
struct Marks {
    int width, height;
    Wrap wrap;
    std::vector<std::vector<char>> cols, rows;  // per level

    Marks(int w, int h, int chain, Wrap wr) : width(w), height(h), wrap(wr), cols(std::size_t(chain)), rows(std::size_t(chain)) {}

    static void mark(std::vector<char>& m, int n, WrapMode mode, double a, double b) {
        if (m.empty()) m.assign(std::size_t(n), 0);
        if (!(b - a < 2.0 * n)) a = 0, b = n - 1, mode = WrapMode::clamp;  // covers every texel
        for (double i = a; i <= b; ++i) {
            const int k = wrap_coord(i, n, mode);
            if (k >= 0) m[std::size_t(k)] = 1;
        }
    }
    // Texels [x0, x1] × [y0, y1] (unwrapped integers) of level k.
    void touch(int k, double x0, double x1, double y0, double y1) {
        mark(cols[std::size_t(k)], level_size(width, k, Rounding::down), wrap.s, x0, x1);
        mark(rows[std::size_t(k)], level_size(height, k, Rounding::down), wrap.t, y0, y1);
    }
    void bilinear(int k, float u, float v) {
        const float x = u * float(level_size(width, k, Rounding::down)) - 0.5f;
        const float y = v * float(level_size(height, k, Rounding::down)) - 0.5f;
        touch(k, std::floor(x), std::floor(x) + 1, std::floor(y), std::floor(y) + 1);
    }
    void trilinear(int chain, float u, float v, float lod) {
        const int l0 = int(lod);
        bilinear(l0, u, v);
        if (lod - float(l0) > 0 && l0 + 1 < chain) bilinear(l0 + 1, u, v);
    }
};

// The same fold as the sampler's (periodic/mirror coordinates into [0, 1]).
void fold(float& u, WrapMode m) {
    if (m == WrapMode::periodic) u -= std::floor(u);
    else if (m == WrapMode::mirror) {
        u -= 2.f * std::floor(u * 0.5f);
        if (u > 1.f) u = 2.f - u;
    }
}

// EWA's levels and ellipse bounding boxes, as sample.cpp's ewa() chooses them.
void ewa(Marks& m, int chain, const SampleOptions& o, float u, float v, const Derivs& d) {
    const double w0 = m.width, h0 = m.height;
    double ax = d.dudx * w0, ay = d.dvdx * h0, bx = d.dudy * w0, by = d.dvdy * h0;
    if (!std::isfinite(ax + ay + bx + by)) return m.bilinear(chain - 1, u, v);
    if (ax * ax + ay * ay < bx * bx + by * by) std::swap(ax, bx), std::swap(ay, by);
    const double major = std::hypot(ax, ay), cap = o.max_aniso;
    double minor = std::hypot(bx, by);
    if (minor * cap < major) {
        if (minor > 0) bx *= major / (minor * cap), by *= major / (minor * cap);
        else bx = -ay / cap, by = ax / cap;
        minor = major / cap;
    }
    const float lod = select_lod(float(minor / 2), chain - 1, o.lod);
    const int l0 = int(lod);
    for (int k = l0; k <= std::min(l0 + (lod > float(l0) ? 1 : 0), chain - 1); ++k) {
        const int lw = level_size(m.width, k, Rounding::down), lh = level_size(m.height, k, Rounding::down);
        const double sx = lw / w0, sy = lh / h0;
        const double A = (ay * sy) * (ay * sy) + (by * sy) * (by * sy) + 1, C = (ax * sx) * (ax * sx) + (bx * sx) * (bx * sx) + 1;
        const double hs = std::min(std::sqrt(C), lw + 2.0), ht = std::min(std::sqrt(A), lh + 2.0);
        const double s = double(u) * lw - 0.5, t = double(v) * lh - 0.5;
        m.touch(k, std::min(std::ceil(s - hs), std::round(s)), std::max(std::floor(s + hs), std::round(s)),
                std::min(std::ceil(t - ht), std::round(t)), std::max(std::floor(t + ht), std::round(t)));
    }
}

// The shortest interval (an arc when periodic) of [0, 1) holding every marked texel of every
// level, each level's columns spread onto the finest level's grid. {lo, hi} in uv units.
std::pair<double, double> covering(const std::vector<std::vector<char>>& marks, int finest, bool periodic) {
    const std::size_t n = marks[std::size_t(finest)].size();
    std::vector<char> all(n, 0);
    for (const auto& m : marks)
        for (std::size_t j = 0; j < m.size(); ++j)
            if (m[j])
                for (std::size_t i = j * n / m.size(); i < ((j + 1) * n + m.size() - 1) / m.size(); ++i) all[i] = 1;
    if (!periodic) {
        const std::size_t a = std::size_t(std::find(all.begin(), all.end(), 1) - all.begin());
        const std::size_t b = std::size_t(all.rend() - std::find(all.rbegin(), all.rend(), 1));
        return {double(a) / n, double(b) / n};
    }
    // The longest circular run of unread texels; the region is the rest.
    std::size_t best = 0, best_end = 0, run = 0;
    for (std::size_t k = 0; k < 2 * n; ++k) {
        run = all[k % n] ? 0 : run + 1;
        if (run > best && run <= n) best = run, best_end = k + 1;
    }
    if (best == 0) return {0.0, 1.0};
    const double lo = double(best_end % n) / n;
    return {lo, lo + double(n - best) / n};
}

int chain_length(int w, int h) {
    int n = 1;
    while (level_size(w, n - 1, Rounding::down) > 1 || level_size(h, n - 1, Rounding::down) > 1) ++n;
    return n;
}

}  // namespace

int bake_octaves(const BakeSource& b, int width, int height) {
    const SurfaceMap map(b.surface, width, height);
    const std::size_t n = std::size_t(width);
    std::vector<double> px(n), py(n), pz(n), fp(n);
    std::vector<unsigned char> cov(px.size());
    double fmin = std::numeric_limits<double>::infinity();
    for (int y = 0; y < height; ++y) {
        map.row(y, px.data(), py.data(), pz.data(), fp.data(), cov.data());
        for (std::size_t x = 0; x < px.size(); ++x)
            if (cov[x]) fmin = std::min(fmin, fp[x]);
    }
    return SolidSampler(b.solid).bands(std::isfinite(fmin) ? fmin : 0).used;
}

bool normals_matter(const SceneFile& f, const SceneObject& o) {
    const bool light = std::any_of(f.lights.begin(), f.lights.end(), [](const Light& l) {
        return std::max({l.intensity.x, l.intensity.y, l.intensity.z}) > 0;
    });
    const bool colour = o.index_of(MapSlot::color) >= 0 || o.solid;
    if (!light || (o.material.role == TextureRole::replace && colour)) return false;  // the label ignores N
    const Vec3& kd = o.material.kd;
    return colour || std::max({kd.x, kd.y, kd.z}) > 0 || o.material.ks > 0;
}

namespace {

// Per-pixel solids: the finest footprint in the shape's frame and what it keeps.
SolidNeeds solid_needs(const SceneFile& f, std::size_t oi, const GBuffer& g, const std::vector<int>& object) {
    const SceneObject& o = f.objects[oi];
    SolidNeeds n;
    n.key = fmt::format("objects[{}].material.solid", oi);
    n.pattern = std::string(to_string(o.solid->pattern));
    double fmin = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < g.px.size(); ++i) {
        if (object[i] != int(oi)) continue;
        ++n.pixels;
        const double fp = surface_footprint(g.px[i], o.untransform);
        if (std::isfinite(fp)) fmin = std::min(fmin, fp);
    }
    const SolidSampler sampler(*o.solid);
    n.octaves_planned = sampler.octaves();
    if (n.pixels == 0) return n;
    n.footprint_min = std::isfinite(fmin) ? fmin : 0;
    n.octaves = sampler.bands(n.footprint_min).used;
    if (n.octaves > 0) n.max_frequency = sampler.plan()[std::size_t(n.octaves - 1)].f[0];
    if (o.layout) {
        BakeSource b;
        b.solid = *o.solid;
        b.surface = *o.layout;
        for (int w = 8; w <= 16384; w *= 2)
            if (bake_octaves(b, w, w / 2) >= n.octaves || w == 16384) {
                n.bake_width = w;
                break;
            }
    }
    return n;
}

}  // namespace

namespace {

// A texture's key, source and size, and its full MIP chain.
TextureNeeds texture_shape(const TextureSource& src) {
    TextureNeeds n;
    n.key = src.key;
    n.source = src.bake ? "bake" : src.file;
    n.slot = src.slot;
    if (src.bake) n.width = n.height = src.bake->resolution;
    else {
        const ImageInfo info = probe_image(src.file);
        n.width = info.spec.width, n.height = info.spec.height;
    }
    n.chain = chain_length(n.width, n.height);
    return n;
}

// What the pixels' lookups of one texture read: texel marks per level, RIP levels per axis.
struct Lookups {
    Marks marks;
    std::vector<char> rip_u, rip_v;
    float rho_min = std::numeric_limits<float>::infinity();

    Lookups(const TextureNeeds& n, Wrap wrap)
        : marks(n.width, n.height, n.chain, wrap), rip_u(std::size_t(n.chain)), rip_v(std::size_t(n.chain)) {}

    // One lookup at folded (u, v) with the pixel's derivatives, as the method samples.
    void lookup(const SampleOptions& so, const GSample& p, float u, float v, float lod, TextureNeeds& n) {
        const int last = n.chain - 1;
        const float W = float(n.width), H = float(n.height);
        switch (so.method) {
            case Method::nearest:
                marks.touch(0, std::floor(u * W), std::floor(u * W), std::floor(v * H), std::floor(v * H));
                break;
            case Method::bilinear: marks.bilinear(0, u, v); break;
            case Method::mip_nearest: marks.bilinear(std::min(int(lod + 0.5f), last), u, v); break;
            case Method::trilinear: marks.trilinear(n.chain, u, v, lod); break;
            case Method::ripmap: {
                const RipLod r = select_rip_lod(p.d, W, H, last, last, so.lod);
                for (int k : {int(r.u), std::min(int(r.u) + (r.u > int(r.u)), last)}) rip_u[std::size_t(k)] = 1;
                for (int k : {int(r.v), std::min(int(r.v) + (r.v > int(r.v)), last)}) rip_v[std::size_t(k)] = 1;
                n.rip = true;
                break;
            }
            case Method::aniso: {
                const AnisoFootprint a = aniso_footprint(p.d, W, H, last, so.max_aniso, so.lod);
                for (int k = 0; k < a.probes; ++k) {
                    const float t = (float(k) + 0.5f) / float(a.probes) - 0.5f;
                    marks.trilinear(n.chain, u + t * a.du, v + t * a.dv, a.lod);
                }
                break;
            }
            case Method::ewa: ewa(marks, n.chain, so, u, v, p.d); break;
            case Method::sat:
            case Method::sat_tent:  // the table of level 0 sums every texel above-left of a corner
                marks.touch(0, 0, W - 1, 0, H - 1);
                n.sat = true;
                break;
        }
    }

    // Every pixel of an object that maps texture ti; counts pixels and footprints in n.
    void replay(const SceneFile& f, std::size_t ti, const GBuffer& g, const std::vector<int>& object, TextureNeeds& n) {
        const TextureSource& src = f.textures[ti];
        const SampleOptions& so = f.sample;
        const int last = n.chain - 1;
        const float W = float(n.width), H = float(n.height);
        // Displacement: read whole when the scene loads (bumpmap.h displace), by no pixel.
        for (std::size_t i = 0; i < g.px.size() && src.slot != MapSlot::displace; ++i) {
            if (object[i] < 0) continue;
            const SceneObject& o = f.objects[std::size_t(object[i])];
            if (std::none_of(std::begin(o.maps), std::end(o.maps), [&](int k) { return k == int(ti); })) continue;
            const GSample& p = g.px[i];
            float u = p.u, v = p.v;
            if (!std::isfinite(u) || !std::isfinite(v)) continue;  // the sampler returns the mean
            fold(u, src.wrap.s), fold(v, src.wrap.t);
            const float rho = footprint_texels(p.d, W, H, so.lod.formula);
            ++n.pixels;
            if (rho < 1) ++n.magnified;
            rho_min = std::min(rho_min, rho);
            lookup(so, p, u, v, select_lod(rho, last, so.lod), n);
        }
    }
};

// The levels read and, per level, the texel box and counts of marked columns and rows.
void level_regions(const Marks& marks, TextureNeeds& n) {
    for (int k = 0; k < n.chain; ++k) {
        const auto& c = marks.cols[std::size_t(k)];
        const auto& r = marks.rows[std::size_t(k)];
        if (c.empty()) continue;
        LevelRegion L;
        L.level = k, L.width = int(c.size()), L.height = int(r.size());
        L.x0 = int(std::find(c.begin(), c.end(), 1) - c.begin());
        L.x1 = int(c.rend() - std::find(c.rbegin(), c.rend(), 1));
        L.y0 = int(std::find(r.begin(), r.end(), 1) - r.begin());
        L.y1 = int(r.rend() - std::find(r.rbegin(), r.rend(), 1));
        L.columns = std::size_t(std::count(c.begin(), c.end(), 1));
        L.rows = std::size_t(std::count(r.begin(), r.end(), 1));
        if (L.columns == 0 || L.rows == 0) continue;  // only black-border reads
        n.levels.push_back(L);
    }
}

// What the lookups add up to: levels, RIP ranges, the uv region, what mkmip may drop, the bake.
void summarize(const Lookups& lk, const TextureSource& src, const SampleOptions& so, TextureNeeds& n) {
    const int last = n.chain - 1;
    n.footprint_min = std::isfinite(lk.rho_min) ? lk.rho_min : 0;
    level_regions(lk.marks, n);
    for (int k = 0; k < n.chain; ++k) {
        if (lk.rip_u[std::size_t(k)]) n.rip_u[0] = n.rip_u[0] < 0 ? k : n.rip_u[0], n.rip_u[1] = k;
        if (lk.rip_v[std::size_t(k)]) n.rip_v[0] = n.rip_v[0] < 0 ? k : n.rip_v[0], n.rip_v[1] = k;
    }
    if (!n.levels.empty()) {
        n.finest = n.levels.front().level, n.coarsest = n.levels.back().level;
        const auto [u0, u1] = covering(lk.marks.cols, n.finest, src.wrap.s == WrapMode::periodic);
        const auto [v0, v1] = covering(lk.marks.rows, n.finest, src.wrap.t == WrapMode::periodic);
        n.region[0] = u0, n.region[1] = v0, n.region[2] = u1, n.region[3] = v1;
        n.region_full = n.sat || (u1 - u0 >= 1 && v1 - v0 >= 1);
    }
    n.mip = n.coarsest > 0;
    n.clamped = so.lod.min_lod > 0 || so.lod.max_lod < float(last);
    n.drop_finest = n.finest < 0 ? 0 : n.finest;  // clamps count in the full chain too (sample.h)
    if (src.bake) {
        n.bake_resolution = level_size(src.bake->resolution, n.drop_finest, Rounding::down);
        n.bake_octaves = bake_octaves(*src.bake, n.bake_resolution, n.bake_resolution);
        n.bake_octaves_full = bake_octaves(*src.bake, src.bake->resolution, src.bake->resolution);
    }
}

// Texture ti: its shape, whether its relief matters, and what the pixels read of it.
TextureNeeds texture_needs(const SceneFile& f, std::size_t ti, const GBuffer& g, const std::vector<int>& object) {
    const TextureSource& src = f.textures[ti];
    TextureNeeds n = texture_shape(src);
    Lookups lk(n, src.wrap);
    for (std::size_t oi = 0; oi < f.objects.size(); ++oi)
        if (f.objects[oi].index_of(src.slot) == int(ti) && (src.slot == MapSlot::bump || src.slot == MapSlot::normal))
            n.matters = normals_matter(f, f.objects[oi]);
    lk.replay(f, ti, g, object, n);
    summarize(lk, src, f.sample, n);
    return n;
}

}  // namespace

SceneNeeds scene_needs(const SceneFile& f) {
    SceneNeeds out;
    out.scene = f.path;
    out.width = f.width, out.height = f.height;
    out.method = std::string(to_string(f.sample.method));
    std::vector<int> object;
    const GBuffer g = rasterize_scene_file(f, &object);
    for (std::size_t ti = 0; ti < f.textures.size(); ++ti) out.textures.push_back(texture_needs(f, ti, g, object));
    for (std::size_t oi = 0; oi < f.objects.size(); ++oi)
        if (f.objects[oi].solid) out.solids.push_back(solid_needs(f, oi, g, object));
    return out;
}

Json SceneNeeds::to_json() const {
    Json j;
    j["scene"] = scene;
    j["resolution"] = {width, height};
    j["method"] = method;
    j["textures"] = Json::array();
    for (const TextureNeeds& n : textures) {
        Json t;
        t["key"] = n.key;
        t["source"] = n.source;
        t["slot"] = std::string(to_string(n.slot));
        if (n.slot == MapSlot::bump || n.slot == MapSlot::normal) t["matters"] = n.matters;
        if (n.slot == MapSlot::displace) t["geometry"] = "read whole at load";
        t["size"] = {n.width, n.height};
        t["chain_levels"] = n.chain;
        t["pixels"] = n.pixels;
        t["magnified_pixels"] = n.magnified;
        t["footprint_min_texels"] = n.footprint_min;
        t["finest"] = n.finest;
        t["coarsest"] = n.coarsest;
        t["mip_read"] = n.mip;
        t["rip_read"] = n.rip;
        if (n.rip) t["rip_levels"] = {{"u", {n.rip_u[0], n.rip_u[1]}}, {"v", {n.rip_v[0], n.rip_v[1]}}};
        t["sat_read"] = n.sat;
        t["lod_clamped"] = n.clamped;
        t["mkmip"] = {{"finest", n.drop_finest}, {"coarsest", std::max(n.coarsest, n.drop_finest)}};
        Json lv = Json::array();
        for (const LevelRegion& L : n.levels)
            lv.push_back({{"level", L.level}, {"size", {L.width, L.height}}, {"region", {L.x0, L.y0, L.x1, L.y1}},
                          {"columns", L.columns}, {"rows", L.rows}});
        t["levels"] = lv;
        t["region_uv"] = {n.region[0], n.region[1], n.region[2], n.region[3]};
        t["region_full"] = n.region_full;
        if (n.source == "bake")
            t["bake"] = {{"resolution", n.bake_resolution}, {"octaves", n.bake_octaves},
                         {"full_resolution", n.width}, {"full_octaves", n.bake_octaves_full}};
        j["textures"].push_back(t);
    }
    j["solids"] = Json::array();
    for (const SolidNeeds& n : solids)
        j["solids"].push_back({{"key", n.key}, {"pattern", n.pattern}, {"pixels", n.pixels},
                               {"footprint_min", n.footprint_min}, {"octaves", n.octaves},
                               {"octaves_planned", n.octaves_planned}, {"max_frequency", n.max_frequency},
                               {"bake_width", n.bake_width}});
    return j;
}

std::string SceneNeeds::summary() const {
    std::string s = fmt::format("{}: {}x{}, {}\n", scene, width, height, method);
    for (const TextureNeeds& n : textures) {
        s += fmt::format("  {} ({} {}x{}): {} pixels, {} magnified\n", n.key, n.source, n.width, n.height, n.pixels,
                         n.magnified);
        if (n.slot == MapSlot::displace) {
            s += "    displacement: read whole at load (moves the vertices)\n";
            continue;
        }
        if (!n.matters) s += "    does not matter: no pixel's shading uses the normal (no light, a label texture, or no diffuse/specular term)\n";
        if (n.rip)
            s += fmt::format("    RIP levels u {}..{}, v {}..{}\n", n.rip_u[0], n.rip_u[1], n.rip_v[0], n.rip_v[1]);
        else if (n.finest < 0)
            s += "    never read\n";
        else
            s += fmt::format("    MIP levels {}..{} of 0..{}{}\n", n.finest, n.coarsest, n.chain - 1,
                             n.clamped ? " (limited by the LOD clamps)" : "");
        if (!n.region_full)
            s += fmt::format("    uv region [{:.4f}, {:.4f}] x [{:.4f}, {:.4f}]\n", n.region[0], n.region[2], n.region[1],
                             n.region[3]);
        for (const LevelRegion& L : n.levels)
            s += fmt::format("      level {} ({}x{}): texels [{},{})x[{},{})\n", L.level, L.width, L.height, L.x0, L.x1,
                             L.y0, L.y1);
        if (n.source == "bake")
            s += fmt::format("    bake: level {} of the full {}² (band-limited: {}² with {} octaves of {})\n",
                             n.drop_finest, n.width, n.bake_resolution, n.bake_octaves, n.bake_octaves_full);
    }
    for (const SolidNeeds& n : solids) {
        s += fmt::format("  {} ({} per pixel): {} pixels, finest footprint {:.3g}\n", n.key, n.pattern, n.pixels,
                         n.footprint_min);
        s += fmt::format("    {} of {} octaves show (up to {:.4g} cells per unit)", n.octaves, n.octaves_planned,
                         n.max_frequency);
        s += n.bake_width > 0 ? fmt::format("; a bake carrying them: {}x{}\n", n.bake_width, n.bake_width / 2) : "\n";
    }
    return s;
}

}  // namespace parvo
