#include <parvo/color.h>
#include <parvo/pyramid_stream.h>

#include "test_util.h"

#include <catch2/catch.hpp>

#include <array>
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
std::vector<Image> streamed(const Image& src, const PyramidOptions& o, int band, std::vector<std::vector<int>>* order = nullptr,
                            double max_abs = 0) {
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
        band, max_abs);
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

void check_same(const Image& src, const PyramidOptions& o, int band, double max_abs = 0) {
    const Pyramid p = build_mip(src, o);
    const std::vector<Image> s = streamed(src, o, band, nullptr, max_abs);
    REQUIRE(p.levels.size() == s.size());
    for (std::size_t k = 1; k < s.size(); ++k) {
        INFO("level " << k);
        CHECK(test::same_pixels(p.levels[k], s[k]));
    }
}

// Values near float's range, which build_mip filters in double: ±1e38, ±3e38 (and FLT_MAX), 1e38
// beside 1e-38, and all FLT_MAX (every float sum of two overflows); no alpha (1e38² is inf).
Image wide(int w, int h, int nc, int kind, unsigned seed) {
    Image img(w, h, nc, DataType::float32);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    const float top = std::numeric_limits<float>::max();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) {
                const float r = u(rng), sign = u(rng) < 0.5f ? -1.f : 1.f;
                const float v = kind == 0 ? 1e38f : kind == 1 ? 3e38f : kind == 2 ? (r < 0.4f ? 1e38f * r : 1e-38f * r) : top;
                img.set(x, y, c, kind == 3 ? v : sign * v);
            }
    if (kind == 1) img.set(w / 2, h / 2, 0, top);
    if (kind == 2) img.set(0, h - 1, 0, -1e38f);
    return img;
}

double max_abs(const Image& img) {  // build_mip's measure
    double m = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            for (int c = 0; c < img.channels(); ++c) m = std::max(m, std::abs(double(img.get(x, y, c))));
    return m;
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
    CHECK_THROWS_WITH(streamed(img, PyramidOptions{}, 4), Catch::Contains("beyond 1e30"));  // measured as narrow
    img.set(3, 5, 0, -1e35f);
    CHECK_THROWS_WITH(streamed(img, PyramidOptions{}, 4), Catch::Contains("beyond 1e30"));
    img.set(3, 5, 0, 1e30f);  // float's 1e30 is above 1e30: wide, as build_mip says
    CHECK_THROWS_WITH(streamed(img, PyramidOptions{}, 4), Catch::Contains("beyond 1e30"));
    check_same(img, PyramidOptions{}, 4, max_abs(img));
    img.set(3, 5, 0, std::nextafter(1e30f, 0.f));  // the largest float at most 1e30: narrow
    check_same(img, PyramidOptions{}, 4);
    img.set(6, 7, 0, -std::numeric_limits<float>::infinity());  // non-finite, narrow or wide
    CHECK_THROWS_WITH(streamed(img, PyramidOptions{}, 4), Catch::Contains("x=6, y=7, channel 0"));
    CHECK_THROWS_WITH(streamed(img, PyramidOptions{}, 4, nullptr, 1e35), Catch::Contains("x=6, y=7, channel 0"));
}

TEST_CASE("stream_mip: magnitudes above 1e30 filter in double, as build_mip's", "[pyramid][stream]") {
    const Filter filters[] = {Filter::box,     Filter::lanczos3, Filter::triangle, Filter::kaiser,
                              Filter::mitchell, Filter::bspline,  Filter::gaussian};
    const std::pair<int, int> small[] = {{1, 1}, {1, 9}, {9, 1}, {17, 33}};
    for (int kind = 0; kind < 4; ++kind)
        for (Filter f : filters)
            for (auto [w, h] : small)
                for (Rounding r : {Rounding::down, Rounding::up})
                    for (WrapMode m : wraps) {
                        INFO("kind " << kind << " " << to_string(f) << " " << w << "x" << h << " " << to_string(r)
                                     << " " << to_string(m));
                        const Image img = wide(w, h, std::array{1, 3, 5}[std::size_t(w + kind) % 3], kind, unsigned(w * 7 + h + kind));
                        REQUIRE(filters_in_double(max_abs(img)));
                        PyramidOptions o;
                        o.filter = f;
                        o.rounding = r;
                        o.wrap = {m, WrapMode(3 - int(m))};
                        o.allow_negative = kind == 1 && f == Filter::lanczos3;  // overshoot beyond FLT_MAX: clamped
                        check_same(img, o, f == Filter::box ? 4 : 5, max_abs(img));
                    }
    PyramidOptions c;  // a cascade of a sharp filter: level k+1 from level k's clamped floats
    c.filter = Filter::lanczos3;
    c.construction = Construction::cascade;
    c.wrap = {WrapMode::periodic, WrapMode::mirror};
    for (int kind = 0; kind < 4; ++kind) check_same(wide(40, 23, 3, kind, 11), c, 3, 3e38);
    Image overflow(8, 8, 3, DataType::float32);  // float sums would be inf: the levels stay FLT_MAX
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
            for (int c3 = 0; c3 < 3; ++c3) overflow.set(x, y, c3, 3.4e38f);
    const std::vector<Image> s = streamed(overflow, PyramidOptions{}, 2, nullptr, 3.4e38);
    for (std::size_t k = 1; k < s.size(); ++k) CHECK(find_nonfinite(s[k]).count == 0);
    CHECK(s.back().get(0, 0, 0) == 3.4e38f);
    CHECK(mip_stream_bytes(1024, 1024, 3, c, 32, 1e38) > mip_stream_bytes(1024, 1024, 3, c, 32, 1.0));
}
