// Summed-area tables against brute-force sums: exact modes exactly, float modes within their
// stated bounds, fractional boxes, quads and B-splines against direct integration.
#include "test_util.h"

#include <parvo/error.h>
#include <parvo/io.h>
#include <parvo/sat.h>
#include <parvo/sat_check.h>

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

using namespace parvo;

namespace {

std::uint64_t splitmix(std::uint64_t& s) {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

// Uniform random codes or [bias, bias+scale) floats, fast enough for 8192² images.
Image noise(int w, int h, int c, DataType t, std::uint64_t seed, double scale = 1.0, double bias = 0.0) {
    Image img(w, h, c, t);
    const std::size_t n = std::size_t(w) * c;
    for (int y = 0; y < h; ++y) {
        std::uint64_t s = seed * 1000003ull + std::uint64_t(y);
        if (is_integer(t)) {
            unsigned char* p = img.row<unsigned char>(y);
            const std::size_t bytes = img.row_bytes();
            for (std::size_t i = 0; i < bytes; i += 8) {
                const std::uint64_t r = splitmix(s);
                std::memcpy(p + i, &r, std::min<std::size_t>(8, bytes - i));
            }
        } else if (t == DataType::float32) {
            for (std::size_t i = 0; i < n; ++i) img.row<float>(y)[i] = float(bias + scale * double(splitmix(s) >> 11) * 0x1p-53);
        } else {
            for (std::size_t i = 0; i < n; ++i) img.row<double>(y)[i] = bias + scale * double(splitmix(s) >> 11) * 0x1p-53;
        }
    }
    return img;
}

}  // namespace

TEST_CASE("exact modes give zero error on 8192² 8- and 16-bit input, wrapped corners included", "[sat]") {
    const int n = 8192;
    for (DataType type : {DataType::uint8, DataType::uint16}) {
        const Image img = noise(n, n, 1, type, type == DataType::uint8 ? 1 : 2);
        const long long max_code = type == DataType::uint8 ? 255 : 65535;
        std::mt19937 rng(7);
        __int128 s;
        // exact64 (what auto picks here): every size, the full image included.
        const Sat t64 = build_sat(img);
        REQUIRE(t64.storage() == SatStorage::exact64);
        t64.box_sum_codes(0, 0, n, n, {}, &s);
        CHECK((long long)s == reference_box_codes(img, 0, 0, n, n, 0));
        for (int size : {1, 8, 64, 1000}) {
            std::uniform_int_distribution<int> pos(0, n - size);
            for (int k = 0; k < (size < 1000 ? 200 : 3); ++k) {
                const int x = pos(rng), y = pos(rng);
                t64.box_sum_codes(x, y, x + size, y + size, {}, &s);
                REQUIRE((long long)s == reference_box_codes(img, x, y, x + size, y + size, 0));
            }
        }
        // exact32: far entries' true sums pass 2^32 (their words wrapped), yet boxes up to
        // 2^32 / max code texels stay exact.
        SatOptions o;
        o.storage = SatStorage::exact32;
        const Sat t = build_sat(img, o);
        CHECK(t.max_exact_area() == 4294967295ull / max_code);
        auto entry32 = [&](int x, int y) { std::uint32_t v; std::memcpy(&v, t.entry(x, y), 4); return v; };
        auto entry64 = [&](int x, int y) { std::uint64_t v; std::memcpy(&v, t64.entry(x, y), 8); return v; };
        for (int size : {1, 8, 64}) {
            for (int k = 0; k < 200; ++k) {
                const bool wrapped = k % 2 == 0;  // half of them where every corner wrapped
                std::uniform_int_distribution<int> pos(wrapped ? (type == DataType::uint8 ? 6000 : 1000) : 0, n - size);
                const int x = pos(rng), y = pos(rng);
                if (wrapped) {
                    REQUIRE(entry64(x, y) > (1ull << 32));
                    REQUIRE(entry32(x, y) == std::uint32_t(entry64(x, y)));
                }
                t.box_sum_codes(x, y, x + size, y + size, {}, &s);
                const long long ref = reference_box_codes(img, x, y, x + size, y + size, 0);
                REQUIRE((long long)s == ref);
                double avg, err;
                t.box_average(x, y, x + size, y + size, {}, &avg, &err);
                REQUIRE(std::abs(avg - double(ref) / double(max_code) / (size * size)) <= err);
            }
        }
    }
}

namespace {

const Wrap kWraps[] = {{WrapMode::black, WrapMode::black},
                       {WrapMode::clamp, WrapMode::clamp},
                       {WrapMode::periodic, WrapMode::periodic},
                       {WrapMode::mirror, WrapMode::mirror},
                       {WrapMode::periodic, WrapMode::clamp}};

}  // namespace

TEST_CASE("fractional-corner box average is the exact integral of the box-reconstructed texture", "[sat]") {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-40, 80);
    for (DataType type : {DataType::uint8, DataType::uint16, DataType::float32}) {
        const Image img = noise(37, 23, 3, type, 5);
        for (SatStorage st : {SatStorage::automatic, SatStorage::float64, SatStorage::exact128}) {
            SatOptions o;
            o.storage = st;
            const Sat t = build_sat(img, o);
            for (const Wrap& w : kWraps) {
                for (int k = 0; k < 60; ++k) {
                    double x0 = u(rng), y0 = u(rng);
                    if (w.s == WrapMode::black || w.s == WrapMode::clamp) x0 = std::max(x0, -5.0);
                    double x1 = x0 + std::abs(u(rng)) * (k % 3 ? 0.3 : 1.5);
                    const double y1 = y0 + std::abs(u(rng)) * (k % 2 ? 0.2 : 1.0);
                    if (k % 7 == 0) x1 = std::floor(x0) + 0.875, x0 = std::floor(x0) + 0.5;  // inside one texel
                    double avg[3], err[3];
                    t.box_average(x0, y0, x1, y1, w, avg, err);
                    for (int c = 0; c < 3; ++c) {
                        const double ref = reference_box_average(img, x0, y0, x1, y1, c, w);
                        INFO("type " << to_string(type) << " storage " << to_string(t.storage()) << " wrap "
                                     << to_string(w.s) << " box " << x0 << "," << y0 << " " << x1 << "," << y1);
                        REQUIRE(std::abs(avg[c] - ref) <= err[c] + 1e-15);
                        REQUIRE(std::abs(avg[c] - ref) <= (t.storage() == SatStorage::float32 ? 1e-5 : 1e-9));
                    }
                }
            }
        }
    }
}

TEST_CASE("box averages inside the table without a bound take the four-corner path, same values", "[sat]") {
    std::mt19937 rng(9);
    for (DataType type : {DataType::uint8, DataType::float32}) {
        const Image img = noise(61, 40, 2, type, 6, 2.0, -0.5);
        for (SatStorage st : {SatStorage::automatic, SatStorage::float64, SatStorage::exact64}) {
            SatOptions o;
            o.storage = st;
            const Sat t = build_sat(img, o);
            std::uniform_real_distribution<double> x(0, 61), y(0, 40);
            for (int k = 0; k < 300; ++k) {
                double x0 = x(rng), x1 = x(rng), y0 = y(rng), y1 = y(rng);
                if (k % 5 == 0) x1 = std::floor(x0) + 0.75, x0 = std::floor(x0) + 0.25;  // inside one texel
                if (k % 7 == 0) y1 = y0;                                                // zero height
                if (k % 11 == 0) x0 = 0, x1 = std::ceil(x1);                           // integer corners
                double fast[2], general[2], err[2];
                t.box_average(x0, y0, x1, y1, {}, fast);
                t.box_average(x0, y0, x1, y1, {}, general, err);
                for (int c = 0; c < 2; ++c) {
                    INFO(to_string(type) << " " << to_string(t.storage()) << " " << x0 << "," << y0 << " " << x1 << "," << y1);
                    REQUIRE(std::abs(fast[c] - general[c]) <= err[c]);
                    REQUIRE(std::abs(fast[c] - reference_box_average(img, x0, y0, x1, y1, c, {})) <= err[c] + 1e-15);
                }
            }
        }
    }
}

TEST_CASE("integer boxes across periodic edges and larger than the image are exact", "[sat]") {
    const Image img = noise(19, 11, 2, DataType::uint16, 9);
    const Sat t = build_sat(img);
    std::mt19937 rng(5);
    std::uniform_int_distribution<long> pos(-100, 100), len(0, 60);
    for (const Wrap& w : kWraps) {
        for (int k = 0; k < 300; ++k) {
            const long x0 = pos(rng), y0 = pos(rng), x1 = x0 + len(rng), y1 = y0 + len(rng);
            double s[2];
            t.box_sum(x0, y0, x1, y1, w, s);
            for (int c = 0; c < 2; ++c) {
                const double ref = reference_box_sum(img, x0, y0, x1, y1, c, w);
                REQUIRE(std::abs(s[c] - ref) <= 1e-12 * std::max(1.0, ref));
            }
        }
    }
}

TEST_CASE("quad footprint average is the exact integral over the quad", "[sat]") {
    const Image img = noise(29, 17, 2, DataType::uint8, 13);
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(-10, 40), r(0.2, 12);
    for (SatStorage st : {SatStorage::automatic, SatStorage::float32}) {
        SatOptions o;
        o.storage = st;
        const Sat t = build_sat(img, o);
        for (const Wrap& w : kWraps) {
            for (int k = 0; k < 40; ++k) {
                // A random star-shaped quad: four angles in order around a centre (convex or not).
                const double cx = u(rng), cy = u(rng);
                std::array<double, 4> ang;
                for (auto& a : ang) a = std::uniform_real_distribution<double>(0, 2 * M_PI)(rng);
                std::sort(ang.begin(), ang.end());
                std::array<Vec2, 4> q;
                for (int i = 0; i < 4; ++i) {
                    const double rr = r(rng);
                    q[i] = {cx + rr * std::cos(ang[i]), cy + rr * std::sin(ang[i]) * (k % 3 ? 1.0 : 0.1)};
                }
                if (k % 5 == 0) std::reverse(q.begin(), q.end());  // either orientation
                double avg[2], err[2];
                t.quad_average(q, w, avg, err);
                for (int c = 0; c < 2; ++c) {
                    const double ref = reference_quad_average(img, q, c, w);
                    INFO("storage " << to_string(t.storage()) << " wrap " << to_string(w.s) << " k " << k);
                    REQUIRE(std::abs(avg[c] - ref) <= err[c] + 1e-12);
                    REQUIRE(std::abs(avg[c] - ref) <= (t.storage() == SatStorage::float32 ? 1e-4 : 1e-10));
                }
            }
        }
    }
    // An axis-aligned quad equals the box; a degenerate one falls back to its bounding box.
    const Sat t = build_sat(img);
    double a[2], b[2];
    t.quad_average({{{2.5, 3.25}, {9.75, 3.25}, {9.75, 8.5}, {2.5, 8.5}}}, {}, a, nullptr);
    t.box_average(2.5, 3.25, 9.75, 8.5, {}, b, nullptr);
    CHECK(a[0] == Approx(b[0]).epsilon(1e-13));
    t.quad_average({{{2, 3}, {6, 5}, {10, 7}, {4, 4}}}, {}, a, nullptr);
    CHECK(std::isfinite(a[0]));
}

TEST_CASE("tent and quadratic B-spline by repeated integration equal direct convolution", "[sat]") {
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> u(-15, 60), hw(0.05, 9);
    for (DataType type : {DataType::uint8, DataType::uint16, DataType::float32}) {
        const Image img = noise(41, 26, 2, type, 29);
        for (int order : {2, 3}) {
            SatOptions o;
            o.order = order;
            const Sat t = build_sat(img, o);
            for (const Wrap& w : {kWraps[0], kWraps[1], kWraps[2], kWraps[4]}) {
                for (int k = 0; k < 40; ++k) {
                    for (int m = 1; m <= order; ++m) {
                        Vec2 c{u(rng), u(rng)}, h{hw(rng), hw(rng)};
                        if (k % 4 == 0) c = {std::round(c.x), std::round(c.y)}, h = {std::round(h.x) + 1, std::round(h.y) + 1};
                        double avg[2], err[2];
                        t.bspline_average(m, c, h, w, avg, err);
                        for (int ch = 0; ch < 2; ++ch) {
                            const double ref = reference_bspline(img, m, c, h, ch, w);
                            INFO("type " << to_string(type) << " order " << order << " m " << m << " wrap "
                                         << to_string(w.s) << " c " << c.x << "," << c.y << " h " << h.x << "," << h.y);
                            REQUIRE(std::abs(avg[ch] - ref) <= err[ch] + 1e-13);
                            REQUIRE(std::abs(avg[ch] - ref) <= 1e-9);
                        }
                    }
                }
            }
        }
    }
}

TEST_CASE("float tables stay within their stated bounds at 4096² and 16384x1024", "[sat]") {
    for (auto [w, h, bias] : {std::tuple{4096, 4096, 0.0}, std::tuple{4096, 4096, 1000.0}, std::tuple{16384, 1024, 0.0}}) {
        const Image img = noise(w, h, 1, DataType::float32, 31, 1.0, bias);  // bias: what the offset is for
        struct Box {
            int x, y, sx, sy;
            double ref;
        };
        std::vector<Box> boxes;
        std::mt19937 rng(37);
        for (int size : {1, 8, 64, 1024, 0})
            for (int k = 0; k < (size == 0 ? 1 : size >= 1024 ? 2 : 60); ++k) {
                const int sx = size ? size : w, sy = size ? std::min(size, h) : h;
                const int x = std::uniform_int_distribution<int>(0, w - sx)(rng);
                const int y = std::uniform_int_distribution<int>(0, h - sy)(rng);
                boxes.push_back({x, y, sx, sy, reference_box_sum(img, x, y, x + sx, y + sy, 0, {})});
            }
        for (SatStorage st : {SatStorage::float32, SatStorage::float64}) {
            SatOptions o;
            o.storage = st;
            const Sat t = build_sat(img, o);
            double worst_texel = 0;
            for (const Box& b : boxes) {
                double got, err;
                t.box_sum(b.x, b.y, b.x + b.sx, b.y + b.sy, {}, &got, &err);
                INFO(to_string(st) << " " << w << "x" << h << " bias " << bias << " box " << b.sx << "x" << b.sy);
                REQUIRE(std::abs(got - b.ref) <= err);
                REQUIRE(err <= 4 * t.entry_error(0) * (1 + 1e-9) + 1e-6 * std::abs(b.ref));
                if (b.sx == 1) worst_texel = std::max(worst_texel, std::abs(got - b.ref));
            }
            // cv::integral's plain float32 table is off by up to 0.54 per texel here.
            CHECK(worst_texel < (st == SatStorage::float32 ? 2e-3 : 1e-9) * (1 + bias));
        }
    }
}

TEST_CASE("order 2 of an 8-bit 4096² image needs more than a double, and exact64 keeps it exact", "[sat]") {
    const int n = 4096;
    Image img = noise(n, n, 1, DataType::uint8, 41);
    for (int y = 0; y < n; ++y)  // codes 128..255, so the far entries pass 2^53
        for (int x = 0; x < n; ++x) img.row<std::uint8_t>(y)[x] |= 0x80;
    SatOptions o;
    o.order = 2;
    const Sat t = build_sat(img, o);
    REQUIRE(t.storage() == SatStorage::exact64);
    std::uint64_t corner;
    std::memcpy(&corner, t.entry(n, n), 8);
    CHECK(double(corner) > 0x1p53);  // ~191 (4096²/2)²; all-white 255 (4096²/2)² = 2^54
    CHECK(exact_bits_needed(n, n, 255, 3, false) > 64);
    std::mt19937 rng(43);
    for (int k = 0; k < 40; ++k) {
        // Centres near the far corner, where entries are largest.
        const Vec2 c{std::uniform_real_distribution<double>(3800, 4090)(rng), std::uniform_real_distribution<double>(3800, 4090)(rng)};
        const Vec2 h{std::uniform_real_distribution<double>(0.5, 6)(rng), std::uniform_real_distribution<double>(0.5, 6)(rng)};
        double got, err;
        t.bspline_average(2, c, h, {}, &got, &err);
        const double ref = reference_bspline(img, 2, c, h, 0, {});
        REQUIRE(std::abs(got - ref) <= err + 1e-14);
        REQUIRE(std::abs(got - ref) <= 1e-12);
        t.box_average(c.x - h.x, c.y - h.y, c.x + h.x, c.y + h.y, {}, &got, &err);
        REQUIRE(std::abs(got - reference_box_average(img, c.x - h.x, c.y - h.y, c.x + h.x, c.y + h.y, 0, {})) <= 1e-12);
    }
    o.order = 3;
    const Sat t3 = build_sat(img, o);
    REQUIRE(t3.storage() == SatStorage::exact128);
    for (int k = 0; k < 10; ++k) {
        const Vec2 c{std::uniform_real_distribution<double>(3900, 4090)(rng), 4000.5}, h{2.75, 1.5};
        double got, err;
        t3.bspline_average(3, c, h, {WrapMode::clamp, WrapMode::clamp}, &got, &err);
        REQUIRE(std::abs(got - reference_bspline(img, 3, c, h, 0, {WrapMode::clamp, WrapMode::clamp})) <= 1e-12);
    }
}

TEST_CASE("non-finite input is reported with count and place, or repaired", "[sat]") {
    Image img = noise(9, 7, 2, DataType::float32, 47);
    img.row<float>(3)[5 * 2 + 1] = std::numeric_limits<float>::quiet_NaN();
    img.row<float>(6)[0] = -std::numeric_limits<float>::infinity();
    try {
        build_sat(img);
        FAIL("no error");
    } catch (const Error& e) {
        const std::string m = e.what();
        CHECK(m.find("2 non-finite") != std::string::npos);
        CHECK(m.find("x=5, y=3, channel A") != std::string::npos);  // two channels: Y, A
    }
    SatOptions o;
    o.fix_nan = FixNan::black;
    const Sat t = build_sat(img, o);
    CHECK(t.repaired() == 2);
    Image zeroed = img;
    zeroed.row<float>(3)[5 * 2 + 1] = 0;
    zeroed.row<float>(6)[0] = 0;
    double a[2], b[2];
    t.box_average(0, 0, 9, 7, {}, a);
    build_sat(zeroed).box_average(0, 0, 9, 7, {}, b);
    CHECK(a[0] == Approx(b[0]).epsilon(1e-12));
    CHECK(a[1] == Approx(b[1]).epsilon(1e-12));
    o.fix_nan = FixNan::box3;
    const Sat t3 = build_sat(img, o);
    double v[2];
    t3.box_average(5, 3, 6, 4, {}, v);
    double mean = 0;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            if (dx || dy) mean += img.row<float>(3 + dy)[(5 + dx) * 2 + 1] / 8.0;
    CHECK(v[1] == Approx(mean).epsilon(1e-6));
}

TEST_CASE("overflowing float sums are detected, not written as inf", "[sat]") {
    Image img(300, 200, 1, DataType::float32);
    for (int y = 0; y < 200; ++y)
        for (int x = 0; x < 300; ++x) img.row<float>(y)[x] = (x < 150 ? 1.0e38f : -3.0e37f) * float(1 + (x + y) % 3);
    SatOptions o;
    o.storage = SatStorage::float32;
    CHECK_THROWS_WITH(build_sat(img, o), Catch::Contains("overflows") && Catch::Contains("float64"));
    const Sat t = build_sat(img);  // automatic: float64, and says why
    CHECK(t.storage() == SatStorage::float64);
    CHECK(t.note().find("overflow") != std::string::npos);
    CHECK(t.nonfinite_entries() == 0);
    double got, err;
    t.box_sum(10, 20, 160, 90, {}, &got, &err);
    const double ref = reference_box_sum(img, 10, 20, 160, 90, 0, {});
    CHECK(std::isfinite(got));
    CHECK(std::abs(got - ref) <= err);
    Image dbl(4, 4, 1, DataType::float64);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) dbl.row<double>(y)[x] = 1.5e308;
    CHECK_THROWS_WITH(build_sat(dbl), Catch::Contains("overflows"));
}

TEST_CASE("every storage round-trips through its OpenEXR layout", "[sat]") {
    const auto dir = test::temp_dir("sat_io");
    const Image u8 = noise(23, 17, 3, DataType::uint8, 53), f = noise(23, 17, 2, DataType::float32, 59);
    struct Run {
        const Image* img;
        SatStorage st;
        int order;
    };
    for (const Run& r : {Run{&u8, SatStorage::exact32, 1}, Run{&u8, SatStorage::exact64, 1}, Run{&u8, SatStorage::exact64, 2},
                         Run{&u8, SatStorage::exact128, 3}, Run{&f, SatStorage::float32, 1}, Run{&f, SatStorage::float64, 1},
                         Run{&f, SatStorage::exact128, 2}}) {
        SatOptions o;
        o.storage = r.st;
        o.order = r.order;
        const Sat t = build_sat(*r.img, o);
        const std::string path = (dir / (std::string(to_string(r.st)) + std::to_string(r.order) + ".exr")).string();
        write_sat(path, t);
        const Sat back = read_sat(path);
        INFO(to_string(r.st) << " order " << r.order);
        REQUIRE(back.storage() == t.storage());
        REQUIRE(back.order() == t.order());
        REQUIRE(back.channel_names() == t.channel_names());
        REQUIRE(back.width() == t.width());
        CHECK(back.unit() == t.unit());
        CHECK(back.entry_error(0) == t.entry_error(0));
        for (int y = 0; y <= t.height(); ++y)
            REQUIRE(std::memcmp(back.entry(0, y), t.entry(0, y), t.word_bytes() * t.channels() * (t.width() + 1)) == 0);
        // The file is an ordinary EXR: UINT or FLOAT channels, names as documented.
        const ImageInfo info = probe_image(path);
        CHECK(info.spec.width == 23);
        CHECK(info.spec.metadata.count("parvo:sat") == 1);
    }
    CHECK_THROWS_AS(write_sat((dir / "t.tif").string(), build_sat(u8)), UsageError);
    write_image((dir / "plain.exr").string(), f);
    CHECK_THROWS_WITH(read_sat((dir / "plain.exr").string()), Catch::Contains("not a parvo summed-area table"));
}

TEST_CASE("1x1, 1xN, Nx1 and odd sizes", "[sat]") {
    for (auto [w, h] : {std::pair{1, 1}, std::pair{1, 13}, std::pair{13, 1}, std::pair{7, 5}}) {
        const Image img = noise(w, h, 1, DataType::uint16, 61 + w);
        SatOptions o;
        o.order = 3;
        const Sat t = build_sat(img, o);
        std::mt19937 rng(67);
        for (const Wrap& wr : {kWraps[1], kWraps[2]}) {
            for (int k = 0; k < 30; ++k) {
                const double x0 = std::uniform_real_distribution<double>(-3, w + 3)(rng);
                const double y0 = std::uniform_real_distribution<double>(-3, h + 3)(rng);
                const double x1 = x0 + std::uniform_real_distribution<double>(0, 5)(rng), y1 = y0 + 0.7;
                double got, err;
                t.box_average(x0, y0, x1, y1, wr, &got, &err);
                REQUIRE(std::abs(got - reference_box_average(img, x0, y0, x1, y1, 0, wr)) <= 1e-12);
                for (int m : {2, 3}) {
                    const Vec2 c{x0, y0}, hh{0.3 + (x1 - x0), 1.25};
                    t.bspline_average(m, c, hh, wr, &got, &err);
                    INFO(w << "x" << h << " m " << m << " wrap " << to_string(wr.s));
                    REQUIRE(std::abs(got - reference_bspline(img, m, c, hh, 0, wr)) <= 1e-11);
                }
            }
        }
    }
}

TEST_CASE("options are checked, memory is capped, rebuilds recycle, floats are deterministic", "[sat]") {
    const Image img = noise(64, 48, 2, DataType::float32, 71);
    SatOptions o;
    o.order = 4;
    CHECK_THROWS_AS(build_sat(img, o), UsageError);
    o.order = 2;
    o.storage = SatStorage::float32;
    CHECK_THROWS_AS(build_sat(img, o), UsageError);
    o = {};
    o.max_memory = 1000;
    CHECK_THROWS_WITH(build_sat(img, o), Catch::Contains("memory cap"));
    o = {};
    const Sat t = build_sat(img, o);
    double v[2];
    CHECK_THROWS_AS(t.bspline_average(2, {3, 3}, {2, 2}, {}, v), UsageError);
    o.order = 2;
    CHECK_THROWS_AS(build_sat(img, o).bspline_average(2, {3, 3}, {2, 2}, {WrapMode::mirror, WrapMode::mirror}, v),
                    UsageError);
    // Same bytes with one thread as with all of them, and when recycling the buffer.
    Sat a = build_sat(img);
    const void* mem = a.entry(0, 0);
    Sat b;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        b = build_sat(img);
    }
    for (int y = 0; y <= 48; ++y) REQUIRE(std::memcmp(a.entry(0, y), b.entry(0, y), 4 * 2 * 65) == 0);
    Sat c = build_sat(img, {}, std::move(a));
    CHECK(c.entry(0, 0) == mem);
    for (int y = 0; y <= 48; ++y) REQUIRE(std::memcmp(c.entry(0, y), b.entry(0, y), 4 * 2 * 65) == 0);
    // Non-finite coordinates give NaN, never a crash.
    c.box_average(std::nan(""), 0, 1, 1, {}, v);
    CHECK(std::isnan(v[0]));
}

TEST_CASE("the references themselves: constants, areas, weights", "[sat]") {
    Image img(5, 4, 1, DataType::float32);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 5; ++x) img.row<float>(y)[x] = 0.25f;
    const Wrap p{WrapMode::periodic, WrapMode::periodic};
    CHECK(reference_box_average(img, -3.3, 1.2, 17.9, 2.1, 0, p) == Approx(0.25).epsilon(1e-15));
    CHECK(reference_quad_average(img, {{{-2, -1}, {9, 0.5}, {7, 8}, {0, 6}}}, 0, p) == Approx(0.25).epsilon(1e-13));
    CHECK(reference_bspline(img, 3, {1.3, 2.2}, {4.1, 0.7}, 0, p) == Approx(0.25).epsilon(1e-13));
    img.row<float>(1)[2] = 1.25f;  // one bright texel: the reference must weigh it by overlap
    CHECK(reference_box_average(img, 1.5, 1.0, 2.5, 2.0, 0, {}) == Approx(0.75).epsilon(1e-15));
    CHECK(reference_quad_average(img, {{{2, 1}, {3, 1}, {2, 2}, {2, 2}}}, 0, {}) == Approx(1.25).epsilon(1e-13));
}


TEST_CASE("AVX-512, AVX2 and scalar builders, streamed or not, give the same bits", "[sat]") {
    // Strips of 5 and 6 rows; width 1030 starts the rows on every 16-byte phase of a cache line.
    for (auto [c, h, w] : {std::tuple{1, 37, 1027}, std::tuple{4, 37, 1027}, std::tuple{1, 45, 1027}, std::tuple{2, 45, 1027},
                           std::tuple{4, 45, 1030}}) {
        for (DataType type : {DataType::uint8, DataType::float32}) {
            const Image img = noise(w, h, c, type, 73 + c, 3.0, -1.0);
            for (SatStorage st : {SatStorage::automatic, SatStorage::float64}) {
                SatOptions o;
                o.storage = st;
                const Sat simd = build_sat(img, o);
                auto with = [&](std::initializer_list<std::pair<const char*, const char*>> env) {
                    std::vector<std::unique_ptr<test::ScopedEnv>> set;
                    for (const auto& [name, value] : env) set.push_back(std::make_unique<test::ScopedEnv>(name, value));
                    return build_sat(img, o);
                };
                const Sat avx2 = with({{"PARVO_NO_AVX512", "1"}});  // AVX2 where AVX-512 would be used
                const Sat scalar = with({{"PARVO_NO_SIMD", "1"}});
                // Streaming stores, column sums in a buffer.
                const Sat streamed = with({{"PARVO_SAT_STREAM", "1"}});
                const Sat streamed_scalar = with({{"PARVO_SAT_STREAM", "1"}, {"PARVO_NO_SIMD", "1"}});
                INFO(c << " channels " << to_string(type) << " " << to_string(simd.storage()));
                for (int y = 0; y <= img.height(); ++y) {
                    const std::size_t row = simd.word_bytes() * c * std::size_t(w + 1);
                    REQUIRE(std::memcmp(simd.entry(0, y), scalar.entry(0, y), row) == 0);
                    REQUIRE(std::memcmp(simd.entry(0, y), avx2.entry(0, y), row) == 0);
                    REQUIRE(std::memcmp(simd.entry(0, y), streamed.entry(0, y), row) == 0);
                    REQUIRE(std::memcmp(simd.entry(0, y), streamed_scalar.entry(0, y), row) == 0);
                }
                CHECK(simd.entry_error(0) == scalar.entry_error(0));
            }
        }
    }
}
