// Height → normal: separable derivative kernels with unit ramp gain, edges per axis, encodings.
#include <parvo/normal.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace parvo {

DerivativeTaps derivative_taps(DerivKernel k, double sigma) {
    DerivativeTaps t;
    auto three = [&](double a, double b) {  // smoothing [a b a]/(2a+b), derivative [-1 0 1]/2
        t.radius = 1;
        t.d = {-0.5, 0.0, 0.5};
        t.s = {a / (2 * a + b), b / (2 * a + b), a / (2 * a + b)};
    };
    switch (k) {
        case DerivKernel::central: three(0, 1); break;
        case DerivKernel::sobel: three(1, 2); break;
        case DerivKernel::prewitt: three(1, 1); break;
        case DerivKernel::scharr: three(3, 10); break;  // Scharr's 3×3: best rotational accuracy
        case DerivKernel::gaussian: {
            if (!(sigma >= 0.3 && sigma <= 64)) throw UsageError("gaussian sigma must be in [0.3, 64] texels");
            t.radius = int(std::ceil(3 * sigma));
            const int n = 2 * t.radius + 1;
            t.d.assign(n, 0);
            t.s.assign(n, 0);
            double ssum = 0, dgain = 0;
            for (int i = 0; i < n; ++i) {
                const double x = i - t.radius, g = std::exp(-x * x / (2 * sigma * sigma));
                t.s[i] = g;
                t.d[i] = x * g;  // −g'(x) up to a constant: correlation taps of the derivative
                ssum += g;
                dgain += x * t.d[i];
            }
            for (int i = 0; i < n; ++i) {
                t.s[i] /= ssum;
                t.d[i] /= dgain;  // Σ k·d_k = 1: a ramp of slope 1 gives exactly 1
            }
            break;
        }
    }
    return t;
}

double strength(const NormalOptions& o, int width) {
    double texel = o.texel_size > 0 ? o.texel_size : o.tile_size > 0 ? o.tile_size / std::max(1, width) : 1.0;
    return o.scale * o.height_range / texel;
}

double quantization_tilt_degrees(const NormalOptions& o, int width, DataType t) {
    if (!is_integer(t)) return 0;
    const double q = t == DataType::uint8 ? 1 / 255.0 : t == DataType::uint16 ? 1 / 65535.0 : 1 / 4294967295.0;
    const DerivativeTaps k = derivative_taps(o.kernel, o.sigma);
    double peak = 0;  // response to a one-step edge between texels 0 and 1
    for (int i = k.radius + 1; i < int(k.d.size()); ++i) peak += k.d[i];
    return std::atan(std::abs(strength(o, width)) * q * peak) * 180 / M_PI;
}

std::vector<float> height_plane(const Image& img, HeightChannel c) {
    const int w = img.width(), h = img.height(), nc = img.channels();
    int ch = 0;
    switch (c) {
        case HeightChannel::luma: ch = -1; break;
        case HeightChannel::r: ch = 0; break;
        case HeightChannel::g: ch = 1; break;
        case HeightChannel::b: ch = 2; break;
        case HeightChannel::a: ch = img.spec().alpha_channel >= 0 ? img.spec().alpha_channel : (nc == 4 ? 3 : 99); break;
    }
    if (ch >= nc) throw Error("no channel '" + std::string(to_string(c)) + "' (the image has " + std::to_string(nc) + ")");
    const bool rgb = ch < 0 && nc >= 3;
    if (ch < 0 && !rgb) ch = 0;  // grey or grey+alpha: luma is channel 0
    std::vector<float> out(std::size_t(w) * h);
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
        std::vector<float> row(std::size_t(w) * nc);
        for (int y = r.begin(); y < r.end(); ++y) {
            img.get_row(y, row.data());
            float* o = out.data() + std::size_t(y) * w;
            if (rgb)
                for (int x = 0; x < w; ++x)
                    o[x] = 0.2126f * row[x * nc] + 0.7152f * row[x * nc + 1] + 0.0722f * row[x * nc + 2];
            else
                for (int x = 0; x < w; ++x) o[x] = row[x * nc + ch];
        }
    });
    return out;
}

namespace {

// One output row of both slopes. `vs`/`vd` are scratch rows of w + 2r floats.
void gradient_row(const float* h, int w, int hgt, int y, const DerivativeTaps& k, const std::vector<float>& d,
                  const std::vector<float>& s, Wrap wrap, float* vs, float* vd, float* gx, float* gy) {
    const int r = k.radius, n = 2 * r + 1;
    std::fill(vs, vs + w + 2 * r, 0.f);
    std::fill(vd, vd + w + 2 * r, 0.f);
    float* ps = vs + r;
    float* pd = vd + r;
    for (int i = 0; i < n; ++i) {  // vertical pass: smoothing for ∂x, derivative for ∂y
        const int yy = wrap_index(y + i - r, hgt, wrap.t);
        if (yy < 0) continue;  // black: zero height beyond the edge
        const float* src = h + std::size_t(yy) * w;
        const float a = s[i], b = d[i];
        for (int x = 0; x < w; ++x) {
            ps[x] += a * src[x];
            pd[x] += b * src[x];
        }
    }
    for (int p = 1; p <= r; ++p) {  // horizontal edges
        const int lo = wrap_index(-p, w, wrap.s), hi = wrap_index(w - 1 + p, w, wrap.s);
        ps[-p] = lo < 0 ? 0.f : ps[lo];
        pd[-p] = lo < 0 ? 0.f : pd[lo];
        ps[w - 1 + p] = hi < 0 ? 0.f : ps[hi];
        pd[w - 1 + p] = hi < 0 ? 0.f : pd[hi];
    }
    std::fill(gx, gx + w, 0.f);
    std::fill(gy, gy + w, 0.f);
    for (int i = 0; i < n; ++i) {  // horizontal pass
        const float a = d[i], b = s[i];
        const float* qs = vs + i;
        const float* qd = vd + i;
        for (int x = 0; x < w; ++x) {
            gx[x] += a * qs[x];
            gy[x] += b * qd[x];
        }
    }
}

std::vector<float> to_float(const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); }

template <class Fn>
void for_rows(const float* h, int w, int hgt, const DerivativeTaps& k, Wrap wrap, Fn&& fn) {
    const auto d = to_float(k.d), s = to_float(k.s);
    tbb::parallel_for(tbb::blocked_range<int>(0, hgt, 8), [&](const tbb::blocked_range<int>& rr) {
        std::vector<float> vs(w + 2 * k.radius), vd(w + 2 * k.radius), gx(w), gy(w);
        for (int y = rr.begin(); y < rr.end(); ++y) {
            gradient_row(h, w, hgt, y, k, d, s, wrap, vs.data(), vd.data(), gx.data(), gy.data());
            fn(y, gx.data(), gy.data());
        }
    });
}

Wrap wrap_of(const Image& img, const NormalOptions& o) {
    if (o.wrap) return *o.wrap;
    auto it = img.spec().metadata.find("wrapmodes");
    if (it != img.spec().metadata.end()) {
        try {
            return parse_wrap(it->second);
        } catch (const UsageError&) {  // unknown names in a file: fall back, don't fail
        }
    }
    return Wrap{};
}

}  // namespace

void height_gradient(const float* h, int w, int hgt, const DerivativeTaps& k, Wrap wrap, float* gx, float* gy) {
    for_rows(h, w, hgt, k, wrap, [&](int y, const float* rx, const float* ry) {
        std::copy(rx, rx + w, gx + std::size_t(y) * w);
        std::copy(ry, ry + w, gy + std::size_t(y) * w);
    });
}

NormalResult height_to_normal(const Image& height, const NormalOptions& o) {
    if (height.empty()) throw Error("empty height image");
    for (double v : {o.height_range, o.scale, o.texel_size, o.tile_size})
        if (!std::isfinite(v)) throw UsageError("height range, scale, texel and tile size must be finite");
    if (o.texel_size < 0 || o.tile_size < 0) throw UsageError("texel and tile size must be positive");
    if (o.texel_size > 0 && o.tile_size > 0) throw UsageError("give --texel-size or --tile-size, not both");
    const int w = height.width(), hgt = height.height();
    NormalResult res;
    res.wrap = wrap_of(height, o);
    res.strength = strength(o, w);
    const DerivativeTaps k = derivative_taps(o.kernel, o.sigma);
    const std::vector<float> h = height_plane(height, o.channel);
    float hmax = 0;
    for (float v : h) {
        if (!std::isfinite(v)) throw Error("non-finite height values (repair them first, e.g. oiiotool --fixnan)");
        hmax = std::max(hmax, std::abs(v));
    }
    // Slopes whose squares overflow float need the scaled normalization (heights near 1e38).
    const bool safe = double(hmax) * std::abs(strength(o, w)) > 1e18;
    // Quantization: the storage if integer, else the file's type (read as float).
    const DataType in_type = is_integer(height.storage()) ? height.storage() : height.spec().original_type;
    const double tilt = quantization_tilt_degrees(o, w, in_type);
    if (tilt > o.facet_warning_degrees)
        res.warnings.push_back(fmt::format(
            "{}-bit heights at strength {:g}: one quantization step tilts the normal by {:.2f} deg (> {:g}), "
            "expect visible facets; use 16-bit or float heights, a gaussian kernel, or a lower strength",
            in_type == DataType::uint8 ? 8 : in_type == DataType::uint16 ? 16 : 32, res.strength, tilt,
            o.facet_warning_degrees));

    const bool normal = o.output == NormalOutput::normal;
    const int nc = o.output == NormalOutput::bumpslopes ? 6 : o.output == NormalOutput::derivative ? 2
                   : o.encoding == NormalEncoding::xy                                            ? 2 : 3;
    const bool unsigned_enc = o.encoding == NormalEncoding::unorm || o.encoding == NormalEncoding::xy;
    DataType type = DataType::float32;
    if (normal && unsigned_enc) type = in_type == DataType::uint8 ? DataType::uint8 : DataType::uint16;
    if (normal && o.encoding == NormalEncoding::snorm) type = DataType::half;
    if (o.type) type = *o.type;
    ImageSpec spec;
    spec.width = w;
    spec.height = hgt;
    spec.channels = nc;
    spec.colorspace = ColorSpace::raw;
    spec.original_type = type;
    spec.data_window = height.spec().data_window;
    spec.display_window = height.spec().display_window;
    if (o.output == NormalOutput::bumpslopes)
        spec.channel_names = {"b0_h", "b1_dhds", "b2_dhdt", "b3_dhds2", "b4_dhdt2", "b5_dh2dsdt"};
    else if (o.output == NormalOutput::derivative)
        spec.channel_names = {"dhdu", "dhdv"};
    else
        spec.channel_names = nc == 2 ? std::vector<std::string>{"R", "G"} : std::vector<std::string>{"R", "G", "B"};
    spec.metadata["wrapmodes"] = to_string(res.wrap);
    if (normal) {
        spec.metadata["parvo:normal_encoding"] = std::string(to_string(o.encoding));
        spec.metadata["parvo:normal_convention"] = std::string(to_string(o.convention));
    }
    res.image = Image(spec, type);
    res.image.spec().alpha_channel = -1;

    const float st = float(res.strength);
    const float vsign = o.convention == NormalConvention::gl ? 1.f : -1.f;  // rows run down; gl's v runs up
    for_rows(h.data(), w, hgt, k, res.wrap, [&](int y, const float* gx, const float* gy) {
        thread_local std::vector<float> out;
        out.resize(std::size_t(w) * nc);
        float* p = out.data();
        const float* hr = h.data() + std::size_t(y) * w;
        if (o.output == NormalOutput::bumpslopes) {
            for (int x = 0; x < w; ++x) {
                const float a = st * gx[x], b = st * gy[x];
                p[6 * x] = hr[x], p[6 * x + 1] = a, p[6 * x + 2] = b;
                p[6 * x + 3] = a * a, p[6 * x + 4] = b * b, p[6 * x + 5] = a * b;
            }
        } else if (o.output == NormalOutput::derivative) {
            for (int x = 0; x < w; ++x) p[2 * x] = st * gx[x], p[2 * x + 1] = -vsign * st * gy[x];
        } else {
            const float off = unsigned_enc ? 0.5f : 0.f, mul = unsigned_enc ? 0.5f : 1.f;
            for (int x = 0; x < w; ++x) {
                // n = (−∂h/∂u, −∂h/∂v, 1)/len; ∂h/∂v = −vsign·gy.
                float nx = -st * gx[x], ny = vsign * st * gy[x], nz = 1.f;
                if (safe) {
                    const float m = std::max({std::abs(nx), std::abs(ny), 1.f});
                    nx /= m, ny /= m, nz /= m;
                }
                const float inv = 1.f / std::sqrt(nx * nx + ny * ny + nz * nz);
                float* q = p + std::size_t(x) * nc;
                q[0] = nx * inv * mul + off;
                q[1] = ny * inv * mul + off;
                if (nc == 3) q[2] = nz * inv * mul + off;
            }
        }
        res.image.set_row(y, p);
    });
    return res;
}

}  // namespace parvo
