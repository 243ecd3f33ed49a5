// A pyramid file without its finest levels (mkmip --finest F, texbuild's economized builds)
// gives the full file's lookups bit for bit, for a size that is no power of two (1000×750:
// level 2 is 250×187, and 187·4 ≠ 750), because it records F and level 0's size (texfile.h)
// and the sampler measures λ in the full chain (texture.h ChainPlace).
#include <parvo/mkmip.h>
#include <parvo/sample.h>
#include <parvo/texfile.h>

#include "test_util.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>

using namespace parvo;

namespace {

constexpr int kW = 1000, kH = 750;

Image odd_texture() {
    Image img = test::random_image(kW, kH, 3, DataType::float32, 24);
    img.spec().colorspace = ColorSpace::raw;
    return img;
}

PyramidOptions periodic(int finest = 0, int coarsest = -1) {
    PyramidOptions po;
    po.wrap = {WrapMode::periodic, WrapMode::periodic};
    po.finest = finest, po.coarsest = coarsest;
    return po;
}

// A footprint whose major axis spans 2^lod level-0 texels at angle θ, the minor half to all of it:
// every method then reads levels >= lod - 2 only.
Derivs footprint(float lod, float theta, float ratio) {
    const float r = std::exp2(lod), c = std::cos(theta), s = std::sin(theta);
    return {r * c / kW, r * s / kH, -r * ratio * s / kW, r * ratio * c / kH};
}

// Lookups of `a` and `b` that differ in any bit, over random footprints with λ in [lo, hi].
int differing(const Texture& a, const Texture& b, Method m, float lo, float hi, float u0 = 0, float u1 = 1) {
    SampleOptions so;
    so.method = m;
    const Sampler sa(a, so), sb(b, so);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uv(u0, u1), lod(lo, hi), angle(0, 6.2831853f), ratio(0.5f, 1.f);
    int n = 0;
    for (int i = 0; i < 4000; ++i) {
        const float u = uv(rng), v = uv(rng);
        const Derivs d = footprint(lod(rng), angle(rng), ratio(rng));
        float x[4], y[4];
        sa(u, v, d, x);
        sb(u, v, d, y);
        n += std::memcmp(x, y, sizeof x) != 0;
    }
    return n;
}

}  // namespace

TEST_CASE("a 1000x750 pyramid file from level F looks up what the full file does", "[texfile][sample]") {
    const auto dir = test::temp_dir("chain-place");
    const Image img = odd_texture();
    write_pyramid((dir / "full.tx").string(), build_mip(img, periodic()));
    const Texture full = Texture::load((dir / "full.tx").string());
    for (int F : {2, 3, 4}) {
        for (const char* ext : {"tx", "exr"}) {
            INFO("level " << F << " ." << ext);
            const std::string path = (dir / ("from" + std::to_string(F) + "." + ext)).string();
            write_pyramid(path, build_mip(img, periodic(F, std::string(ext) == "tx" ? 8 : -1)));
            const Pyramid back = read_pyramid(path);
            CHECK(back.first_level == F);
            CHECK(back.full_width == kW);
            CHECK(back.full_height == kH);
            const Texture econ = Texture::load(path);
            REQUIRE(econ.first_level() == F);
            REQUIRE(econ.full_width() == kW);
            REQUIRE(econ.full_height() == kH);
            // λ >= F + 2 major, minor >= half: every method reads levels >= F only, <= 8.
            for (Method m : {Method::trilinear, Method::mip_nearest, Method::aniso, Method::ewa}) {
                INFO(to_string(m));
                CHECK(differing(full, econ, m, float(F) + 2.f, 7.f) == 0);
            }
            // Without its place, the same levels give other lookups: the test can fail.
            const Texture unplaced(back.levels, back.wrap);
            CHECK(differing(full, unplaced, Method::trilinear, float(F) + 2.f, 7.f) > 100);
        }
    }
}

TEST_CASE("mkmip --full-size places a reduced input in the full chain", "[texfile][sample][mkmip]") {
    const auto dir = test::temp_dir("chain-place-mkmip");
    const Pyramid p = build_mip(odd_texture(), periodic());
    write_image((dir / "level2.exr").string(), p.levels[2]);  // what a reduced bake makes
    write_pyramid((dir / "full.tx").string(), p);
    MakeTextureOptions o;
    o.pyramid = periodic();
    o.read.colorspace = ColorSpace::raw;
    o.full_size = std::array<int, 2>{kW, kH};
    run_mkmip((dir / "level2.exr").string(), (dir / "placed.tx").string(), o);
    const Texture full = Texture::load((dir / "full.tx").string()), placed = Texture::load((dir / "placed.tx").string());
    CHECK(placed.first_level() == 2);
    CHECK(placed.full_width() == kW);
    CHECK(differing(full, placed, Method::trilinear, 4.f, 8.f) == 0);
    CHECK(differing(full, placed, Method::ewa, 4.f, 8.f) == 0);
    o.full_size = std::array<int, 2>{kW + 8, kH};  // 1008 / 4 = 252, not 250
    CHECK_THROWS_AS(run_mkmip((dir / "level2.exr").string(), (dir / "bad.tx").string(), o), UsageError);
}

TEST_CASE("a --region file looks up what the full file does inside the region", "[texfile][sample][mkmip]") {
    const auto dir = test::temp_dir("chain-place-region");
    const Image img = odd_texture();
    const Texture full(build_mip(img, periodic()));
    Pyramid p = build_mip(img, periodic(1));
    for (Image& lv : p.levels) zero_outside(lv, {0.3, 0.3, 0.7, 0.7}, p.wrap);
    write_pyramid((dir / "region.tx").string(), p);
    const Texture region = Texture::load((dir / "region.tx").string());
    // uv in [0.45, 0.55], λ <= 5: the supports stay 0.1 inside the region at every level read.
    for (Method m : {Method::trilinear, Method::aniso, Method::ewa}) {
        INFO(to_string(m));
        CHECK(differing(full, region, m, 3.f, 5.f, 0.45f, 0.55f) == 0);
        CHECK(differing(full, region, m, 3.f, 5.f, 0.f, 0.2f) > 100);  // outside: zeros
    }
}

TEST_CASE("a recorded place that its levels contradict is an error naming the file", "[texfile]") {
    const auto dir = test::temp_dir("chain-place-bad");
    Pyramid p = build_mip(odd_texture(), periodic(3));
    p.full_width = 1016;  // level 3 of 1016 is 127 texels, the file holds 125
    const std::string path = (dir / "bad.tx").string();
    write_pyramid(path, p);
    CHECK_THROWS_WITH(read_pyramid(path), Catch::Contains("bad.tx") && Catch::Contains("parvo:full_size"));
}
