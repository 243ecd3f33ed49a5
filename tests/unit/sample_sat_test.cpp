// The sat lookup methods against brute-force double integrals of the texture's level 0.
#include <parvo/error.h>
#include <parvo/sample.h>

#include "test_util.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

using namespace parvo;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
const WrapMode kModes[] = {WrapMode::black, WrapMode::clamp, WrapMode::periodic, WrapMode::mirror};

Texture texture_of(int w, int h, Wrap wrap, const std::function<std::array<double, 4>(int, int)>& f) {
    Image img(w, h, 4, DataType::float32);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const auto v = f(x, y);
            for (int c = 0; c < 4; ++c) img.set(x, y, c, float(v[std::size_t(c)]));
        }
    return Texture(std::vector<Image>{img}, wrap);
}

// Per-axis weights of the texels a filter covers (index before wrapping, weight), summed over
// the texture's own texels in double: the box-reconstructed level 0, as the methods define it.
using Taps = std::vector<std::pair<long, double>>;

double brute(const Texture& t, const Taps& wx, const Taps& wy, int c) {
    const TexLevel& L = t.level(0);
    double s = 0;
    for (const auto& [j, b] : wy)
        for (const auto& [i, a] : wx) {
            const int xi = wrap_index(int(i), L.width, t.wrap().s), yi = wrap_index(int(j), L.height, t.wrap().t);
            if (xi >= 0 && yi >= 0) s += a * b * double(L.texel(xi, yi)[c]);
        }
    return s;
}

Taps box_weights(double lo, double hi) {  // mean over [lo, hi]
    Taps w;
    for (long i = long(std::floor(lo)); double(i) < hi; ++i)
        w.push_back({i, (std::min(hi, double(i + 1)) - std::max(lo, double(i))) / (hi - lo)});
    return w;
}

Taps tent_weights(double c, double h) {  // tent of half-width h (peak 1/h) centred at c
    auto cdf = [h](double x) {
        if (x <= -h) return 0.0;
        if (x >= h) return 1.0;
        return x <= 0 ? (x + h) * (x + h) / (2 * h * h) : 1 - (h - x) * (h - x) / (2 * h * h);
    };
    Taps w;
    for (long i = long(std::floor(c - h)); double(i) < c + h; ++i) w.push_back({i, cdf(double(i + 1) - c) - cdf(double(i) - c)});
    return w;
}

std::array<double, 4> random_texel(std::mt19937& rng) {
    std::uniform_real_distribution<double> v(0, 1);
    return {v(rng), v(rng), v(rng), v(rng)};
}

bool all_finite(const float* p) { return std::all_of(p, p + 4, [](float v) { return std::isfinite(v); }); }

}  // namespace

TEST_CASE("sat is the double box average over the footprint's bounding box", "[sample][sat]") {
    std::mt19937 rng(11);
    for (WrapMode m : kModes) {
        const Texture t = texture_of(37, 23, Wrap{m, m}, [&](int, int) { return random_texel(rng); });
        SampleOptions so;
        so.method = Method::sat;
        const Sampler s(t, so);
        std::uniform_real_distribution<float> uv(-1.5f, 2.5f), texels(-40.f, 40.f);
        for (int k = 0; k < 400; ++k) {
            const float u = uv(rng), v = uv(rng);
            const Derivs d{texels(rng) / 37, texels(rng) / 23, texels(rng) / 37, texels(rng) / 23};
            float out[4];
            s(u, v, d, out);
            // Periodic and mirror lookups fold u, v into [0, 1] first; the box is the same
            // texture region either way.
            double cu = u, cv = v;
            if (m == WrapMode::periodic) cu -= std::floor(cu), cv -= std::floor(cv);
            if (m == WrapMode::mirror) {
                cu -= 2 * std::floor(cu / 2), cv -= 2 * std::floor(cv / 2);
                if (cu > 1) cu = 2 - cu;
                if (cv > 1) cv = 2 - cv;
            }
            const double hx = std::max(0.5, 0.5 * (std::abs(d.dudx) + std::abs(d.dudy)) * 37);
            const double hy = std::max(0.5, 0.5 * (std::abs(d.dvdx) + std::abs(d.dvdy)) * 23);
            const Taps wx = box_weights(cu * 37 - hx, cu * 37 + hx), wy = box_weights(cv * 23 - hy, cv * 23 + hy);
            for (int c = 0; c < 4; ++c) {
                CAPTURE(to_string(m), u, v, d.dudx, d.dvdx, d.dudy, d.dvdy, c);
                REQUIRE(out[c] == Approx(brute(t, wx, wy, c)).margin(2e-6));
            }
        }
    }
}

TEST_CASE("sat magnified is bilinear and sat-tent is the double tent convolution", "[sample][sat]") {
    std::mt19937 rng(5);
    for (WrapMode m : {WrapMode::black, WrapMode::clamp, WrapMode::periodic}) {
        const Texture t = texture_of(29, 40, Wrap{m, m}, [&](int, int) { return random_texel(rng); });
        SampleOptions so;
        so.method = Method::sat;
        const Sampler box(t, so);
        so.method = Method::bilinear;
        const Sampler bil(t, so);
        so.method = Method::sat_tent;
        const Sampler tent(t, so);
        std::uniform_real_distribution<float> uv(-0.3f, 1.3f), texels(-12.f, 12.f);
        for (int k = 0; k < 300; ++k) {
            const float u = uv(rng), v = uv(rng);
            float a[4], b[4];
            box(u, v, Derivs{0.3f / 29, 0, 0, -0.2f / 40}, a);  // under a texel: one-texel box
            bil(u, v, Derivs{}, b);
            for (int c = 0; c < 4; ++c) REQUIRE(a[c] == Approx(b[c]).margin(2e-6));

            const Derivs d{texels(rng) / 29, texels(rng) / 40, texels(rng) / 29, texels(rng) / 40};
            tent(u, v, d, a);
            double cu = u, cv = v;
            if (m == WrapMode::periodic) cu -= std::floor(cu), cv -= std::floor(cv);
            const double hx = std::max(std::sqrt(0.5), std::sqrt(0.5 * (d.dudx * d.dudx + d.dudy * d.dudy)) * 29);
            const double hy = std::max(std::sqrt(0.5), std::sqrt(0.5 * (d.dvdx * d.dvdx + d.dvdy * d.dvdy)) * 40);
            const Taps wx = tent_weights(cu * 29, hx), wy = tent_weights(cv * 40, hy);
            for (int c = 0; c < 4; ++c) {
                CAPTURE(to_string(m), u, v, hx, hy, c);
                REQUIRE(a[c] == Approx(brute(t, wx, wy, c)).margin(1e-6));
            }
        }
    }
    const Texture mirrored = texture_of(4, 4, Wrap{WrapMode::mirror, WrapMode::clamp}, [](int x, int, int = 0) {
        return std::array<double, 4>{x * 0.25, 0, 0, 1};
    });
    SampleOptions so;
    so.method = Method::sat_tent;
    CHECK_THROWS_AS(Sampler(mirrored, so), UsageError);
}

TEST_CASE("sat methods: constants exact, degenerate footprints finite, tables only on request", "[sample][sat]") {
    std::mt19937 rng(2);
    auto flat = [](int, int) { return std::array<double, 4>{0.3, 0.6, 0.9, 1}; };
    auto huge = [&](int x, int y) {  // ±1e38 in R, a grey pair in G and B, opaque
        const double g = random_texel(rng)[0];
        return std::array<double, 4>{(x + y) % 2 ? 1e38 : -1e38, g, g, 1};
    };
    auto grey = [&](int, int) {  // R varies, G repeats it, B and alpha are constant
        const double g = random_texel(rng)[0];
        return std::array<double, 4>{g, g, 0.5, 1};
    };
    const std::vector<Derivs> derivs = {{0, 0, 0, 0},          {kInf, 0, 0, kInf},      {kNaN, 0, 0, 1},
                                        {1e30f, -1e30f, 0, 0}, {-kInf, kNaN, kInf, 0}, {2.f, 0.01f, -0.5f, 3.f},
                                        {1e-30f, 0, 0, 1e-30f}, {0.1f, 0, 0, 100.f}};
    for (Method meth : {Method::sat, Method::sat_tent})
        for (WrapMode m : kModes) {
            if (meth == Method::sat_tent && m == WrapMode::mirror) continue;
            const Texture f = texture_of(45, 17, Wrap{m, m}, flat), n = texture_of(64, 64, Wrap{m, m}, huge);
            const Texture g = texture_of(64, 64, Wrap{m, m}, grey);
            const Texture one = texture_of(1, 1, Wrap{m, m}, [](int, int) { return std::array<double, 4>{0.25, 0.5, 0.75, 1}; });
            SampleOptions so;
            const int order = sat_order(meth);
            {
                const Sampler trilinear(g, so);
                CHECK(g.sat_bytes(order) == 0);  // no sat Sampler yet: no table
            }
            so.method = meth;
            const Sampler sf(f, so), sn(n, so), sg(g, so), s1(one, so);
            for (const Derivs& d : derivs)
                for (float u : {0.5f, -0.001f, 1.f, 1e7f, -3e30f, kNaN, kInf}) {
                    CAPTURE(to_string(meth), to_string(m), u, d.dudx, d.dvdx, d.dudy, d.dvdy);
                    float out[4];
                    sf(u, 0.4f, d, out);
                    REQUIRE(all_finite(out));
                    if (m != WrapMode::black) {  // constant: exact (black edges darken it)
                        REQUIRE(out[0] == 0.3f);
                        REQUIRE(out[1] == 0.6f);
                        REQUIRE(out[2] == 0.9f);
                        REQUIRE(out[3] == 1.f);
                    }
                    sn(u, 0.3f, d, out);
                    REQUIRE(all_finite(out));
                    REQUIRE(out[1] == out[2]);  // the grey pair: one summed channel
                    if (m != WrapMode::black) REQUIRE(out[3] == 1.f);
                    sg(u, 0.7f, d, out);
                    REQUIRE(all_finite(out));
                    REQUIRE(out[0] == out[1]);
                    s1(u, 0.5f, d, out);
                    REQUIRE(all_finite(out));
                    if (m != WrapMode::black && std::isfinite(u)) REQUIRE(out[0] == 0.25f);  // 1×1: the texel
                }
            // Summed: R alone (G repeats it, B and alpha are constant), and with black edges
            // B and alpha too; float32 words at order 1, exact64 at order 2 (small texture).
            const std::size_t channels = m == WrapMode::black ? 3 : 1;
            CHECK(g.sat_bytes(order) == std::size_t(65 * 65) * channels * (order == 1 ? 4 : 8));
            CHECK(g.sat_seconds(order) > 0);
            CHECK(f.sat_bytes(order) == (m == WrapMode::black ? std::size_t(46 * 18 * 4 * (order == 1 ? 4 : 8)) : 0));
        }
}
