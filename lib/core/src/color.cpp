#include <parvo/color.h>

#include <array>
#include <cmath>

namespace parvo {

double srgb_to_linear(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}
double linear_to_srgb(double v) {
    return v <= 0.0031308 ? v * 12.92 : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}
float srgb_to_linear(float v) { return float(srgb_to_linear(double(v))); }
float linear_to_srgb(float v) { return float(linear_to_srgb(double(v))); }

const float* srgb8_to_linear_table() {
    static const auto table = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) t[i] = float(srgb_to_linear(i / 255.0));
        return t;
    }();
    return table.data();
}

bool is_color_channel(const ImageSpec& spec, int c) {
    return spec.colorspace == ColorSpace::srgb && c != spec.alpha_channel;
}

void decode_row(const ImageSpec& spec, float* row, int width, bool premultiply) {
    const int nc = spec.channels, a = spec.alpha_channel;
    const bool srgb = spec.colorspace == ColorSpace::srgb;
    const bool premul = premultiply && a >= 0 && !spec.alpha_premultiplied && spec.colorspace != ColorSpace::raw;
    if (!srgb && !premul) return;  // raw data, or linear premultiplied: 13 loads a pyramid, no work
    for (int x = 0; x < width; ++x) {
        float* p = row + std::size_t(x) * nc;
        for (int c = 0; c < nc; ++c) {
            if (c == a) continue;
            if (srgb) p[c] = srgb_to_linear(p[c]);
            if (premul) p[c] *= p[a];
        }
    }
}

void encode_row(const ImageSpec& spec, float* row, int width, bool unpremultiply) {
    const int nc = spec.channels, a = spec.alpha_channel;
    const bool srgb = spec.colorspace == ColorSpace::srgb;
    const bool premul = unpremultiply && a >= 0 && !spec.alpha_premultiplied && spec.colorspace != ColorSpace::raw;
    if (!srgb && !premul) return;
    for (int x = 0; x < width; ++x) {
        float* p = row + std::size_t(x) * nc;
        const float inv = premul && p[a] > 0.f ? 1.f / p[a] : 1.f;
        for (int c = 0; c < nc; ++c) {
            if (c == a) continue;
            if (premul) p[c] = p[a] > 0.f ? p[c] * inv : 0.f;
            if (srgb) p[c] = linear_to_srgb(std::max(p[c], 0.f));
        }
    }
}

namespace {
constexpr double kRangeX1 = 0.18, kRangeA = -0.54576885700225830078, kRangeB = 0.18351669609546661377,
                 kRangeC = 284.3577880859375;

template <class T> void range_row_t(const ImageSpec& spec, T* row, int width, bool expand) {
    const int nc = spec.channels;
    for (int x = 0; x < width; ++x)
        for (int c = 0; c < nc; ++c)
            if (c != spec.alpha_channel) {
                T& v = row[std::size_t(x) * nc + c];
                v = T(expand ? range_expand(double(v)) : range_compress(double(v)));
            }
}
}  // namespace

double range_compress(double x) {
    const double a = std::abs(x);
    return a <= kRangeX1 ? x : std::copysign(kRangeA + kRangeB * std::log(kRangeC * a + 1), x);
}

double range_expand(double y) {
    const double a = std::abs(y);
    if (a <= kRangeX1) return y;
    return std::copysign((std::exp((a - kRangeA) / kRangeB) - 1) / kRangeC, y);  // the branch beyond x1
}

void range_row(const ImageSpec& spec, float* row, int width, bool expand) { range_row_t(spec, row, width, expand); }
void range_row(const ImageSpec& spec, double* row, int width, bool expand) { range_row_t(spec, row, width, expand); }

}  // namespace parvo
