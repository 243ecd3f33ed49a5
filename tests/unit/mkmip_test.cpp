// mkmip's library side (mkmip.h): the pieces of run_mkmip tested on their own.
#include <catch2/catch.hpp>

#include <parvo/mkmip.h>

#include <vector>

using namespace parvo;

TEST_CASE("mkmip region: texels outside the uv rectangle become 0, across a periodic edge", "[mkmip]") {
    Image img(16, 4, 1, DataType::float32);
    std::vector<float> ones(16, 1.f);
    for (int y = 0; y < 4; ++y) img.set_row(y, ones.data());
    // u in [-0.1, 0.1] wraps: columns 0..1 and 14..15 touch it; v [0.3, 0.6] touches rows 1..2.
    zero_outside(img, {-0.1, 0.3, 0.1, 0.6}, Wrap{WrapMode::periodic, WrapMode::clamp});
    std::vector<float> row(16);
    for (int y = 0; y < 4; ++y) {
        img.get_row(y, row.data());
        for (int x = 0; x < 16; ++x) {
            const bool keep = (y == 1 || y == 2) && (x <= 1 || x >= 14);
            CHECK(row[std::size_t(x)] == (keep ? 1.f : 0.f));
        }
    }
}
