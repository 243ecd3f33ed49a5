#include <parvo/color.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

namespace parvo {

double srgb_to_linear(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}
double linear_to_srgb(double v) {
    return v <= 0.0031308 ? v * 12.92 : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

namespace {

// u^2.4 for u in [2^-4, 2): a point u0 at the middle of each 1/256 of a binade, with 1/u0 and
// u0^2.4 (std::pow), so u^2.4 = u0^2.4 (1 + t)^2.4 with t = (u - u0) / u0, |t| <= 2^-9.
struct PowTable {
    static constexpr int kBits = 8, kLowExp = 1023 - 4, kBinades = 5;
    double u0[kBinades << kBits], inv[kBinades << kBits], pow0[kBinades << kBits];
    PowTable() {
        for (int i = 0; i < (kBinades << kBits); ++i) {
            const std::uint64_t e = std::uint64_t(kLowExp + (i >> kBits)), m = std::uint64_t(i & ((1 << kBits) - 1));
            u0[i] = std::bit_cast<double>(e << 52 | m << (52 - kBits) | std::uint64_t(1) << (51 - kBits));
            inv[i] = 1.0 / u0[i];
            pow0[i] = std::pow(u0[i], 2.4);
        }
    }
};
const PowTable& pow_table() {  // on first use: other statics may decode before this file's exist
    static const PowTable t;
    return t;
}

// float(srgb_to_linear(double(v))) without a pow per value (it was 38% of a linear marble bake).
// (1 + t)^2.4 to t^3 is within 5e-13 (the t^4 term) of u^2.4, as std::pow is within an ulp:
// when every value within kSlack (2^-34, relative) of it rounds to the same float, that float is
// the pow result's too; otherwise (about 1 value in 500, near a float rounding boundary) pow
// decides. 1/1.055 as a product moves u by an ulp, far inside the slack.
inline float decode(float v, const PowTable& table) {
    const double d = v;
    if (!(d > 0.04045 && d <= 1.0)) return float(srgb_to_linear(d));
    constexpr double a = 2.4, c1 = a, c2 = c1 * (a - 1) / 2, c3 = c2 * (a - 2) / 3, kSlack = 0x1p-34;
    constexpr int kBits = PowTable::kBits;
    const double u = (d + 0.055) * (1 / 1.055);  // in (0.0905, 1]: binades 2^-4 .. 2^0
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(u);
    const int i = int((bits >> 52) - PowTable::kLowExp) << kBits | int(bits >> (52 - kBits) & ((1 << kBits) - 1));
    const double t = (u - table.u0[i]) * table.inv[i];
    const double r = table.pow0[i] * (1 + t * (c1 + t * (c2 + t * c3)));
    const float lo = float(r - r * kSlack), hi = float(r + r * kSlack);
    return lo == hi ? lo : float(srgb_to_linear(d));
}

}  // namespace

float srgb_to_linear(float v) { return decode(v, pow_table()); }
void srgb_to_linear(const float* in, float* out, std::size_t n) {
    const PowTable& table = pow_table();
    for (std::size_t i = 0; i < n; ++i) out[i] = decode(in[i], table);
}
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
    const PowTable& table = pow_table();
    for (int x = 0; x < width; ++x) {
        float* p = row + std::size_t(x) * nc;
        for (int c = 0; c < nc; ++c) {
            if (c == a) continue;
            if (srgb) p[c] = decode(p[c], table);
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
