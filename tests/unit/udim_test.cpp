// UDIM sets filtered across tile borders (udim.h): the mosaic's layout, holes, the cut-up levels.
#include <catch2/catch.hpp>

#include <parvo/error.h>
#include <parvo/udim.h>

#include "test_util.h"

using namespace parvo;

namespace {

Image ramp(int w, int h, float base) {
    Image img(w, h, 1, DataType::float32);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.set(x, y, 0, base + 0.01f * float(x) + 0.001f * float(y));
    return img;
}

}  // namespace

TEST_CASE("udim: the mosaic puts larger v above and fills holes by repetition", "[udim]") {
    const Image a = ramp(4, 4, 0), b = ramp(4, 4, 1), c = ramp(4, 4, 2);
    // 1001 (0,0), 1002 (1,0), 1011 (0,1); 1012 is a hole.
    const Image m = udim_mosaic({{0, 0, &a, "a"}, {1, 0, &b, "b"}, {0, 1, &c, "c"}});
    REQUIRE(m.width() == 8);
    REQUIRE(m.height() == 8);
    CHECK(m.get(0, 4, 0) == a.get(0, 0, 0));  // 1001 bottom-left
    CHECK(m.get(5, 6, 0) == b.get(1, 2, 0));  // 1002 bottom-right
    CHECK(m.get(2, 1, 0) == c.get(2, 1, 0));  // 1011 top-left
    for (int y = 0; y < 4; ++y)
        for (int x = 4; x < 8; ++x) CHECK(m.get(x, y, 0) == c.get(3, y, 0));  // the hole repeats 1011's last column
    // A row without any tile repeats the nearest filled row.
    const Image g = udim_mosaic({{0, 0, &a, "a"}, {0, 2, &c, "c"}});
    REQUIRE(g.height() == 12);
    for (int y = 4; y < 8; ++y) CHECK(g.get(1, y, 0) == c.get(1, 3, 0));
}

TEST_CASE("udim: each tile's levels are the whole image's, cut up", "[udim]") {
    const Image whole = ramp(16, 8, 0);
    PyramidOptions o;
    o.filter = Filter::lanczos3;
    const Image left = crop(whole, 0, 0, 8, 8), right = crop(whole, 8, 0, 8, 8);
    const auto p = build_udim_mips({{0, 0, &left, "l"}, {1, 0, &right, "r"}}, o);
    REQUIRE(p.size() == 2);
    REQUIRE(p[1].levels.size() == 4);  // 8x8 down to 1x1, not the whole image's 16x8 chain
    o.coarsest = 3;
    const Pyramid w = build_mip(whole, o);
    for (std::size_t k = 0; k < 4; ++k) {
        const int s = 8 >> k;
        CHECK(test::same_pixels(p[0].levels[k], crop(w.levels[k], 0, 0, s, s)));
        CHECK(test::same_pixels(p[1].levels[k], crop(w.levels[k], s, 0, s, s)));
    }
    CHECK(p[1].full_width == 8);
    // Built alone, the border texels differ: the seam this removes.
    const Pyramid alone = build_mip(right, o);
    CHECK_FALSE(test::same_pixels(alone.levels[1], p[1].levels[1]));
}

TEST_CASE("udim: tiles of one power-of-two size, channels and type", "[udim]") {
    const Image a = ramp(8, 8, 0), b = ramp(4, 4, 0), c = ramp(6, 6, 0);
    CHECK_THROWS_WITH(build_udim_mips({{0, 0, &a, "a"}, {1, 0, &b, "b.png"}}, {}), Catch::Contains("b.png: a 4x4 tile"));
    CHECK_THROWS_WITH(build_udim_mips({{0, 0, &c, "c.png"}}, {}), Catch::Contains("power-of-two"));
    CHECK_THROWS_AS(udim_mosaic({}), Error);
}
