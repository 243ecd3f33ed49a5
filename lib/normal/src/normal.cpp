// Height → normal: separable derivative kernels with unit ramp gain, edges per axis, encodings.
#include <parvo/normal.h>
#include <parvo/normal_stream.h>

#include "normal_internal.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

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

// Height row yy of a whole plane (the in-memory path); a streamed plane's rows come from a
// window (height_to_normal_rows).
struct Plane {
    const float* h;
    int w;
    const float* operator()(int yy) const { return h + std::size_t(yy) * w; }
};
using RowFn = std::function<const float*(int)>;

// One output row of both slopes. `vs`/`vd` are scratch rows of w + 2r floats.
template <class Rows>
void gradient_row(const Rows& h, int w, int hgt, int y, const DerivativeTaps& k, const std::vector<float>& d,
                  const std::vector<float>& s, Wrap wrap, const float* zero, float* __restrict vs, float* __restrict vd,
                  float* __restrict gx, float* __restrict gy) {
    const int r = k.radius, n = 2 * r + 1;
    auto edges = [&] {
        for (int p = 1; p <= r; ++p) {  // horizontal edges
            const int lo = wrap_index(-p, w, wrap.s), hi = wrap_index(w - 1 + p, w, wrap.s);
            vs[r - p] = lo < 0 ? 0.f : vs[r + lo];
            vd[r - p] = lo < 0 ? 0.f : vd[r + lo];
            vs[r + w - 1 + p] = hi < 0 ? 0.f : vs[r + hi];
            vd[r + w - 1 + p] = hi < 0 ? 0.f : vd[r + hi];
        }
    };
    if (r == 1) {  // the 3×3 kernels: one pass each way, same sums in the same order as below
        auto row = [&](int i) {
            const int yy = wrap_index(y + i - 1, hgt, wrap.t);
            return yy < 0 ? zero : h(yy);
        };
        const float* __restrict a = row(0);
        const float* __restrict b = row(1);
        const float* __restrict c = row(2);
        const float s0 = s[0], s1 = s[1], s2 = s[2], d0 = d[0], d1 = d[1], d2 = d[2];
        for (int x = 0; x < w; ++x) {
            vs[x + 1] = s0 * a[x] + s1 * b[x] + s2 * c[x];
            vd[x + 1] = d0 * a[x] + d1 * b[x] + d2 * c[x];
        }
        edges();
        for (int x = 0; x < w; ++x) {
            gx[x] = d0 * vs[x] + d1 * vs[x + 1] + d2 * vs[x + 2];
            gy[x] = s0 * vd[x] + s1 * vd[x + 1] + s2 * vd[x + 2];
        }
        return;
    }
    std::fill(vs, vs + w + 2 * r, 0.f);
    std::fill(vd, vd + w + 2 * r, 0.f);
    float* ps = vs + r;
    float* pd = vd + r;
    for (int i = 0; i < n; ++i) {  // vertical pass: smoothing for ∂x, derivative for ∂y
        const int yy = wrap_index(y + i - r, hgt, wrap.t);
        if (yy < 0) continue;  // black: zero height beyond the edge
        const float* src = h(yy);
        const float a = s[i], b = d[i];
        for (int x = 0; x < w; ++x) {
            ps[x] += a * src[x];
            pd[x] += b * src[x];
        }
    }
    edges();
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

template <class Rows, class Fn>
void for_rows(const Rows& h, int w, int hgt, int y0, int y1, const DerivativeTaps& k, Wrap wrap, Fn&& fn) {
    const auto d = to_float(k.d), s = to_float(k.s);
    tbb::parallel_for(tbb::blocked_range<int>(y0, y1, 8), [&](const tbb::blocked_range<int>& rr) {
        std::vector<float> vs(w + 2 * k.radius), vd(w + 2 * k.radius), gx(w), gy(w), zero(w);
        for (int y = rr.begin(); y < rr.end(); ++y) {
            gradient_row(h, w, hgt, y, k, d, s, wrap, zero.data(), vs.data(), vd.data(), gx.data(), gy.data());
            fn(y, gx.data(), gy.data());
        }
    });
}

Wrap wrap_of(const ImageSpec& spec, const NormalOptions& o) {
    if (o.wrap) return *o.wrap;
    auto it = spec.metadata.find("wrapmodes");
    if (it != spec.metadata.end()) {
        try {
            return parse_wrap(it->second);
        } catch (const UsageError&) {  // unknown names in a file: fall back, don't fail
        }
    }
    return Wrap{};
}

}  // namespace

void height_gradient(const float* h, int w, int hgt, const DerivativeTaps& k, Wrap wrap, float* gx, float* gy) {
    for_rows(Plane{h, w}, w, hgt, 0, hgt, k, wrap, [&](int y, const float* rx, const float* ry) {
        std::copy(rx, rx + w, gx + std::size_t(y) * w);
        std::copy(ry, ry + w, gy + std::size_t(y) * w);
    });
}

namespace {

int output_channels(const NormalOptions& o) {
    if (o.output == NormalOutput::bumpslopes) return 6;
    if (o.output == NormalOutput::derivative || o.encoding == NormalEncoding::xy) return 2;
    return 3;
}

bool unsigned_encoding(const NormalOptions& o) {
    return o.output == NormalOutput::normal && (o.encoding == NormalEncoding::unorm || o.encoding == NormalEncoding::xy);
}

// Slopes of a row into output values: bump slopes, derivatives or encoded normals.
struct SlopeEncoder {
    int w, nc;
    NormalOutput output;
    float st, vsign, off, mul;  // strength, v sign (rows run down; gl's v runs up), encoding

    // Normals of one row: n = (−∂h/∂u, −∂h/∂v, 1)/len with ∂h/∂v = −vsign·gy, interleaved.
    void normals(const float* __restrict gx, const float* __restrict gy, float* __restrict p) const {
        // Locals: stores through float pointers can't alias them, so loops vectorize.
        const float st = this->st, vsign = this->vsign, off = this->off, mul = this->mul;
        const int w = this->w;
        float big = 0;  // slopes whose squares overflow float need the scaled normalization
        for (int x = 0; x < w; ++x) big = std::max(big, std::max(std::abs(gx[x]), std::abs(gy[x])));
        const bool safe = double(big) * std::abs(st) > 1e18;
        thread_local std::vector<float> tmp;
        tmp.resize(3 * std::size_t(w));
        float* __restrict tx = tmp.data();
        float* __restrict ty = tx + w;
        float* __restrict tz = ty + w;
        if (!safe) {  // the same operations as normal_row3 (normal_kernels.cpp)
            for (int x = 0; x < w; ++x) {
                const float nx = -st * gx[x], ny = vsign * st * gy[x];
                const float inv = mul / std::sqrt(nx * nx + ny * ny + 1.f);
                tx[x] = nx * inv + off, ty[x] = ny * inv + off, tz[x] = inv + off;
            }
        } else {
            for (int x = 0; x < w; ++x) {
                float nx = -st * gx[x], ny = vsign * st * gy[x];
                const float m = std::max({std::abs(nx), std::abs(ny), 1.f}), nz = 1.f / m;
                nx /= m, ny /= m;
                const float inv = mul / std::sqrt(nx * nx + ny * ny + nz * nz);
                tx[x] = nx * inv + off, ty[x] = ny * inv + off, tz[x] = nz * inv + off;
            }
        }
        if (nc == 3)
            for (int x = 0; x < w; ++x) p[3 * x] = tx[x], p[3 * x + 1] = ty[x], p[3 * x + 2] = tz[x];
        else
            for (int x = 0; x < w; ++x) p[2 * x] = tx[x], p[2 * x + 1] = ty[x];
    }

    // Row y's slopes into p (w·nc floats); hr is its heights.
    void operator()(const float* hr, const float* __restrict gx, const float* __restrict gy, float* __restrict p) const {
        const float st = this->st, vsign = this->vsign;
        const int w = this->w;
        if (output == NormalOutput::bumpslopes) {
            for (int x = 0; x < w; ++x) {
                const float a = st * gx[x], b = st * gy[x];
                p[6 * x] = hr[x], p[6 * x + 1] = a, p[6 * x + 2] = b;
                p[6 * x + 3] = a * a, p[6 * x + 4] = b * b, p[6 * x + 5] = a * b;
            }
        } else if (output == NormalOutput::derivative) {
            for (int x = 0; x < w; ++x) p[2 * x] = st * gx[x], p[2 * x + 1] = -vsign * st * gy[x];
        } else {
            normals(gx, gy, p);
        }
    }
};

SlopeEncoder slope_encoder(int w, int nc, const NormalOptions& o) {
    const bool unsig = unsigned_encoding(o);
    return {w, nc, o.output, float(strength(o, w)), o.convention == NormalConvention::gl ? 1.f : -1.f,
            unsig ? 0.5f : 0.f, unsig ? 0.5f : 1.f};
}

// As Image::set_row: clamp, round half up.
template <class T> void quantize(const float* __restrict p, std::size_t m, T* __restrict q, float scale) {
    for (std::size_t i = 0; i < m; ++i) q[i] = decltype(+q[0])(std::min(std::max(p[i], 0.f), 1.f) * scale + 0.5f);
}

// Output rows: float ones written in place, others through a row buffer per thread. `out`
// holds rows from y0 on (a band when streaming).
struct RowStore {
    Image& out;
    std::size_t m;  // floats per row
    int y0 = 0;
    bool direct = out.storage() == DataType::float32;
    float* row(int y) const {
        thread_local std::vector<float> buf;
        if (!direct) buf.resize(m);
        return direct ? out.row<float>(y - y0) : buf.data();
    }
    void operator()(int y, const float* __restrict p) const {
        if (out.storage() == DataType::uint8)
            quantize(p, m, out.row<uint8_t>(y - y0), 255.f);
        else if (out.storage() == DataType::uint16)
            quantize(p, m, out.row<uint16_t>(y - y0), 65535.f);
        else if (!direct)
            out.set_row(y - y0, p);
    }
};

// 3×3 normals: the fused row kernel, or the generic path for rows with huge slopes.
template <class Rows>
void fused_normals(const Rows& h, int w, int hgt, int y0, int y1, const DerivativeTaps& k, Wrap wrap,
                   const SlopeEncoder& encode, const RowStore& store) {
    const auto d = to_float(k.d), s = to_float(k.s);
    const detail::NormalRow3 kr{s[0], s[1], s[2], d[0], d[1], d[2], encode.st, encode.vsign, encode.off, encode.mul,
                                wrap_index(-1, w, wrap.s), wrap_index(w, w, wrap.s), encode.nc};
    tbb::parallel_for(tbb::blocked_range<int>(y0, y1, 8), [&](const tbb::blocked_range<int>& rr) {
        std::vector<float> vs(w + 2), vd(w + 2), gx, gy, zero(w);
        for (int y = rr.begin(); y < rr.end(); ++y) {
            auto row = [&](int i) {
                const int yy = wrap_index(y + i, hgt, wrap.t);
                return yy < 0 ? zero.data() : h(yy);
            };
            float* p = store.row(y);
            if (!detail::normal_row3(kr, row(-1), row(0), row(1), w, vs.data(), vd.data(), p)) {
                gx.resize(w), gy.resize(w);
                gradient_row(h, w, hgt, y, k, d, s, wrap, zero.data(), vs.data(), vd.data(), gx.data(), gy.data());
                encode(h(y), gx.data(), gy.data(), p);
            }
            store(y, p);
        }
    });
}

// Output rows [y0, y1) into `out` (which holds rows from y0 on).
template <class Rows>
void normal_rows(const Rows& h, int w, int hgt, int y0, int y1, const NormalOptions& o, Wrap wrap, Image& out) {
    const int nc = output_channels(o);
    if (out.width() != w || out.height() < y1 - y0 || out.channels() != nc)
        throw Error("height_to_normal: output image has the wrong shape");
    const DerivativeTaps k = derivative_taps(o.kernel, o.sigma);
    const SlopeEncoder encode = slope_encoder(w, nc, o);
    const RowStore store{out, std::size_t(w) * nc, y0};
    if (k.radius == 1 && o.output == NormalOutput::normal)
        return fused_normals(h, w, hgt, y0, y1, k, wrap, encode, store);
    for_rows(h, w, hgt, y0, y1, k, wrap, [&](int y, const float* gx, const float* gy) {
        float* p = store.row(y);
        encode(h(y), gx, gy, p);
        store(y, p);
    });
}

}  // namespace

void height_to_normal(const float* h, int w, int hgt, const NormalOptions& o, Wrap wrap, Image& out) {
    if (out.height() != hgt) throw Error("height_to_normal: output image has the wrong shape");
    normal_rows(Plane{h, w}, w, hgt, 0, hgt, o, wrap, out);
}

void height_to_normal_rows(const std::function<const float*(int)>& rows, int w, int hgt, int y0, int y1,
                           const NormalOptions& o, Wrap wrap, Image& out) {
    normal_rows(rows, w, hgt, y0, y1, o, wrap, out);
}

NonfiniteHeights count_nonfinite_heights(const float* h, int w, int hgt, int y0) {
    const std::size_t n = std::size_t(w) * hgt;
    NonfiniteHeights r;
    std::size_t first = n;
    for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(h[i])) r.count++, first = std::min(first, i);
    if (r.count) r.x = int(first % std::size_t(w)), r.y = y0 + int(first / std::size_t(w));
    return r;
}

void NonfiniteHeights::add(const NonfiniteHeights& later) {
    if (later.count && !count) x = later.x, y = later.y;
    count += later.count;
}

void NonfiniteHeights::check() const {
    if (count)
        throw Error(fmt::format("{} non-finite height value{} (first at x={}, y={}); a repair mode (black or box3) "
                                "would replace them",
                                count, count == 1 ? "" : "s", x, y),
                    Remedy::repair_nonfinite);
}

void check_finite_heights(const float* h, int w, int hgt) { count_nonfinite_heights(h, w, hgt, 0).check(); }

NormalPlan plan_normals(const ImageSpec& height, DataType storage, const NormalOptions& o) {
    if (height.width <= 0 || height.height <= 0) throw Error("empty height image");
    for (double v : {o.height_range, o.scale, o.texel_size, o.tile_size})
        if (!std::isfinite(v)) throw UsageError("height range, scale, texel and tile size must be finite");
    if (o.texel_size < 0 || o.tile_size < 0) throw UsageError("texel and tile size must be positive");
    if (o.texel_size > 0 && o.tile_size > 0) throw UsageError("give a texel size or a tile size, not both");
    const int w = height.width;
    NormalPlan res;
    res.wrap = wrap_of(height, o);
    res.strength = strength(o, w);
    res.radius = derivative_taps(o.kernel, o.sigma).radius;  // validates sigma before any work
    // Quantization: the storage if integer, else the file's type (read as float).
    const DataType in_type = is_integer(storage) ? storage : height.original_type;
    const double tilt = quantization_tilt_degrees(o, w, in_type);
    if (tilt > o.facet_warning_degrees)
        res.warnings.push_back(fmt::format(
            "{}-bit heights at strength {:g}: one quantization step tilts the normal by {:.2f} deg (> {:g}), "
            "expect visible facets; use 16-bit or float heights, a gaussian kernel, or a lower strength",
            in_type == DataType::uint8 ? 8 : in_type == DataType::uint16 ? 16 : 32, res.strength, tilt,
            o.facet_warning_degrees));
    const bool normal = o.output == NormalOutput::normal;
    res.type = DataType::float32;
    if (unsigned_encoding(o)) res.type = in_type == DataType::uint8 ? DataType::uint8 : DataType::uint16;
    if (normal && o.encoding == NormalEncoding::snorm) res.type = DataType::half;
    if (o.type) res.type = *o.type;
    ImageSpec& spec = res.spec;
    spec.width = w;
    spec.height = height.height;
    spec.channels = output_channels(o);
    spec.colorspace = ColorSpace::raw;
    spec.original_type = res.type;
    spec.data_window = height.data_window;
    spec.display_window = height.display_window;
    if (o.output == NormalOutput::bumpslopes)
        spec.channel_names = {"b0_h", "b1_dhds", "b2_dhdt", "b3_dhds2", "b4_dhdt2", "b5_dh2dsdt"};
    else if (o.output == NormalOutput::derivative)
        spec.channel_names = {"dhdu", "dhdv"};
    else
        spec.channel_names = default_channel_names(3);
    if (spec.channels == 2) spec.channel_names.resize(2);
    spec.metadata["wrapmodes"] = to_string(res.wrap);
    if (normal) {
        spec.metadata["parvo:normal_encoding"] = std::string(to_string(o.encoding));
        spec.metadata["parvo:normal_convention"] = std::string(to_string(o.convention));
    }
    spec.alpha_channel = -1;
    return res;
}

NormalResult height_to_normal(const Image& height, const NormalOptions& o) {
    if (height.empty()) throw Error("empty height image");
    NormalPlan plan = plan_normals(height.spec(), height.storage(), o);
    const int w = height.width(), hgt = height.height();
    // A one-channel float image is its own height plane (no copy).
    std::vector<float> plane;
    const bool in_place = height.storage() == DataType::float32 && height.channels() == 1 &&
                          o.channel != HeightChannel::g && o.channel != HeightChannel::b && o.channel != HeightChannel::a;
    if (!in_place) plane = height_plane(height, o.channel);
    const float* h = in_place ? height.row<float>(0) : plane.data();
    check_finite_heights(h, w, hgt);
    NormalResult res;
    res.wrap = plan.wrap;
    res.strength = plan.strength;
    res.warnings = std::move(plan.warnings);
    res.image = Image(plan.spec, plan.type, Uninitialized{});  // normal_rows writes every texel, in parallel
    res.image.spec().alpha_channel = -1;
    height_to_normal(h, w, hgt, o, res.wrap, res.image);
    return res;
}

}  // namespace parvo
