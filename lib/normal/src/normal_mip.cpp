// Normal-map pyramids: average unit normals, renormalize, keep the lost length as roughness.
#include <parvo/normal.h>
#include <parvo/stopwatch.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace parvo {

NormalEncoding guess_encoding(const Image& img) {
    auto it = img.spec().metadata.find("parvo:normal_encoding");
    if (it != img.spec().metadata.end()) {
        try {
            return parse_enum<NormalEncoding>(it->second);
        } catch (const UsageError&) {
        }
    }
    if (img.channels() == 2) return NormalEncoding::xy;
    return is_integer(img.storage()) ? NormalEncoding::unorm : NormalEncoding::snorm;
}

std::vector<float> decode_normals(const Image& img, NormalEncoding e) {
    const int w = img.width(), h = img.height(), nc = img.channels();
    if (nc < (e == NormalEncoding::xy ? 2 : 3))
        throw Error("a normal map needs " + std::string(e == NormalEncoding::xy ? "2" : "3") + " channels, not " +
                    std::to_string(nc));
    std::vector<float> out(std::size_t(w) * h * 3);
    const bool unsig = e == NormalEncoding::unorm || e == NormalEncoding::xy;
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
        std::vector<float> row(std::size_t(w) * nc);
        for (int y = r.begin(); y < r.end(); ++y) {
            img.get_row(y, row.data());
            float* o = out.data() + std::size_t(y) * w * 3;
            for (int x = 0; x < w; ++x) {
                const float* c = row.data() + std::size_t(x) * nc;
                float n[3];
                for (int i = 0; i < 2; ++i) n[i] = unsig ? 2 * c[i] - 1 : c[i];
                n[2] = e == NormalEncoding::xy ? std::sqrt(std::max(0.f, 1 - n[0] * n[0] - n[1] * n[1]))
                                               : (unsig ? 2 * c[2] - 1 : c[2]);
                const double len = std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]);
                if (!(len > 1e-20) || !std::isfinite(len)) {  // zero or broken vectors: flat
                    o[3 * x] = 0, o[3 * x + 1] = 0, o[3 * x + 2] = 1;
                } else {
                    for (int i = 0; i < 3; ++i) o[3 * x + i] = float(n[i] / len);
                }
            }
        }
    });
    return out;
}

double roughness_from_length(double r, NormalRoughness m, double p) {
    r = std::clamp(r, 0.0, 1.0);
    switch (m) {
        case NormalRoughness::toksvig: return r / (r + p * (1 - r));  // 1/(1 + p·σ²), σ² = (1 − r)/r
        case NormalRoughness::vmf: {
            if (r >= 1) return 1e8;
            return std::min(1e8, (3 * r - r * r * r) / (1 - r * r));
        }
        case NormalRoughness::length: return r;
        case NormalRoughness::none: break;
    }
    return 0;
}

Pyramid build_normal_mip(const Image& normals, const NormalMipOptions& o) {
    if (normals.empty()) throw Error("empty normal map");
    if (o.roughness == NormalRoughness::toksvig && !(o.specular_power > 0 && std::isfinite(o.specular_power)))
        throw UsageError("specular power must be a positive finite number");
    const NormalEncoding enc = o.encoding ? *o.encoding : guess_encoding(normals);
    const int w = normals.width(), h = normals.height();
    Image dec(w, h, 3, DataType::float32);
    {
        const std::vector<float> v = decode_normals(normals, enc);
        std::copy(v.begin(), v.end(), dec.row<float>(0));
    }
    dec.spec().colorspace = ColorSpace::raw;
    dec.spec().alpha_channel = -1;
    PyramidOptions po = o.pyramid;
    po.storage = DataType::float32;
    po.coverage_alpha.reset();
    Pyramid avg = build_mip(std::move(dec), po);

    const bool with_r = o.roughness != NormalRoughness::none;
    const int base = enc == NormalEncoding::xy ? 2 : 3, nc = base + (with_r ? 1 : 0);
    const bool unsig = enc == NormalEncoding::unorm || enc == NormalEncoding::xy;
    const DataType type = o.roughness == NormalRoughness::vmf ? DataType::float32 : normals.storage();
    Pyramid out;
    out.first_level = avg.first_level, out.full_width = avg.full_width, out.full_height = avg.full_height;
    out.filter = avg.filter, out.rounding = avg.rounding, out.wrap = avg.wrap;
    out.seconds = avg.seconds;
    out.levels.resize(avg.levels.size());
    for (std::size_t k = 0; k < avg.levels.size(); ++k) {
        Stopwatch sw;
        const Image& a = avg.levels[k];
        ImageSpec spec = normals.spec();
        spec.width = a.width(), spec.height = a.height(), spec.channels = nc;
        spec.data_window = spec.display_window = Window{0, 0, a.width(), a.height()};
        spec.channel_names = default_channel_names(base);
        if (with_r) spec.channel_names.push_back(o.roughness == NormalRoughness::vmf       ? "kappa"
                                                 : o.roughness == NormalRoughness::toksvig ? "toksvig"
                                                                                           : "length");
        spec.alpha_channel = -1;
        spec.alpha_premultiplied = false;
        spec.colorspace = ColorSpace::raw;
        spec.original_type = type;
        spec.metadata["parvo:normal_encoding"] = std::string(to_string(enc));
        spec.metadata["parvo:normal_roughness"] = std::string(to_string(o.roughness));
        if (o.roughness == NormalRoughness::toksvig) spec.metadata["parvo:specular_power"] = std::to_string(o.specular_power);
        Image lv(spec, type);
        tbb::parallel_for(tbb::blocked_range<int>(0, a.height()), [&](const tbb::blocked_range<int>& rr) {
            std::vector<float> row(std::size_t(a.width()) * nc);
            for (int y = rr.begin(); y < rr.end(); ++y) {
                const float* src = a.row<float>(y);
                for (int x = 0; x < a.width(); ++x) {
                    const double n0 = src[3 * x], n1 = src[3 * x + 1], n2 = src[3 * x + 2];
                    const double r = std::sqrt(n0 * n0 + n1 * n1 + n2 * n2);
                    double n[3] = {0, 0, 1};
                    if (r > 1e-12)
                        for (int i = 0; i < 3; ++i) n[i] = src[3 * x + i] / r;
                    float* q = row.data() + std::size_t(x) * nc;
                    for (int i = 0; i < base; ++i) q[i] = float(unsig ? n[i] * 0.5 + 0.5 : n[i]);
                    if (with_r) q[base] = float(roughness_from_length(r, o.roughness, o.specular_power));
                }
                lv.set_row(y, row.data());
            }
        });
        out.levels[k] = std::move(lv);
        out.seconds[k] += sw.seconds();
    }
    return out;
}

}  // namespace parvo
