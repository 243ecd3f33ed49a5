// The textures behind bump, normal and displacement mapping, and displacement itself.
#include <parvo/bumpmap.h>
#include <parvo/scene.h>
#include <parvo/texfile.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

namespace parvo {

namespace {

Wrap wrap_of(const Image& img, const std::optional<Wrap>& w) {
    if (w) return *w;
    const auto it = img.spec().metadata.find("wrapmodes");
    if (it != img.spec().metadata.end()) {
        try {
            return parse_wrap(it->second);
        } catch (const UsageError&) {
        }
    }
    return {WrapMode::periodic, WrapMode::periodic};
}

Image raw_float(int w, int h, int channels) {
    Image img(w, h, channels, DataType::float32);
    img.spec().colorspace = ColorSpace::raw;
    img.spec().alpha_channel = -1;
    return img;
}

// Decoded unit normals and the length r (from the last channel, through to_r) per level.
template <class ToLength>
NormalMap split_levels(const Pyramid& p, NormalEncoding enc, Wrap wrap, NormalConvention c, ToLength to_r) {
    std::vector<Image> n, r;
    for (const Image& lv : p.levels) {
        const std::vector<float> dec = decode_normals(lv, enc);
        Image ni = raw_float(lv.width(), lv.height(), 3), ri = raw_float(lv.width(), lv.height(), 1);
        std::copy(dec.begin(), dec.end(), ni.row<float>(0));
        std::vector<float> row(std::size_t(lv.width()) * lv.channels());
        const int nc = lv.channels();
        for (int y = 0; y < lv.height(); ++y) {
            lv.get_row(y, row.data());
            for (int x = 0; x < lv.width(); ++x) ri.row<float>(y)[x] = float(to_r(row[std::size_t(x) * nc + nc - 1]));
        }
        n.push_back(std::move(ni)), r.push_back(std::move(ri));
    }
    const ChainPlace place{p.first_level, p.full_width, p.full_height};
    return {Texture(n, wrap, place), Texture(r, wrap, place), c};
}

}  // namespace

Texture bump_texture(const Image& height, const BumpMapOptions& o) {
    if (height.empty()) throw Error("empty height map");
    const int w = height.width(), h = height.height();
    const Wrap wrap = wrap_of(height, o.wrap);
    const std::vector<float> hp = height_plane(height, o.channel);
    check_finite_heights(hp.data(), w, h);  // before the slopes spread it to the neighbours
    std::vector<float> gx(hp.size()), gy(hp.size());
    height_gradient(hp.data(), w, h, derivative_taps(o.kernel), wrap, gx.data(), gy.data());
    Image s = raw_float(w, h, 3);
    for (int y = 0; y < h; ++y) {
        float* row = s.row<float>(y);
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * w + x;
            row[3 * x] = gx[i] * float(w), row[3 * x + 1] = gy[i] * float(h), row[3 * x + 2] = hp[i];
        }
    }
    PyramidOptions po;
    po.filter = o.filter;
    po.wrap = wrap;
    po.allow_negative = true;  // slopes are signed
    return Texture(build_mip(std::move(s), po));
}

NormalMap normal_map(const Image& encoded, NormalConvention c, std::optional<Wrap> wrap) {
    NormalMipOptions mo;
    mo.encoding = guess_encoding(encoded);
    mo.roughness = NormalRoughness::length;
    mo.pyramid.wrap = wrap_of(encoded, wrap);
    // Float levels: an 8-bit length channel would quantize r, and Toksvig is steep near r = 1.
    const Pyramid p = build_normal_mip(encoded.converted(DataType::float32), mo);
    return split_levels(p, *mo.encoding, p.wrap, c, [](double r) { return r; });
}

NormalMap load_normal_map(const std::string& path, NormalConvention c, std::optional<Wrap> wrap, const ReadOptions& ro,
                          std::optional<NormalRoughness> stored) {
    ReadOptions raw = ro;
    raw.colorspace = ColorSpace::raw;
    Pyramid p = read_pyramid(path, raw);
    if (p.levels.empty()) throw Error(path, "no levels");
    const auto& md = p.levels[0].spec().metadata;
    const auto kind = md.find("parvo:normal_roughness");
    NormalRoughness m = stored ? *stored : NormalRoughness::none;
    if (kind != md.end()) {
        try {
            m = parse_enum<NormalRoughness>(kind->second);
        } catch (const UsageError&) {
        }
    }
    if ((p.levels.size() == 1 && !stored) || m == NormalRoughness::none) {  // a plain map: pyramid built here
        return normal_map(p.levels[0], c, wrap);
    }
    double power = 32;
    if (const auto it = md.find("parvo:specular_power"); it != md.end()) power = std::atof(it->second.c_str());
    return split_levels(p, guess_encoding(p.levels[0]), wrap ? *wrap : p.wrap, c,
                        [&](double v) { return length_from_roughness(v, m, power); });
}

void displace(Scene& s, const Texture& slopes, const DisplaceOptions& o) {
    if (!std::isfinite(o.scale)) throw UsageError("displacement scale must be finite");
    const std::size_t nv = s.vertices.size();
    // One mesh cell in uv around each vertex: the footprint the height is filtered to.
    std::vector<double> du(nv, 0), dv(nv, 0);
    for (const auto& t : s.triangles)
        for (int e = 0; e < 3; ++e) {
            const auto a = std::size_t(t[e]), b = std::size_t(t[(e + 1) % 3]);
            const double eu = std::fabs(s.vertices[a].u - s.vertices[b].u), ev = std::fabs(s.vertices[a].v - s.vertices[b].v);
            for (auto i : {a, b}) du[i] = std::max(du[i], eu), dv[i] = std::max(dv[i], ev);
        }
    SampleOptions so;
    so.method = Method::trilinear;
    const Sampler sample(slopes, so);
    tbb::parallel_for(std::size_t(0), nv, [&](std::size_t i) {
        MeshVertex& v = s.vertices[i];
        float out[4];
        sample(float(v.u), float(v.v), Derivs{float(du[i]), 0.f, 0.f, float(dv[i])}, out);
        v.p += normalize(v.n) * (o.scale * out[2]);
    });
    // New normals: area-weighted face normals, shared by vertices at the same place.
    std::map<std::tuple<double, double, double>, Vec3> at;
    std::vector<Vec3> face(s.triangles.size());
    double agree = 0;
    for (std::size_t k = 0; k < s.triangles.size(); ++k) {
        const auto& t = s.triangles[k];
        const MeshVertex &a = s.vertices[std::size_t(t[0])], &b = s.vertices[std::size_t(t[1])],
                         &c = s.vertices[std::size_t(t[2])];
        face[k] = cross(b.p - a.p, c.p - a.p);
        agree += dot(face[k], a.n + b.n + c.n);
    }
    const double side = agree < 0 ? -1 : 1;  // the winding against the old outward normals
    for (std::size_t k = 0; k < s.triangles.size(); ++k)
        for (int i : s.triangles[k]) {
            const Vec3& p = s.vertices[std::size_t(i)].p;
            at[{p.x, p.y, p.z}] += face[k] * side;
        }
    for (MeshVertex& v : s.vertices) {
        const Vec3 n = normalize(at[{v.p.x, v.p.y, v.p.z}]);
        if (length(n) > 0) v.n = n;
    }
}

}  // namespace parvo
