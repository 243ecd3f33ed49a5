// Rows of an image to linear premultiplied float and back (color.h): the working form of
// every filter, and its exact 8-bit sRGB encoding.
#include <parvo/color.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace parvo {

namespace {
template <class T>
void load_linear_row_impl(const Image& src, int y, T* out) {
    const ImageSpec& s = src.spec();
    const std::size_t n = std::size_t(src.width()) * src.channels();
    if (src.storage() == DataType::uint8 && s.colorspace == ColorSpace::srgb) {
        const float* lut = srgb8_to_linear_table();
        const uint8_t* p = src.row<uint8_t>(y);
        const int nc = s.channels, a = s.alpha_channel;
        if (a < 0) {
            for (std::size_t i = 0; i < n; ++i) out[i] = T(lut[p[i]]);
            return;
        }
        const bool premultiply = !s.alpha_premultiplied;
        for (std::size_t i = 0; i < n; i += nc) {
            const T al = T(p[i + a] * (1.0 / 255.0));
            for (int c = 0; c < nc; ++c) out[i + c] = c == a ? al : premultiply ? T(lut[p[i + c]]) * al : T(lut[p[i + c]]);
        }
        return;
    }
    if constexpr (std::is_same_v<T, float>) {  // decoded in place: no row copy (direct filters load rows once per level)
        src.get_row(y, out);
        decode_row(s, out, src.width());
        return;
    }
    std::vector<float> tmp(n);
    src.get_row(y, tmp.data());
    decode_row(s, tmp.data(), src.width());
    std::copy(tmp.begin(), tmp.end(), out);
}
}  // namespace

void load_linear_row(const Image& src, int y, float* out) { load_linear_row_impl(src, y, out); }
void load_linear_row(const Image& src, int y, double* out) {
    if (is_integer(src.storage()) || src.spec().colorspace != ColorSpace::linear || src.spec().alpha_channel >= 0) {
        load_linear_row_impl(src, y, out);
        return;
    }
    src.get_row(y, out);  // float data stays exact in double
}

namespace {
// Exact linear -> 8-bit sRGB: code c when T[c-1] <= v < T[c], i.e. the count of thresholds
// T[c] = srgb_to_linear((c + 0.5) / 255) <= v. A table on v's exponent and top 7 mantissa bits
// gives the count at its bucket's lowest value; within a bucket the code moves by at most one
// (the curve is steepest at 0.0031: 3300 codes per unit, buckets there 3e-5 wide), so one or two
// compares finish it. An 8-step binary search was 14% of an 8192² sRGB mkmip's CPU time.
struct Srgb8Encoder {
    std::array<float, 255> th{};
    std::vector<uint8_t> start;
    uint32_t first = 0;  // bucket of th[0]
    Srgb8Encoder() {
        for (int c = 0; c < 255; ++c) th[c] = float(srgb_to_linear((c + 0.5) / 255.0));
        first = std::bit_cast<uint32_t>(th[0]) >> 16;
        const uint32_t last = std::bit_cast<uint32_t>(th[254]) >> 16;
        for (uint32_t b = first; b <= last; ++b) {
            const float lo = std::bit_cast<float>(b << 16);
            start.push_back(uint8_t(std::upper_bound(th.begin(), th.end(), lo) - th.begin()));
        }
    }
    uint8_t operator()(float v) const {
        if (!(v >= th[0])) return 0;  // NaN and negatives too
        if (v >= th[254]) return 255;
        int k = start[(std::bit_cast<uint32_t>(v) >> 16) - first];
        while (v >= th[std::size_t(k)]) ++k;  // stops by th[254] > v
        return uint8_t(k);
    }
};
const Srgb8Encoder& srgb8_encoder() {
    static const Srgb8Encoder e;
    return e;
}
}  // namespace

void store_encoded_row(Image& dst, int y, const float* row, float alpha_scale) {
    const ImageSpec& s = dst.spec();
    const int nc = s.channels, a = s.alpha_channel, w = dst.width();
    const std::size_t n = std::size_t(w) * nc;
    const bool unpremul = a >= 0 && !s.alpha_premultiplied && s.colorspace != ColorSpace::raw;
    std::vector<float> tmp;  // a copy only where the row is changed before encoding
    if (unpremul || alpha_scale != 1.f || s.colorspace != ColorSpace::srgb || dst.storage() != DataType::uint8) {
        tmp.assign(row, row + n);
        row = tmp.data();
    }
    if (unpremul || alpha_scale != 1.f) {
        for (int x = 0; x < w; ++x) {
            float* p = tmp.data() + std::size_t(x) * nc;
            const float al = p[a];
            if (unpremul)
                for (int c = 0; c < nc; ++c)
                    if (c != a) p[c] = al > 0.f ? p[c] / al : 0.f;
            p[a] = std::clamp(al * alpha_scale, 0.f, 1.f);
            if (!unpremul && alpha_scale != 1.f && al > 0.f)  // premultiplied: colour follows alpha
                for (int c = 0; c < nc; ++c)
                    if (c != a) p[c] *= p[a] / al;
        }
    }
    if (s.colorspace == ColorSpace::srgb && dst.storage() == DataType::uint8) {
        const Srgb8Encoder& code = srgb8_encoder();
        uint8_t* o = dst.row<uint8_t>(y);
        for (std::size_t i = 0; i < n; i += nc)
            for (int c = 0; c < nc; ++c) {
                const float v = row[i + c];
                o[i + c] = c == a ? uint8_t(std::clamp(v, 0.f, 1.f) * 255.f + 0.5f) : code(v);
            }
        return;
    }
    if (s.colorspace == ColorSpace::srgb)
        for (std::size_t i = 0; i < n; ++i)
            if (int(i % nc) != a) tmp[i] = linear_to_srgb(std::max(tmp[i], 0.f));
    dst.set_row(y, tmp.data());
}

}  // namespace parvo
