#include <parvo/repair.h>
#include <parvo/color.h>
#include <parvo/image.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using namespace parvo;

TEST_CASE("integer storage round-trips every code through float", "[image]") {
    Image a(256, 1, 1, DataType::uint8);
    for (int x = 0; x < 256; ++x) a.row<uint8_t>(0)[x] = uint8_t(x);
    std::vector<float> row(256);
    a.get_row(0, row.data());
    Image b(256, 1, 1, DataType::uint8);
    b.set_row(0, row.data());
    for (int x = 0; x < 256; ++x) REQUIRE(b.row<uint8_t>(0)[x] == x);

    Image c(65536, 1, 1, DataType::uint16);
    for (int x = 0; x < 65536; ++x) c.row<uint16_t>(0)[x] = uint16_t(x);
    Image d = c.converted(DataType::float32).converted(DataType::uint16);
    for (int x = 0; x < 65536; ++x) REQUIRE(d.row<uint16_t>(0)[x] == x);
}

TEST_CASE("quantization clamps, rounds and maps NaN to zero", "[image]") {
    Image a(5, 1, 1, DataType::uint8);
    const float v[5] = {-1.f, 2.f, std::numeric_limits<float>::quiet_NaN(), 0.5f / 255.f + 1e-6f, 1.f};
    a.set_row(0, v);
    const uint8_t* p = a.row<uint8_t>(0);
    CHECK(p[0] == 0);
    CHECK(p[1] == 255);
    CHECK(p[2] == 0);
    CHECK(p[3] == 1);
    CHECK(p[4] == 255);
}

TEST_CASE("half storage keeps infinities and NaN", "[image]") {
    Image a(3, 1, 1, DataType::half);
    const float v[3] = {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(), 65504.f};
    a.set_row(0, v);
    float back[3];
    a.get_row(0, back);
    CHECK(std::isinf(back[0]));
    CHECK(std::isnan(back[1]));
    CHECK(back[2] == 65504.f);
    NonFinite nf = find_nonfinite(a);
    CHECK(nf.count == 2);
    CHECK(nf.x == 0);
}

TEST_CASE("empty images are refused", "[image]") {
    CHECK_THROWS_AS(Image(0, 0, 3), Error);
    CHECK_THROWS_AS(Image(4, 0, 3), Error);
}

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
