// PyramidOptions::sharpen: the unsharp mask of each level at its own scale (pyramid.h, sharpen_level).
#include <parvo/pyramid.h>

#include "test_util.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using namespace parvo;

namespace {

const double k = std::exp(-8.0 / 9) / (1 + 2 * std::exp(-8.0 / 9));  // the mask's side weight

// w×h, one channel: 0 left of column `edge`, 1 from it on (rows alike).
Image step(int w, int h, int edge) {
    Image img(w, h, 1, DataType::float32);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.set(x, y, 0, x >= edge ? 1.f : 0.f);
    return img;
}

Image noise(int w, int h, int nc, unsigned seed) { return test::uniform_noise(w, h, nc, seed); }

}  // namespace

TEST_CASE("sharpen 0 changes no byte of any level", "[pyramid][sharpen]") {
    const Image src = noise(37, 21, 3, 1).converted(DataType::uint8);
    for (Filter f : {Filter::box, Filter::lanczos3}) {
        PyramidOptions plain, zero;
        plain.filter = zero.filter = f;
        zero.sharpen = 0.f;
        const Pyramid a = build_mip(src, plain), b = build_mip(src, zero);
        REQUIRE(a.levels.size() == b.levels.size());
        for (std::size_t i = 0; i < a.levels.size(); ++i) CHECK(test::same_pixels(a.levels[i], b.levels[i]));
        CHECK(b.sharpen_seconds == 0);
    }
}

TEST_CASE("a step edge overshoots by amount x k on each side, at every level, without compounding", "[pyramid][sharpen]") {
    PyramidOptions o;  // box of an even step: every level is an exact step at its middle
    o.sharpen = 0.5f;
    const Pyramid p = build_mip(step(32, 8, 16), o);
    for (int lv : {1, 2, 3}) {
        const Image& img = p.levels[std::size_t(lv)];
        const int mid = img.width() / 2;
        INFO("level " << lv);
        CHECK(img.get(mid - 1, 0, 0) == Approx(-0.5 * k).margin(1e-6));
        CHECK(img.get(mid, 0, 0) == Approx(1 + 0.5 * k).margin(1e-6));
        CHECK(img.get(0, 0, 0) == 0.f);                 // flat: untouched (clamped edge)
        CHECK(img.get(img.width() - 1, 0, 0) == 1.f);
    }
    CHECK(test::same_pixels(p.levels[0], step(32, 8, 16)));  // level 0 is the source
    CHECK(p.sharpen_seconds > 0);
}

TEST_CASE("sharpening leaves constant images, 1x1 levels and flat 1xN levels exactly as they were", "[pyramid][sharpen]") {
    for (Filter f : {Filter::box, Filter::triangle, Filter::lanczos3, Filter::gaussian})
        for (WrapMode m : {WrapMode::clamp, WrapMode::periodic, WrapMode::mirror}) {  // black edges are no constant
            Image c(19, 13, 2, DataType::float32);
            for (int y = 0; y < 13; ++y)
                for (int x = 0; x < 19; ++x) c.set(x, y, 0, 0.3f), c.set(x, y, 1, 7.f);
            PyramidOptions o;
            o.filter = f, o.wrap = Wrap{m, m}, o.sharpen = 3.f;
            PyramidOptions plain = o;
            plain.sharpen = 0;
            const Pyramid p = build_mip(c, o), q = build_mip(c, plain);
            for (std::size_t i = 0; i < p.levels.size(); ++i) CHECK(test::same_pixels(p.levels[i], q.levels[i]));
        }
    PyramidOptions o;
    o.sharpen = 2.f;
    Image one = noise(1, 1, 3, 2);
    CHECK(test::same_pixels(build_mip(one, o).levels[0], one));
    std::vector<float> px{0.25f, 0.5f, 0.75f};
    sharpen_level(px.data(), 1, 1, one.spec(), o);  // a lone texel is its own neighbourhood
    CHECK(px == std::vector<float>{0.25f, 0.5f, 0.75f});
    // 1xN: a vertical step in a one-column image gets the same overshoot across t.
    Image col(1, 32, 1, DataType::float32);
    for (int y = 0; y < 32; ++y) col.set(0, y, 0, y >= 16 ? 1.f : 0.f);
    const Pyramid p = build_mip(col, o);
    CHECK(p.levels[1].width() == 1);
    CHECK(p.levels[1].get(0, 7, 0) == Approx(-2 * k).margin(1e-6));
    CHECK(p.levels[1].get(0, 8, 0) == Approx(1 + 2 * k).margin(1e-6));
    CHECK(p.levels.back().width() == 1);
    CHECK(p.levels.back().height() == 1);
}

TEST_CASE("sharpened levels match the double-precision reference (cascade and direct)", "[pyramid][sharpen]") {
    const Image src = noise(64, 40, 3, 3);  // no alpha: stored values are the filtered ones
    for (Construction c : {Construction::cascade, Construction::direct}) {
        PyramidOptions o;
        o.filter = Filter::lanczos3, o.construction = c, o.sharpen = 1.f, o.wrap = Wrap{WrapMode::periodic, WrapMode::clamp};
        const Pyramid p = build_mip(src, o);
        const Image& lv = p.levels[1];
        const auto ref = resample_reference(src, lv.width(), lv.height(), o);
        double worst = 0;
        for (int y = 0; y < lv.height(); ++y)
            for (int x = 0; x < lv.width(); ++x)
                for (int ch = 0; ch < 3; ++ch)
                    worst = std::max(worst, std::abs(lv.get(x, y, ch) - ref[(std::size_t(y) * lv.width() + x) * 3 + ch]));
        CHECK(worst < 1e-5);  // level 1: no cascade drift yet
    }
}

TEST_CASE("sharpening follows the non-finite rules: refused, or repaired before the mask", "[pyramid][sharpen]") {
    Image src = noise(16, 16, 3, 4);
    src.set(5, 7, 1, std::numeric_limits<float>::quiet_NaN());
    PyramidOptions o;
    o.sharpen = 1.f;
    CHECK_THROWS_AS(build_mip(src, o), Error);
    o.fix_nan = FixNan::black;
    std::size_t fixed = 0;
    const Image repaired = repair_nonfinite(src, FixNan::black, fixed);
    CHECK(fixed == 1);
    const Pyramid a = build_mip(src, o), b = build_mip(repaired, o);
    for (std::size_t i = 0; i < a.levels.size(); ++i) CHECK(test::same_pixels(a.levels[i], b.levels[i]));
    // Values near float's range stay finite (the mask works in double there).
    Image big(8, 8, 1, DataType::float32);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) big.set(x, y, 0, (x + y) % 2 ? 3e38f : -3e38f);
    PyramidOptions huge;
    huge.filter = Filter::triangle, huge.sharpen = 100.f;
    for (const Image& lv : build_mip(big, huge).levels)
        for (int y = 0; y < lv.height(); ++y)
            for (int x = 0; x < lv.width(); ++x) CHECK(std::isfinite(lv.get(x, y, 0)));
    PyramidOptions bad;
    bad.sharpen = -1.f;
    CHECK_THROWS_AS(build_mip(src, bad), UsageError);
}
