// Colour (color.h): the sRGB curve, and decoding/encoding rows with premultiplied alpha.
#include <parvo/color.h>

#include <catch2/catch.hpp>

#include <cmath>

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
