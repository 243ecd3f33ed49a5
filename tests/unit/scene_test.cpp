// The seed scenes' texture (scene.h): the bricks.
#include <parvo/scene.h>

#include <catch2/catch.hpp>

#include <algorithm>

using namespace parvo;

TEST_CASE("the brick texture has thin mortar and varied bricks", "[scene]") {
    BrickOptions b;
    b.size = 256;
    const Image img = brick_texture(b);
    REQUIRE(img.spec().metadata.at("wrapmodes") == "periodic,periodic");
    // Mortar area from the mean green: joints of 1/32 brick height (and the same width between
    // bricks twice as long as high) cover 1/32 + 1/64 of the area.
    double g = 0, lo = 1, hi = 0;
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) {
            g += img.get(x, y, 1);
            const float r = img.get(x, y, 0);
            if (img.get(x, y, 1) < 0.12f) lo = std::min<double>(lo, r), hi = std::max<double>(hi, r);
        }
    const double fraction = (g / (256.0 * 256.0) - b.brick.y) / (b.mortar_colour.y - b.brick.y);
    CHECK(fraction == Approx(1.0 / 32 + 1.0 / 64).margin(0.01));
    CHECK(hi - lo > 0.05);  // bricks differ in brightness
}
