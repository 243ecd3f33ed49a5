#include <parvo/color.h>
#include <parvo/pyramid_stream.h>

#include "test_util.h"

#include <catch2/catch.hpp>

#include <numeric>
#include <random>

using namespace parvo;

namespace {

Image noise(int w, int h, int nc, DataType t, unsigned seed) {
    Image img = test::uniform_noise(w, h, nc, seed);
    if (nc == 4) img.spec().alpha_channel = 3;
    return t == DataType::float32 ? img : img.converted(t);
}

// stream_mip's levels encoded as build_mip encodes them; `order` records each row's arrival.
std::vector<Image> streamed(const Image& src, const PyramidOptions& o, int band, std::vector<std::vector<int>>* order = nullptr) {
    const auto sizes = mip_sizes(src.width(), src.height(), o.rounding);
    std::vector<Image> lv;
    for (std::size_t k = 0; k < sizes.size(); ++k) {
        ImageSpec s = src.spec();
        s.width = sizes[k].first, s.height = sizes[k].second;
        s.data_window = s.display_window = Window{0, 0, s.width, s.height};
        lv.emplace_back(s, src.storage());
    }
    std::vector<std::vector<int>> seen(sizes.size());
    stream_mip(
        src.width(), src.height(), src.channels(), o,
        [&](int y0, int n, float* rows) {
            for (int i = 0; i < n; ++i) load_linear_row(src, y0 + i, rows + std::size_t(i) * src.width() * src.channels());
        },
        [&](int k, int y0, int n, const float* rows) {
            for (int i = 0; i < n; ++i) {
                store_encoded_row(lv[std::size_t(k)], y0 + i, rows + std::size_t(i) * lv[std::size_t(k)].width() * src.channels());
                seen[std::size_t(k)].push_back(y0 + i);
            }
        },
        band);
    for (std::size_t k = std::size_t(std::max(1, o.finest)); k < sizes.size() && int(k) <= (o.coarsest < 0 ? 99 : o.coarsest); ++k) {  // every row exactly once
        std::vector<int> s = seen[k];
        std::sort(s.begin(), s.end());
        std::vector<int> all(std::size_t(sizes[k].second));
        std::iota(all.begin(), all.end(), 0);
        REQUIRE(s == all);
    }
    if (order) *order = seen;
    lv[0] = src;
    return lv;
}

void check_same(const Image& src, const PyramidOptions& o, int band) {
    const Pyramid p = build_mip(src, o);
    const std::vector<Image> s = streamed(src, o, band);
    REQUIRE(p.levels.size() == s.size());
    for (std::size_t k = 1; k < s.size(); ++k) {
        INFO("level " << k);
        CHECK(test::same_pixels(p.levels[k], s[k]));
    }
}

const std::pair<int, int> sizes[] = {{1, 1}, {1, 7}, {7, 1}, {17, 33}, {64, 64}, {127, 255}};
const WrapMode wraps[] = {WrapMode::black, WrapMode::clamp, WrapMode::periodic, WrapMode::mirror};

}  // namespace

TEST_CASE("stream_mip: box cascade is build_mip's, every size, rounding and wrap", "[pyramid][stream]") {
    for (auto [w, h] : sizes)
        for (Rounding r : {Rounding::down, Rounding::up})
            for (WrapMode m : wraps) {
                INFO(w << "x" << h << " " << to_string(r) << " " << to_string(m));
                PyramidOptions o;
                o.rounding = r;
                o.wrap = {m, m};
                check_same(noise(w, h, 4, DataType::uint8, unsigned(w * 31 + h)), o, 8);
            }
}

TEST_CASE("stream_mip: direct filters are build_mip's", "[pyramid][stream]") {
    const Filter filters[] = {Filter::lanczos3, Filter::triangle, Filter::kaiser, Filter::mitchell,
                              Filter::bspline,  Filter::gaussian, Filter::box};
    for (Filter f : filters)
        for (auto [w, h] : sizes)
            for (Rounding r : {Rounding::down, Rounding::up})
                for (WrapMode m : wraps) {
                    if (f != Filter::lanczos3 && w * h > 2000 && m != WrapMode::periodic) continue;  // keep it quick
                    INFO(to_string(f) << " " << w << "x" << h << " " << to_string(r) << " " << to_string(m));
                    PyramidOptions o;
                    o.filter = f;
                    o.rounding = r;
                    o.wrap = {m, WrapMode(3 - int(m))};  // s and t differ
                    o.construction = f == Filter::box ? Construction::direct : Construction::auto_;
                    check_same(noise(w, h, 3, DataType::half, unsigned(w + h)), o, 16);
                }
}

TEST_CASE("stream_mip: cascades of other filters, channels, bands, level ranges", "[pyramid][stream]") {
    PyramidOptions o;
    o.filter = Filter::lanczos3;
    o.construction = Construction::cascade;
    o.wrap = {WrapMode::periodic, WrapMode::periodic};
    for (int nc : {1, 2, 5}) check_same(noise(45, 38, nc, DataType::uint16, unsigned(nc)), o, 5);
    o.allow_negative = true;
    check_same(noise(45, 38, 3, DataType::float32, 9), o, 1);
    PyramidOptions d;
    d.filter = Filter::mitchell;
    d.finest = 2;
    d.coarsest = 4;
    const Image src = noise(64, 40, 3, DataType::uint8, 3);
    const Pyramid p = build_mip(src, d);
    const std::vector<Image> s = streamed(src, d, 7);
    for (int k = 2; k <= 4; ++k) CHECK(test::same_pixels(p.levels[std::size_t(k - 2)], s[std::size_t(k)]));
    Image srgb = noise(33, 20, 4, DataType::uint8, 4);
    srgb.spec().colorspace = ColorSpace::srgb;
    check_same(srgb, PyramidOptions{}, 3);
}

TEST_CASE("stream_mip: rows arrive in order but for periodic tops, and memory stays a band", "[pyramid][stream]") {
    const Image src = noise(64, 256, 3, DataType::uint8, 5);
    PyramidOptions o;
    o.filter = Filter::lanczos3;
    std::vector<std::vector<int>> order;
    streamed(src, o, 16, &order);
    for (std::size_t k = 1; k < order.size(); ++k) CHECK(std::is_sorted(order[k].begin(), order[k].end()));
    o.wrap = {WrapMode::periodic, WrapMode::periodic};
    streamed(src, o, 16, &order);
    CHECK(!std::is_sorted(order[1].begin(), order[1].end()));  // the top rows come last
    CHECK(order[1].front() > 0);  // row 0 reads the last rows
    CHECK(mip_stream_bytes(2048, 16384, 3, o, 16) < std::size_t(2048) * 16384 * 3 * 4 / 5);  // rows and weights a level
    CHECK(mip_stream_bytes(8192, 8192, 3, PyramidOptions{}, 32) < std::size_t(8192) * 8192 * 3 * 4 / 20);
}

TEST_CASE("stream_mip: refuses what needs the whole image, and bad values at their band", "[pyramid][stream]") {
    PyramidOptions o;
    o.sharpen = 0.5f;
    CHECK(mip_stream_blocker(o) == "sharpening");
    CHECK_THROWS_AS(stream_mip(4, 4, 1, o, {}, {}), UsageError);
    Image img = noise(8, 8, 1, DataType::float32, 1);
    img.set(3, 5, 0, std::numeric_limits<float>::quiet_NaN());
    CHECK_THROWS_WITH(streamed(img, PyramidOptions{}, 4), Catch::Contains("x=3, y=5, channel 0"));
    img.set(3, 5, 0, 1e35f);
    CHECK_THROWS_WITH(streamed(img, PyramidOptions{}, 4), Catch::Contains("beyond 1e30"));
}
