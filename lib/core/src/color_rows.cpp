// Rows of an image to linear premultiplied float and back (color.h): the working form of
// every filter, and its exact 8-bit sRGB encoding.
#include <parvo/color.h>

#include <algorithm>
#include <array>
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
// Thresholds for exact linear -> 8-bit sRGB: code c when T[c-1] <= v < T[c].
const std::array<float, 255>& srgb8_thresholds() {
    static const auto t = [] {
        std::array<float, 255> a{};
        for (int c = 0; c < 255; ++c) a[c] = float(srgb_to_linear((c + 0.5) / 255.0));
        return a;
    }();
    return t;
}
}  // namespace

void store_encoded_row(Image& dst, int y, const float* row, float alpha_scale) {
    const ImageSpec& s = dst.spec();
    const int nc = s.channels, a = s.alpha_channel, w = dst.width();
    const std::size_t n = std::size_t(w) * nc;
    std::vector<float> tmp(row, row + n);
    const bool unpremul = a >= 0 && !s.alpha_premultiplied && s.colorspace != ColorSpace::raw;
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
        const float* th = srgb8_thresholds().data();
        uint8_t* o = dst.row<uint8_t>(y);
        for (std::size_t i = 0; i < n; i += nc)
            for (int c = 0; c < nc; ++c) {
                const float v = tmp[i + c];
                if (c == a) {
                    o[i + c] = uint8_t(std::clamp(v, 0.f, 1.f) * 255.f + 0.5f);
                    continue;
                }
                // Branchless binary search: the count of thresholds <= v (NaN compares false: 0).
                int k = 0;
                for (int step = 128; step > 0; step >>= 1) k += v >= th[k + step - 1] ? step : 0;
                o[i + c] = uint8_t(k);
            }
        return;
    }
    if (s.colorspace == ColorSpace::srgb)
        for (std::size_t i = 0; i < n; ++i)
            if (int(i % nc) != a) tmp[i] = linear_to_srgb(std::max(tmp[i], 0.f));
    dst.set_row(y, tmp.data());
}

}  // namespace parvo
