// Summed-area tables against brute-force sums: exact modes exactly, float modes within their
// stated bounds, fractional boxes, quads and B-splines against direct integration.
#include "test_util.h"

#include <parvo/error.h>
#include <parvo/io.h>
#include <parvo/sat.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

using namespace parvo;

namespace {

std::uint64_t splitmix(std::uint64_t& s) {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

// Uniform random codes or [0,1) floats, fast enough for 8192² images.
Image noise(int w, int h, int c, DataType t, std::uint64_t seed, double scale = 1.0, double bias = 0.0) {
    Image img(w, h, c, t);
    for (int y = 0; y < h; ++y) {
        std::uint64_t s = seed * 1000003ull + std::uint64_t(y);
        const std::size_t n = std::size_t(w) * c;
        switch (t) {
            case DataType::uint8: for (std::size_t i = 0; i < n; ++i) img.row<std::uint8_t>(y)[i] = std::uint8_t(splitmix(s)); break;
            case DataType::uint16: for (std::size_t i = 0; i < n; ++i) img.row<std::uint16_t>(y)[i] = std::uint16_t(splitmix(s)); break;
            case DataType::uint32: for (std::size_t i = 0; i < n; ++i) img.row<std::uint32_t>(y)[i] = std::uint32_t(splitmix(s)); break;
            case DataType::float32:
                for (std::size_t i = 0; i < n; ++i)
                    img.row<float>(y)[i] = float(bias + scale * double(splitmix(s) >> 11) * 0x1p-53);
                break;
            case DataType::float64:
                for (std::size_t i = 0; i < n; ++i) img.row<double>(y)[i] = bias + scale * double(splitmix(s) >> 11) * 0x1p-53;
                break;
            default: FAIL("unsupported");
        }
    }
    return img;
}

long wrap_i(long i, long n, WrapMode m) {
    switch (m) {
        case WrapMode::black: return (i < 0 || i >= n) ? -1 : i;
        case WrapMode::clamp: return std::clamp(i, 0L, n - 1);
        case WrapMode::periodic: return ((i % n) + n) % n;
        case WrapMode::mirror: {
            long r = ((i % (2 * n)) + 2 * n) % (2 * n);
            return r < n ? r : 2 * n - 1 - r;
        }
    }
    return -1;
}

// The value as Image::get_row gives it, in double, with wrap (0 outside for black).
double texel(const Image& img, long x, long y, int c, Wrap w) {
    const long xi = wrap_i(x, img.width(), w.s), yi = wrap_i(y, img.height(), w.t);
    if (xi < 0 || yi < 0) return 0.0;
    const std::size_t i = std::size_t(xi) * img.channels() + c;
    switch (img.storage()) {
        case DataType::uint8: return img.row<std::uint8_t>(int(yi))[i] / 255.0;
        case DataType::uint16: return img.row<std::uint16_t>(int(yi))[i] / 65535.0;
        case DataType::uint32: return img.row<std::uint32_t>(int(yi))[i] / 4294967295.0;
        case DataType::float32: return img.row<float>(int(yi))[i];
        case DataType::float64: return img.row<double>(int(yi))[i];
        default: return img.get(int(xi), int(yi), c);
    }
}

long long code(const Image& img, long x, long y, int c) {
    const std::size_t i = std::size_t(x) * img.channels() + c;
    switch (img.storage()) {
        case DataType::uint8: return img.row<std::uint8_t>(int(y))[i];
        case DataType::uint16: return img.row<std::uint16_t>(int(y))[i];
        default: return img.row<std::uint32_t>(int(y))[i];
    }
}

long long brute_codes(const Image& img, long x0, long y0, long x1, long y1, int c) {
    long long s = 0;
    for (long y = y0; y < y1; ++y)
        for (long x = x0; x < x1; ++x) s += code(img, x, y, c);
    return s;
}

// Compensated sum of values over an integer box with wrap.
double brute_sum(const Image& img, long x0, long y0, long x1, long y1, int c, Wrap w) {
    long double s = 0;
    for (long y = y0; y < y1; ++y)
        for (long x = x0; x < x1; ++x) s += texel(img, x, y, c, w);
    return double(s);
}

// Exact integral of the box-reconstructed texture over [x0,x1)x[y0,y1), divided by the area.
double brute_box_average(const Image& img, double x0, double y0, double x1, double y1, int c, Wrap w) {
    long double s = 0;
    for (long y = long(std::floor(y0)); double(y) < y1; ++y) {
        const double oy = std::min(y1, double(y + 1)) - std::max(y0, double(y));
        for (long x = long(std::floor(x0)); double(x) < x1; ++x) {
            const double ox = std::min(x1, double(x + 1)) - std::max(x0, double(x));
            s += (long double)(ox * oy) * texel(img, x, y, c, w);
        }
    }
    return double(s / ((x1 - x0) * (y1 - y0)));
}

}  // namespace

TEST_CASE("exact32 box sums are exact even where corner entries wrapped (8192² 8-bit)", "[sat]") {
    const int n = 8192;
    const Image img = noise(n, n, 1, DataType::uint8, 1);
    SatOptions o;
    o.storage = SatStorage::exact32;
    const Sat t = build_sat(img, o);
    REQUIRE(t.storage() == SatStorage::exact32);
    CHECK(t.max_exact_area() == 4294967295ull / 255);
    // The bottom-right corner's true sum is ~8.6e9: its stored word wrapped.
    std::uint32_t corner;
    std::memcpy(&corner, t.entry(n, n), 4);
    const long long full = brute_codes(img, 0, 0, n, n, 0);
    CHECK(full > (1ll << 32));
    CHECK(corner == std::uint32_t(full));
    std::mt19937 rng(7);
    for (int size : {1, 8, 64}) {
        for (int k = 0; k < 300; ++k) {
            const bool wrapped_region = k % 2 == 0;  // half of the boxes where every corner wrapped
            std::uniform_int_distribution<int> pos(wrapped_region ? 6000 : 0, n - size);
            const int x = pos(rng), y = pos(rng);
            __int128 s;
            t.box_sum_codes(x, y, x + size, y + size, {}, &s);
            REQUIRE((long long)s == brute_codes(img, x, y, x + size, y + size, 0));
            double avg, err;
            t.box_average(x, y, x + size, y + size, {}, &avg, &err);
            REQUIRE(std::abs(avg - double(brute_codes(img, x, y, x + size, y + size, 0)) / 255.0 / (size * size)) <= err);
        }
    }
}

TEST_CASE("exact64 is exact for every box size including the full image (8192² 8- and 16-bit)", "[sat]") {
    const int n = 8192;
    for (DataType type : {DataType::uint8, DataType::uint16}) {
        const Image img = noise(n, n, 1, type, 2);
        const Sat t = build_sat(img);
        REQUIRE(t.storage() == SatStorage::exact64);
        __int128 s;
        t.box_sum_codes(0, 0, n, n, {}, &s);
        CHECK((long long)s == brute_codes(img, 0, 0, n, n, 0));
        std::mt19937 rng(11);
        for (int size : {1, 8, 64}) {
            std::uniform_int_distribution<int> pos(0, n - size);
            for (int k = 0; k < 200; ++k) {
                const int x = pos(rng), y = pos(rng);
                t.box_sum_codes(x, y, x + size, y + size, {}, &s);
                REQUIRE((long long)s == brute_codes(img, x, y, x + size, y + size, 0));
            }
        }
        if (type == DataType::uint16) {
            // 16-bit 64×64 boxes still fit 32 bits although most exact32 corners wrapped.
            SatOptions o;
            o.storage = SatStorage::exact32;
            const Sat t32 = build_sat(img, o);
            std::uniform_int_distribution<int> pos(4000, n - 64);
            for (int k = 0; k < 200; ++k) {
                const int x = pos(rng), y = pos(rng);
                t32.box_sum_codes(x, y, x + 64, y + 64, {}, &s);
                REQUIRE((long long)s == brute_codes(img, x, y, x + 64, y + 64, 0));
            }
        }
    }
}
