#include <parvo/image.h>
#include <parvo/repair.h>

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

TEST_CASE("keep_rows drops the spare rows below an image and keeps the rest", "[image]") {
    Image a(3, 5, 2, DataType::uint16);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 3; ++x) a.set(x, y, 1, float(y * 3 + x) / 65535.f);
    a.keep_rows(2);
    REQUIRE(a.height() == 2);
    CHECK(a.bytes() == a.row_bytes() * 2);
    CHECK(a.get(2, 1, 1) == 5.f / 65535.f);
    CHECK_THROWS_AS(a.keep_rows(3), Error);
    CHECK_THROWS_AS(a.keep_rows(0), Error);
}

TEST_CASE("empty images are refused", "[image]") {
    CHECK_THROWS_AS(Image(0, 0, 3), Error);
    CHECK_THROWS_AS(Image(4, 0, 3), Error);
}
