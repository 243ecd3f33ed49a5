#include <parvo/texfile.h>

#include "test_util.h"

#include <catch2/catch.hpp>

using namespace parvo;

namespace {
void require_same(const Image& a, const Image& b) {
    REQUIRE(a.width() == b.width());
    REQUIRE(a.height() == b.height());
    REQUIRE(a.channels() == b.channels());
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            for (int c = 0; c < a.channels(); ++c) REQUIRE(a.get(x, y, c) == b.get(x, y, c));
}
}  // namespace

TEST_CASE("MIP files round-trip every storage type they hold", "[texfile]") {
    const auto dir = test::temp_dir("texfile-mip");
    struct Case { DataType t; const char* ext; };
    for (const Case& c : {Case{DataType::uint8, "tx"}, Case{DataType::uint16, "tif"}, Case{DataType::half, "exr"},
                          Case{DataType::float32, "exr"}, Case{DataType::uint32, "exr"}, Case{DataType::float32, "tx"}}) {
        INFO(to_string(c.t) << " ." << c.ext);
        Image img = test::random_image(37, 20, 3, c.t, 5);
        img.spec().colorspace = ColorSpace::raw;
        Pyramid p = build_mip(img, {});
        const std::string path = (dir / (std::string(to_string(c.t)) + "." + c.ext)).string();
        write_pyramid(path, p, {});
        Pyramid back = read_pyramid(path);
        REQUIRE(back.levels.size() == p.levels.size());
        for (std::size_t k = 0; k < p.levels.size(); ++k) {
            CHECK(back.levels[k].storage() == c.t);
            require_same(p.levels[k], back.levels[k]);
        }
    }
}

TEST_CASE("RIP files hold every level", "[texfile]") {
    const auto dir = test::temp_dir("texfile-rip");
    Image img = test::random_image(20, 9, 2, DataType::float32, 2);
    RipMap r = build_rip(img, {});
    write_rip((dir / "r.exr").string(), r, {});
    RipMap back = read_rip((dir / "r.exr").string());
    REQUIRE(back.nx == r.nx);
    REQUIRE(back.ny == r.ny);
    for (int ly = 0; ly < r.ny; ++ly)
        for (int lx = 0; lx < r.nx; ++lx) {
            INFO("level " << lx << "," << ly);
            require_same(r.at(lx, ly), back.at(lx, ly));
        }
}

TEST_CASE("the Williams layout is written and read back", "[texfile]") {
    const auto dir = test::temp_dir("texfile-williams");
    for (DataType t : {DataType::uint8, DataType::float32}) {
        Image img = test::random_image(16, 8, 3, t, 9);
        img.spec().colorspace = ColorSpace::raw;
        Pyramid p = build_mip(img, {});
        Image packed = williams_pack(p);
        CHECK(packed.width() == 32);
        CHECK(packed.height() == 17);  // 16×8 reaches 1 texel high before 1 wide
        CHECK(packed.get(0, 0, 0) == img.get(0, 0, 0));   // R top-left
        CHECK(packed.get(16, 0, 0) == img.get(0, 0, 1));  // G top-right
        CHECK(packed.get(0, 8, 0) == img.get(0, 0, 2));   // B bottom-left
        const std::string path = (dir / (t == DataType::uint8 ? "w.png" : "w.exr")).string();
        write_pyramid(path, p, {Layout::williams});
        Pyramid back = read_pyramid(path);
        REQUIRE(back.levels.size() == p.levels.size());
        for (std::size_t k = 0; k < p.levels.size(); ++k) require_same(p.levels[k], back.levels[k]);
    }
}

TEST_CASE("a Williams image of 4/3 the storage", "[texfile]") {
    // Three quadrants of colour and the next level in the fourth: the pyramid costs 1/3 more.
    Image img = test::random_image(64, 64, 3, DataType::float32, 1);
    const Pyramid p = build_mip(img, {});
    std::size_t used = 0;
    for (const Image& lv : p.levels) used += std::size_t(lv.width()) * lv.height() * 3;
    CHECK(double(used) / (64.0 * 64 * 3) == Approx(4.0 / 3.0).epsilon(0.01));
}

TEST_CASE("per-level files are all written or none", "[texfile]") {
    const auto dir = test::temp_dir("texfile-levels");
    Image img = test::random_image(8, 8, 3, DataType::uint8, 4);
    Pyramid p = build_mip(img, {});
    write_pyramid((dir / "l_%d.png").string(), p, {Layout::levels});
    for (int k = 0; k < 4; ++k) CHECK(std::filesystem::exists(dir / ("l_" + std::to_string(k) + ".png")));
    CHECK_THROWS_AS(write_pyramid((dir / "plain.png").string(), p, {Layout::levels}), UsageError);
}
