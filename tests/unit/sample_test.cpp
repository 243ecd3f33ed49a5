#include <parvo/render.h>
#include <parvo/sample.h>

#include "test_util.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

using namespace parvo;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
const Method all_methods[] = {Method::nearest,   Method::bilinear, Method::mip_nearest, Method::trilinear,
                              Method::ripmap,    Method::aniso,    Method::ewa};

// Levels of n×n, n/2×n/2, ... 1×1 filled by f(x, y, level) at texel centres (level-0 units).
template <class F>
std::vector<Image> levels_from(int n, F f) {
    std::vector<Image> out;
    for (int k = 0, s = n; s >= 1; ++k, s /= 2) {
        Image img(s, s, 4, DataType::float32);
        const double scale = double(n) / s;
        for (int y = 0; y < s; ++y)
            for (int x = 0; x < s; ++x) {
                const auto v = f((x + 0.5) * scale, (y + 0.5) * scale, k);
                for (int c = 0; c < 4; ++c) img.set(x, y, c, float(v[c]));
            }
        out.push_back(std::move(img));
    }
    return out;
}

RipMap rip_from(const std::vector<Image>& mip) {  // a RIP map of separable-constant content
    RipMap r;
    r.nx = r.ny = int(mip.size());
    for (int ly = 0; ly < r.ny; ++ly)
        for (int lx = 0; lx < r.nx; ++lx) {
            const Image& a = mip[std::size_t(lx)];
            const Image& b = mip[std::size_t(ly)];
            Image img(a.width(), b.height(), 4, DataType::float32);
            for (int y = 0; y < img.height(); ++y)
                for (int x = 0; x < img.width(); ++x)
                    for (int c = 0; c < 4; ++c) img.set(x, y, c, a.get(0, 0, c));
            r.levels.push_back(std::move(img));
        }
    return r;
}

// Derivatives spanning magnification to beyond the coarsest level, some anisotropic.
std::vector<Derivs> derivative_set(int n) {
    std::vector<Derivs> d = {{0, 0, 0, 0}, {kInf, 0, 0, 0}, {kNaN, 0, 0, 1}, {1e30f, -1e30f, 0, 0}};
    for (double texels : {0.25, 1.0, 3.0, 17.0, 100.0, 5000.0}) {
        const float s = float(texels / n);
        d.push_back({s, 0, 0, s});
        d.push_back({s, s, -s, s});
        d.push_back({s * 8, 0, 0, s});          // 8:1
        d.push_back({s * 1000, 0, 0, s * 1});   // 1000:1
        d.push_back({0, s * 1000, s * 0.5f, 0});
    }
    return d;
}

bool all_finite(const float* p) {
    for (int c = 0; c < 4; ++c)
        if (!std::isfinite(p[c])) return false;
    return true;
}

}  // namespace

TEST_CASE("a constant texture is exact at every method, level and wrap mode", "[sample]") {
    const auto levels = levels_from(64, [](double, double, int) { return std::array<double, 4>{0.3, 0.6, 0.9, 1}; });
    for (WrapMode m : {WrapMode::clamp, WrapMode::periodic, WrapMode::mirror}) {
        Texture mip(levels, Wrap{m, m});
        RipMap rm = rip_from(levels);
        rm.wrap = Wrap{m, m};
        Texture rip(rm);
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> uv(-3.f, 3.f);
        for (Method meth : all_methods) {
            SampleOptions so;
            so.method = meth;
            const Texture& t = meth == Method::ripmap ? rip : mip;
            Sampler s(t, so);
            for (const Derivs& d : derivative_set(64))
                for (int i = 0; i < 20; ++i) {
                    float out[4];
                    s(uv(rng), uv(rng), d, out);
                    CAPTURE(to_string(meth), to_string(m), d.dudx, d.dvdx, d.dudy, d.dvdy);
                    REQUIRE(out[0] == 0.3f);
                    REQUIRE(out[1] == 0.6f);
                    REQUIRE(out[2] == 0.9f);
                    REQUIRE(out[3] == 1.f);
                }
        }
    }
}

TEST_CASE("a linear ramp is reproduced by bilinear and trilinear", "[sample]") {
    // f = 0.1 + 0.5 x/64 + 0.25 y/64 at texel centres: a 2×2 box average of a linear function is
    // its value at the block centre, so every level holds the same continuous ramp.
    auto ramp = [](double x, double y) { return 0.1 + 0.5 * x / 64 + 0.25 * y / 64; };
    const auto levels = levels_from(64, [&](double x, double y, int) {
        return std::array<double, 4>{ramp(x, y), 1 - ramp(x, y), 0.5, 1};
    });
    const Texture tex(levels, Wrap{});
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> uv(0.25f, 0.75f), lod(0.f, 3.f);
    for (Method m : {Method::bilinear, Method::trilinear, Method::mip_nearest, Method::aniso}) {
        SampleOptions so;
        so.method = m;
        Sampler s(tex, so);
        for (int i = 0; i < 500; ++i) {
            const float u = uv(rng), v = uv(rng), texels = std::exp2(lod(rng));
            const Derivs d{texels / 64, 0, 0, texels / 64 / (m == Method::aniso ? 4 : 1)};
            float out[4];
            s(u, v, d, out);
            CAPTURE(to_string(m), u, v, texels);
            REQUIRE(out[0] == Approx(ramp(u * 64, v * 64)).margin(2e-6));
            REQUIRE(out[1] == Approx(1 - ramp(u * 64, v * 64)).margin(2e-6));
        }
    }
    // The same through the pyramid builder (box filter, even sizes).
    Image base = levels[0];
    const Texture built(build_mip(base, PyramidOptions{}));
    SampleOptions so;
    Sampler s(built, so);
    for (int i = 0; i < 200; ++i) {
        const float u = uv(rng), v = uv(rng), texels = std::exp2(lod(rng));
        float out[4];
        s(u, v, Derivs{texels / 64, 0, 0, texels / 64}, out);
        REQUIRE(out[0] == Approx(ramp(u * 64, v * 64)).margin(1e-5));
    }
}

TEST_CASE("wrap modes", "[sample]") {
    auto pattern = [](double x, double y, int) { return std::array<double, 4>{x / 16, y / 16, 0, 1}; };
    const auto levels = levels_from(16, pattern);
    SampleOptions so;
    so.method = Method::bilinear;
    float a[4], b[4];
    {
        const Texture t(levels, Wrap{WrapMode::periodic, WrapMode::periodic});
        Sampler s(t, so);
        s(0.3f, 0.7f, {}, a);
        s(3.3f, -1.3f, {}, b);
        CHECK(a[0] == Approx(b[0]).margin(1e-5));
        CHECK(a[1] == Approx(b[1]).margin(1e-5));
    }
    {
        const Texture t(levels, Wrap{WrapMode::mirror, WrapMode::mirror});
        Sampler s(t, so);
        s(0.3f, 0.7f, {}, a);
        s(-0.3f, 1.3f, {}, b);
        CHECK(a[0] == Approx(b[0]).margin(1e-5));
        CHECK(a[1] == Approx(b[1]).margin(1e-5));
    }
    {
        const Texture t(levels, Wrap{WrapMode::clamp, WrapMode::black});
        Sampler s(t, so);
        s(-5.f, 0.5f, {}, a);
        s(0.f, 0.5f, {}, b);
        CHECK(a[0] == b[0]);
        s(0.5f, 7.f, {}, a);
        CHECK(a[3] == 0.f);
        s(1e30f, -1e30f, {}, a);  // huge coordinates: no overflow in the index arithmetic
        CHECK(all_finite(a));
    }
}

TEST_CASE("degenerate inputs never give NaN", "[sample]") {
    const auto one = levels_from(1, [](double, double, int) { return std::array<double, 4>{0.25, 0.5, 0.75, 1}; });
    const Texture t1(one, Wrap{});
    RipMap r1 = rip_from(one);
    const Texture rip1(r1);
    const auto big = levels_from(256, [](double x, double y, int) {
        return std::array<double, 4>{std::fmod(x, 7) / 7, std::fmod(y, 5) / 5, 1e38, -1e38};
    });
    for (WrapMode m : {WrapMode::black, WrapMode::clamp, WrapMode::periodic, WrapMode::mirror}) {
        const Texture tb(big, Wrap{m, m});
        for (Method meth : all_methods) {
            SampleOptions so;
            so.method = meth;
            Sampler s1(meth == Method::ripmap ? rip1 : t1, so);
            std::unique_ptr<Sampler> sb;
            if (meth != Method::ripmap) sb = std::make_unique<Sampler>(tb, so);
            for (const Derivs& d : derivative_set(256))
                for (float u : {0.5f, -0.001f, 1.f, 1e7f, kNaN, -kInf}) {
                    float out[4];
                    CAPTURE(to_string(meth), to_string(m), u, d.dudx, d.dvdx, d.dudy, d.dvdy);
                    s1(u, 0.5f, d, out);
                    REQUIRE(all_finite(out));
                    if (std::isfinite(u)) REQUIRE(out[0] == 0.25f);  // 1×1: the texel itself
                    if (sb) {
                        (*sb)(u, 0.3f, d, out);
                        REQUIRE(all_finite(out));
                    }
                }
        }
    }
}

TEST_CASE("anisotropic filters average along the major axis only", "[sample]") {
    // R: columns alternating 0/1; G: bands of 24 rows alternating 1/0. Footprint 16×2 texels.
    Image base(256, 256, 4, DataType::float32);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) {
            base.set(x, y, 0, float(x % 2));
            base.set(x, y, 1, float((y / 24) % 2 == 0));
            base.set(x, y, 3, 1.f);
        }
    PyramidOptions po;
    po.wrap = Wrap{WrapMode::periodic, WrapMode::periodic};
    const Texture tex(build_mip(base, po));
    const Derivs d{16.f / 256, 0, 0, 2.f / 256};
    const float u = 0.37f, v = 12.f / 256;  // the middle of a G = 1 band
    float tri[4], an[4], ew[4];
    SampleOptions so;
    Sampler(tex, so)(u, v, d, tri);
    so.method = Method::aniso;
    Sampler(tex, so)(u, v, d, an);
    so.method = Method::ewa;
    Sampler(tex, so)(u, v, d, ew);
    CHECK(an[0] == Approx(0.5).margin(1e-6));
    CHECK(ew[0] == Approx(0.5).margin(0.02));
    CHECK(an[1] > 0.95f);
    CHECK(ew[1] > 0.95f);
    CHECK(tri[1] < an[1] - 0.05f);  // isotropic: the band is blurred by the 16-texel footprint
}

TEST_CASE("loads a tiled MIP file level by level with its wrap modes", "[sample][corpus]") {
    const std::string path = test::corpus_path("openexr-images/MultiResolution/ColorCodedLevels.exr");
    if (path.empty()) return;  // skipped: the process exits 77
    const Texture t = Texture::load(path);
    CHECK(t.levels() == 10);
    CHECK(t.width() == 512);
    CHECK(t.level(9).width == 1);
    CHECK(t.wrap().s == WrapMode::periodic);
    CHECK(t.wrap().t == WrapMode::periodic);
}

namespace {
// Which channels are lit: the hue code of ColorCodedLevels' levels (grey 7, cyan 6, ...).
int hue(const float* c) {
    const float m = std::max({c[0], c[1], c[2]});
    return (c[0] > 0.5f * m) | (c[1] > 0.5f * m) << 1 | (c[2] > 0.5f * m) << 2;
}
}  // namespace

TEST_CASE("ColorCodedLevels on the tilted plane shows the levels the formulas predict", "[sample][corpus]") {
    const std::string path = test::corpus_path("openexr-images/MultiResolution/ColorCodedLevels.exr");
    if (path.empty()) return;  // skipped: the process exits 77
    const Texture tex = Texture::load(path);
    std::vector<int> level_hue;
    for (int k = 0; k < tex.levels(); ++k) {
        double sum[3] = {0, 0, 0};
        const TexLevel& L = tex.level(k);
        for (std::size_t i = 0; i < L.texels.size(); ++i)
            if (i % 4 < 3) sum[i % 4] += L.texels[i];
        const float mean[3] = {float(sum[0]), float(sum[1]), float(sum[2])};
        level_hue.push_back(hue(mean));
    }
    SceneOptions so;
    so.angle = 75;
    so.tiles = 0.5;
    const GBuffer g = rasterize_scene(make_scene(so), 320, 240);
    const double n = tex.width();
    for (LodFormula f : {LodFormula::footprint, LodFormula::euclidean, LodFormula::max}) {
        SampleOptions opt;
        opt.method = Method::mip_nearest;
        opt.lod.formula = f;
        const Sampler sample(tex, opt);
        std::size_t checked = 0, matched = 0;
        std::vector<int> seen(tex.levels(), 0);
        for (const GSample& p : g.px) {
            if (p.w <= 0) continue;
            // The formulas, written out again: per-axis extents du, dv, or the two footprint lengths.
            const double ux = p.d.dudx * n, vx = p.d.dvdx * n, uy = p.d.dudy * n, vy = p.d.dvdy * n;
            const double du = std::max(std::abs(ux), std::abs(uy)), dv = std::max(std::abs(vx), std::abs(vy));
            const double rho = f == LodFormula::euclidean ? std::sqrt(du * du + dv * dv)
                               : f == LodFormula::max     ? std::max(du, dv)
                                                          : std::max(std::hypot(ux, vx), std::hypot(uy, vy));
            const double lambda = std::clamp(std::log2(rho), 0.0, double(tex.levels() - 1));
            if (std::abs(lambda - std::floor(lambda) - 0.5) < 0.1) continue;  // too close to call
            const int level = int(std::lround(lambda));
            float c[4];
            sample(p.u, p.v, p.d, c);
            if (std::max({c[0], c[1], c[2]}) < 0.15f) continue;  // a dark part of the level's pattern
            ++checked;
            ++seen[std::size_t(level)];
            if (hue(c) == level_hue[std::size_t(level)]) ++matched;
        }
        CAPTURE(to_string(f));
        CHECK(checked > 10000);
        CHECK(matched == checked);
        CHECK(std::count_if(seen.begin(), seen.end(), [](int k) { return k > 100; }) >= 4);
    }
}
