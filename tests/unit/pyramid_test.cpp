#include <parvo/color.h>
#include <parvo/pyramid.h>

#include "test_util.h"

#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>

using namespace parvo;

namespace {
const Filter all_filters[] = {Filter::box,      Filter::triangle, Filter::lanczos3, Filter::kaiser,
                              Filter::mitchell, Filter::bspline,  Filter::gaussian};

double mean(const Image& img, int c) {
    double s = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) s += img.get(x, y, c);
    return s / (double(img.width()) * img.height());
}
}  // namespace

TEST_CASE("level sizes follow OpenEXR's rounding rules", "[pyramid]") {
    using V = std::vector<std::pair<int, int>>;
    CHECK(mip_sizes(15, 17, Rounding::down) == V{{15, 17}, {7, 8}, {3, 4}, {1, 2}, {1, 1}});
    CHECK(mip_sizes(15, 17, Rounding::up) == V{{15, 17}, {8, 9}, {4, 5}, {2, 3}, {1, 2}, {1, 1}});
    CHECK(mip_sizes(1, 1, Rounding::down) == V{{1, 1}});
    CHECK(mip_sizes(1, 8, Rounding::down) == V{{1, 8}, {1, 4}, {1, 2}, {1, 1}});
    CHECK(mip_sizes(4096, 4096, Rounding::down).size() == 13);
    CHECK(level_size(1 << 30, 40, Rounding::up) == 1);
}

TEST_CASE("constant images stay exactly constant at every level", "[pyramid]") {
    Image img(37, 21, 3, DataType::float32);
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            for (int c = 0; c < 3; ++c) img.set(x, y, c, 0.25f * (c + 1));
    for (Filter f : all_filters)
        for (Construction cascade : {Construction::cascade, Construction::direct})
            for (WrapMode wm : {WrapMode::clamp, WrapMode::periodic, WrapMode::mirror}) {
                PyramidOptions o;
                o.filter = f;
                o.construction = cascade;
                o.wrap = {wm, wm};
                Pyramid p = build_mip(img, o);
                REQUIRE(p.levels.size() == 6);
                for (const Image& lv : p.levels)
                    for (int y = 0; y < lv.height(); ++y)
                        for (int x = 0; x < lv.width(); ++x)
                            for (int c = 0; c < 3; ++c) {
                                INFO(to_string(f) << " " << to_string(cascade));
                                REQUIRE(lv.get(x, y, c) == Approx(0.25f * (c + 1)).epsilon(2e-7));
                            }
            }
}

TEST_CASE("box on power-of-two sizes gives exact block means", "[pyramid]") {
    Image img = test::random_image(64, 32, 2, DataType::float32, 7);
    img.spec().alpha_channel = -1;
    PyramidOptions o;
    o.construction = Construction::direct;
    Pyramid p = build_mip(img, o);
    for (std::size_t k = 1; k < p.levels.size(); ++k) {
        const Image& lv = p.levels[k];
        const int bw = img.width() / lv.width(), bh = img.height() / lv.height();
        for (int y = 0; y < lv.height(); ++y)
            for (int x = 0; x < lv.width(); ++x)
                for (int c = 0; c < 2; ++c) {
                    double s = 0;
                    for (int j = 0; j < bh; ++j)
                        for (int i = 0; i < bw; ++i) s += img.get(x * bw + i, y * bh + j, c);
                    REQUIRE(lv.get(x, y, c) == Approx(s / (bw * bh)).epsilon(1e-5));
                }
    }
}

TEST_CASE("odd sizes conserve the image mean", "[pyramid]") {
    for (auto [w, h] : {std::pair{5, 4}, std::pair{15, 17}, std::pair{517, 3}, std::pair{1, 9}, std::pair{31, 31}}) {
        Image img = test::random_image(w, h, 1, DataType::float32, unsigned(w * h));
        const double m0 = mean(img, 0);
        Pyramid p = build_mip(img, {});
        for (const Image& lv : p.levels) {
            INFO(w << "x" << h << " level " << lv.width() << "x" << lv.height());
            // Rounding down drops no texel: the area average covers the whole source.
            REQUIRE(mean(lv, 0) == Approx(m0).epsilon(1e-5));
        }
    }
}

TEST_CASE("a bright column in a 5x4 image survives to level 1", "[pyramid]") {
    // maketx's box filter drops texels on odd sizes and gives an all-zero level 1 here.
    Image img(5, 4, 1, DataType::float32);
    for (int y = 0; y < 4; ++y) img.set(4, y, 0, 1.f);
    Pyramid p = build_mip(img, {});
    const Image& l1 = p.levels[1];
    REQUIRE(l1.width() == 2);
    CHECK(l1.get(1, 0, 0) == Approx(0.4f));  // texel 4 has weight 1 of 2.5
    CHECK(l1.get(0, 0, 0) == 0.f);
}

TEST_CASE("sRGB inputs are filtered in linear light", "[pyramid]") {
    Image img(2, 1, 3, DataType::uint8);
    img.spec().colorspace = ColorSpace::srgb;
    for (int c = 0; c < 3; ++c) img.row<uint8_t>(0)[c] = 255;  // one white, one black texel
    Pyramid p = build_mip(img, {});
    const int code = p.levels[1].row<uint8_t>(0)[0];
    CHECK(code == int(std::lround(linear_to_srgb(0.5) * 255)));  // 188, not 128
}

TEST_CASE("unassociated alpha is premultiplied for filtering", "[pyramid]") {
    Image img(2, 1, 4, DataType::float32);
    img.spec().alpha_premultiplied = false;
    const float px[8] = {1, 0, 0, 1, 0, 1, 0, 0};  // opaque red beside transparent green
    img.set_row(0, px);
    Pyramid p = build_mip(img, {});
    const Image& l1 = p.levels[1];
    CHECK(l1.get(0, 0, 0) == Approx(1.f));  // colour of the only opaque texel
    CHECK(l1.get(0, 0, 1) == Approx(0.f));
    CHECK(l1.get(0, 0, 3) == Approx(0.5f));
}

TEST_CASE("alpha coverage is preserved per level when asked", "[pyramid]") {
    // Sparse foliage: 30% of texels opaque. Plain averaging gives alpha ~0.3 everywhere, so an
    // alpha test at 0.5 would make the coarse levels vanish.
    Image img = test::random_image(64, 64, 4, DataType::float32, 3);
    img.spec().alpha_premultiplied = false;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) img.set(x, y, 3, img.get(x, y, 3) < 0.3f ? 1.f : 0.f);
    PyramidOptions o;
    o.coverage_alpha = 0.5f;
    Pyramid p = build_mip(img, o);
    auto cov = [](const Image& lv) {
        int n = 0;
        for (int y = 0; y < lv.height(); ++y)
            for (int x = 0; x < lv.width(); ++x) n += lv.get(x, y, 3) > 0.5f;
        return double(n) / (lv.width() * lv.height());
    };
    const double c0 = cov(p.levels[0]);
    for (std::size_t k = 1; k + 2 < p.levels.size(); ++k) CHECK(cov(p.levels[k]) == Approx(c0).margin(0.1));
    Pyramid plain = build_mip(img, {});
    CHECK(std::abs(cov(plain.levels[3]) - c0) > 0.2);  // without it, coverage collapses
}

TEST_CASE("non-finite input is refused or repaired", "[pyramid]") {
    Image img(8, 8, 1, DataType::float32);
    img.set(3, 2, 0, std::numeric_limits<float>::quiet_NaN());
    img.set(5, 5, 0, std::numeric_limits<float>::infinity());
    try {
        build_mip(img, {});
        FAIL("expected an error");
    } catch (const Error& e) {
        CHECK(std::string(e.what()).find("2 non-finite values (first at x=3, y=2") != std::string::npos);
    }
    PyramidOptions o;
    o.fix_nan = FixNan::box3;
    Pyramid p = build_mip(img, o);
    for (const Image& lv : p.levels) CHECK(find_nonfinite(lv).count == 0);
    CHECK(p.levels[0].get(3, 2, 0) == 0.f);  // neighbours are all 0
}

TEST_CASE("negative lobes don't make HDR output negative unless allowed", "[pyramid]") {
    Image img(64, 1, 1, DataType::float32);
    for (int x = 0; x < 64; ++x) img.set(x, 0, 0, x % 8 == 0 ? 1000.f : 0.f);
    PyramidOptions o;
    o.filter = Filter::lanczos3;
    Pyramid p = build_mip(img, o);
    for (const Image& lv : p.levels)
        for (int x = 0; x < lv.width(); ++x) REQUIRE(lv.get(x, 0, 0) >= 0.f);
    o.allow_negative = true;
    Pyramid q = build_mip(img, o);
    bool negative = false;
    for (const Image& lv : q.levels)
        for (int x = 0; x < lv.width(); ++x) negative |= lv.get(x, 0, 0) < 0.f;
    CHECK(negative);
}

TEST_CASE("values near float's range don't overflow", "[pyramid]") {
    Image img(16, 16, 1, DataType::float32);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) img.set(x, y, 0, (x + y) % 2 ? 3e38f : -3e38f);
    img.set(0, 0, 0, 3.4e38f);
    PyramidOptions o;
    o.filter = Filter::lanczos3;
    for (const Image& lv : build_mip(img, o).levels) CHECK(find_nonfinite(lv).count == 0);
}

TEST_CASE("finest/coarsest keep only the asked levels", "[pyramid]") {
    Image img = test::random_image(64, 64, 1, DataType::float32);
    PyramidOptions o;
    o.finest = 2;
    o.coarsest = 4;
    Pyramid p = build_mip(img, o);
    REQUIRE(p.levels.size() == 3);
    CHECK(p.first_level == 2);
    CHECK(p.levels[0].width() == 16);
    CHECK(p.levels[2].width() == 4);
    o.finest = 9;
    o.coarsest = -1;
    CHECK_THROWS_AS(build_mip(img, o), UsageError);
    // A direct build skips the levels before finest: the kept ones are the full build's, bit
    // for bit (leaving out what is not stored changes no texel).
    PyramidOptions d;
    d.filter = Filter::lanczos3;
    const Pyramid full = build_mip(img, d);
    d.finest = 2;
    const Pyramid part = build_mip(img, d);
    REQUIRE(part.levels.size() + 2 == full.levels.size());
    for (std::size_t l = 0; l < part.levels.size(); ++l)
        for (int y = 0; y < part.levels[l].height(); ++y)
            for (int x = 0; x < part.levels[l].width(); ++x)
                REQUIRE(std::bit_cast<uint32_t>(part.levels[l].get(x, y, 0)) ==
                        std::bit_cast<uint32_t>(full.levels[l + 2].get(x, y, 0)));
}

TEST_CASE("RIP maps hold every width/height combination", "[pyramid]") {
    Image img = test::random_image(16, 4, 1, DataType::float32);
    RipMap r = build_rip(img, {});
    REQUIRE(r.nx == 5);
    REQUIRE(r.ny == 3);
    CHECK(r.at(4, 2).width() == 1);
    CHECK(r.at(2, 1).width() == 4);
    CHECK(r.at(2, 1).height() == 2);
    // Box RIP level (lx, ly) is the block mean over 2^lx × 2^ly texels.
    double s = 0;
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x) s += img.get(x, y, 0);
    CHECK(r.at(2, 1).get(0, 0, 0) == Approx(s / 8).epsilon(1e-5));
}

TEST_CASE("cascade drifts little from direct construction", "[pyramid]") {
    Image img = test::random_image(128, 96, 3, DataType::float32, 11);
    for (Filter f : {Filter::box, Filter::lanczos3}) {
        PyramidOptions o;
        o.filter = f;
        o.construction = Construction::cascade;
        const Pyramid c = build_mip(img, o);
        for (std::size_t k = 1; k < c.levels.size(); ++k) {
            const auto ref = resample_reference(img, c.levels[k].width(), c.levels[k].height(), o);
            double maxd = 0;
            for (int y = 0; y < c.levels[k].height(); ++y)
                for (int x = 0; x < c.levels[k].width(); ++x)
                    for (int ch = 0; ch < 3; ++ch)
                        maxd = std::max(maxd, std::abs(c.levels[k].get(x, y, ch) -
                                                       ref[(std::size_t(y) * c.levels[k].width() + x) * 3 + ch]));
            INFO(to_string(f) << " level " << k);
            CHECK(maxd < (f == Filter::box ? 1e-5 : 0.3));  // box cascades exactly on even sizes
        }
    }
}

TEST_CASE("the SIMD resampler gives the scalar loop's bits, signed zeros included", "[pyramid]") {
    // Power-of-two sizes (whole runs of equal taps, whose ranges go by chunks) and an odd one;
    // +0 and -0 side by side, so a range that took the wrong one of two equal values would
    // change the sign of a clamped overshoot.
    for (auto [w, h, nc] : {std::tuple{256, 64, 4}, {128, 96, 3}, {97, 33, 4}}) {
        Image img = test::random_image(w, h, nc, DataType::float32, 11);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < nc; ++c)
                    if ((x / 3 + y) % 4 == 0) img.set(x, y, c, (x + c) % 2 ? -0.f : 0.f);
        for (Filter f : {Filter::lanczos3, Filter::mitchell, Filter::triangle})
            for (WrapMode wm : {WrapMode::black, WrapMode::periodic, WrapMode::clamp}) {
                PyramidOptions o;
                o.filter = f;
                o.construction = Construction::direct;
                o.wrap = {wm, wm};
                const Pyramid simd = build_mip(img, o);
                Pyramid scalar;
                {
                    test::ScopedEnv off("PARVO_NO_SIMD", "1");
                    scalar = build_mip(img, o);
                }
                INFO(w << "x" << h << "x" << nc << " " << to_string(f) << " wrap " << int(wm));
                REQUIRE(simd.levels.size() == scalar.levels.size());
                std::size_t differ = 0;
                for (std::size_t l = 0; l < simd.levels.size(); ++l)
                    for (int y = 0; y < simd.levels[l].height(); ++y)
                        for (int x = 0; x < simd.levels[l].width(); ++x)
                            for (int c = 0; c < nc; ++c)
                                differ += std::bit_cast<uint32_t>(simd.levels[l].get(x, y, c)) !=
                                          std::bit_cast<uint32_t>(scalar.levels[l].get(x, y, c));
                CHECK(differ == 0);
            }
    }
}
