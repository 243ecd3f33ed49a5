// Colour (color.h): the sRGB curve, and decoding/encoding rows with premultiplied alpha.
#include <parvo/color.h>

#include <catch2/catch.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <vector>

using namespace parvo;

TEST_CASE("sRGB decode/encode round-trips all 256 codes", "[color]") {
    for (int i = 0; i < 256; ++i) {
        const double lin = srgb_to_linear(i / 255.0);
        const int back = int(std::lround(linear_to_srgb(lin) * 255.0));
        REQUIRE(back == i);
        REQUIRE(srgb8_to_linear_table()[i] == Approx(lin).epsilon(1e-6));
    }
    // The curve is continuous at its knee.
    CHECK(srgb_to_linear(0.04045) == Approx(0.04045 / 12.92));
}

TEST_CASE("float sRGB decode is the double curve rounded to float, for every float", "[color]") {
    // Exhaustive over the table-and-series range (0.04045, 1] and its edges; NaN, infinities,
    // negatives and values above 1 take pow directly.
    const std::uint32_t first = std::bit_cast<std::uint32_t>(0.0404f), last = std::bit_cast<std::uint32_t>(1.0f) + 64;
    const std::size_t wrong = tbb::parallel_reduce(
        tbb::blocked_range<std::uint32_t>(first, last), std::size_t(0),
        [](const tbb::blocked_range<std::uint32_t>& r, std::size_t n) {
            for (std::uint32_t b = r.begin(); b != r.end(); ++b) {
                const float v = std::bit_cast<float>(b);
                n += std::bit_cast<std::uint32_t>(srgb_to_linear(v)) != std::bit_cast<std::uint32_t>(float(srgb_to_linear(double(v))));
            }
            return n;
        },
        std::plus<>());
    CHECK(wrong == 0);
    std::vector<float> row;
    for (std::uint32_t b = first; b < last; b += 9973) row.push_back(std::bit_cast<float>(b));
    std::vector<float> out(row.size());
    srgb_to_linear(row.data(), out.data(), row.size());
    srgb_to_linear(row.data(), row.data(), row.size());  // in place
    for (std::size_t i = 0; i < row.size(); ++i) REQUIRE((out[i] == row[i] && out[i] == srgb_to_linear(std::bit_cast<float>(first + std::uint32_t(i) * 9973))));
    for (float v : {-0.5f, 0.0f, 0.04045f, 2.0f, std::numeric_limits<float>::infinity()})
        CHECK(srgb_to_linear(v) == float(srgb_to_linear(double(v))));
    CHECK(std::isnan(srgb_to_linear(std::numeric_limits<float>::quiet_NaN())));
}

TEST_CASE("premultiply and encode invert each other, alpha untouched", "[color]") {
    ImageSpec s;
    s.channels = 4;
    s.alpha_channel = 3;
    s.colorspace = ColorSpace::srgb;
    float px[4] = {0.5f, 0.25f, 1.0f, 0.5f};
    decode_row(s, px, 1);
    CHECK(px[3] == 0.5f);
    CHECK(px[0] == Approx(srgb_to_linear(0.5f) * 0.5f));
    encode_row(s, px, 1);
    CHECK(px[0] == Approx(0.5f).epsilon(1e-5));
    CHECK(px[1] == Approx(0.25f).epsilon(1e-5));
    s.colorspace = ColorSpace::raw;
    float h[4] = {0.5f, 0.5f, 0.5f, 0.0f};
    decode_row(s, h, 1);
    CHECK(h[0] == 0.5f);  // raw data: no premultiply by a zero "alpha"
}

// The count of thresholds (c + 0.5) / 255 on the curve, as floats, at or below v: the exact code.
static int brute_srgb8(float v) {
    int k = 0;
    for (int c = 0; c < 255; ++c) k += v >= float(srgb_to_linear((c + 0.5) / 255.0));
    return k;
}

TEST_CASE("8-bit sRGB encoding picks the exact code, at every threshold and across the range", "[color]") {
    std::vector<float> v = {0.f, -0.f, -1.f, 1.f, 2.f, INFINITY, -INFINITY, NAN, 1e-30f, 1e30f};
    for (int c = 0; c < 255; ++c) {  // the floats around each threshold
        float t = float(srgb_to_linear((c + 0.5) / 255.0));
        for (int i = 0; i < 8; ++i) t = std::nextafter(t, 0.f);
        for (int i = 0; i < 16; ++i, t = std::nextafter(t, 2.f)) v.push_back(t);
    }
    for (uint32_t b = 0x37000000u; b < 0x3f810000u; b += 4099u) {  // 7.6e-6 .. 1.008, every 4099th float
        float f;
        std::memcpy(&f, &b, 4);
        v.push_back(f);
    }
    Image img(int(v.size()), 1, 1, DataType::uint8);
    img.spec().colorspace = ColorSpace::srgb;
    store_encoded_row(img, 0, v.data());
    int wrong = 0;
    for (std::size_t i = 0; i < v.size(); ++i) wrong += img.row<uint8_t>(0)[i] != (v[i] != v[i] ? 0 : brute_srgb8(v[i]));
    CHECK(wrong == 0);
}
