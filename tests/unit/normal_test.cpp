// Height → normal: unit ramp gain, accuracy against analytic fields, signs, seams, alignment,
// encodings, quantization warning, normal-map pyramids.
#include <parvo/mknormal.h>
#include <parvo/normal.h>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <functional>

#include "test_util.h"

using namespace parvo;

namespace {

Image field(int w, int h, const std::function<double(double, double)>& f, DataType t = DataType::float32) {
    Image img(w, h, 1, DataType::float32);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.row<float>(y)[x] = float(f(x, y));
    return t == DataType::float32 ? img : img.converted(t);
}

double angle_deg(double ax, double ay, double az, double bx, double by, double bz) {
    const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;  // atan2: exact near 0
    return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz) * 180 / M_PI;
}

const DerivKernel all_kernels[] = {DerivKernel::central, DerivKernel::sobel, DerivKernel::prewitt, DerivKernel::scharr,
                                   DerivKernel::gaussian};

}  // namespace

TEST_CASE("every kernel has unit gain on a ramp", "[normal]") {
    for (DerivKernel k : all_kernels)
        for (double sigma : {0.7, 1.0, 2.5}) {
            const DerivativeTaps t = derivative_taps(k, sigma);
            double dg = 0, ss = 0;
            for (int i = 0; i < int(t.d.size()); ++i) dg += (i - t.radius) * t.d[i], ss += t.s[i];
            CHECK(dg == Approx(1).margin(1e-12));
            CHECK(ss == Approx(1).margin(1e-12));
            const Image img = field(24, 20, [](double x, double y) { return 0.3 * x - 0.7 * y + 2; });
            const auto hp = height_plane(img, HeightChannel::luma);
            std::vector<float> gx(hp.size()), gy(hp.size());
            height_gradient(hp.data(), 24, 20, t, {}, gx.data(), gy.data());
            CHECK(gx[10 * 24 + 12] == Approx(0.3).margin(1e-5));
            CHECK(gy[10 * 24 + 12] == Approx(-0.7).margin(1e-5));
        }
}

TEST_CASE("accuracy against analytic plane waves and a Gaussian bump", "[normal]") {
    const double freqs[] = {0.2, 0.4, 0.8, 1.2};
    std::string table =
        "| kernel | field | max normal angle (deg) | max gradient-direction error (deg) |\n| --- | --- | ---: | ---: |\n";
    std::map<std::pair<DerivKernel, double>, AnalyticError> acc;
    for (DerivKernel k : all_kernels) {
        NormalOptions o;
        o.kernel = k;
        for (double w : freqs) {
            const AnalyticError e = analytic_wave_error(o, w);
            acc[{k, w}] = e;
            table += fmt::format("| {} | wave {:.1f} rad/texel | {:.3f} | {:.3f} |\n", to_string(k), w, e.normal_deg,
                                 e.direction_deg);
        }
        const AnalyticError b = analytic_bump_error(o);
        table += fmt::format("| {} | Gaussian bump σ=5 | {:.3f} | {:.3f} |\n", to_string(k), b.normal_deg, b.direction_deg);
        CHECK(b.normal_deg < 1.0);
        o.convention = NormalConvention::dx;  // the exact normals follow the convention too
        CHECK(analytic_bump_error(o).normal_deg == Approx(b.normal_deg).epsilon(1e-6));
    }
    const auto path = test::temp_dir("normal") / "accuracy.md";
    std::ofstream(path) << table;
    WARN("normal accuracy table written to " << path.string() << "\n" << table);
    // The reference point: Scharr ≈ 0.17°, central differences ≈ 1.6° at 0.8 rad/texel; the
    // frequency responses predict 0.167° and 1.605° for the gradient direction.
    CHECK(acc[{DerivKernel::scharr, 0.8}].direction_deg <= 0.18);
    CHECK(acc[{DerivKernel::central, 0.8}].direction_deg == Approx(1.6).margin(0.1));
    CHECK(acc[{DerivKernel::scharr, 0.8}].direction_deg < acc[{DerivKernel::sobel, 0.8}].direction_deg);
    for (DerivKernel k : {DerivKernel::central, DerivKernel::sobel, DerivKernel::prewitt, DerivKernel::scharr}) {
        CHECK(acc[{k, 0.2}].normal_deg < 0.3);  // all 3×3 kernels converge at low frequency
        CHECK(acc[{k, 0.2}].direction_deg < 0.1);
        // The 3D error at 0.8 is the axis magnitude loss 1 − sin(ω)/ω all of them share, or more.
        const double slope = 0.5, lost = slope * std::sin(0.8) / 0.8;
        CHECK(acc[{k, 0.8}].normal_deg >= 0.9 * (std::atan(slope) - std::atan(lost)) * 180 / M_PI);
    }
}

TEST_CASE("golden signs for both conventions", "[normal]") {
    // Bump centred at (16, 16); "upper" = rows towards y = 0.
    const Image img = field(33, 33, [](double x, double y) {
        return 0.2 + 0.6 * std::exp(-((x - 16) * (x - 16) + (y - 16) * (y - 16)) / 18.0);
    }, DataType::uint16);
    NormalOptions o;
    o.scale = 4;
    const Image gl = height_to_normal(img, o).image;
    o.convention = NormalConvention::dx;
    const Image dx = height_to_normal(img, o).image;
    CHECK(gl.get(19, 16, 0) > 0.5f);  // +x flank: R > 0.5
    CHECK(gl.get(13, 16, 0) < 0.5f);
    CHECK(gl.get(16, 13, 1) > 0.5f);  // upper flank: G > 0.5 in gl
    CHECK(gl.get(16, 19, 1) < 0.5f);
    CHECK(dx.get(16, 13, 1) < 0.5f);  // ... and < 0.5 in dx
    CHECK(dx.get(19, 16, 0) == gl.get(19, 16, 0));
    o.output = NormalOutput::derivative;
    o.convention = NormalConvention::gl;
    const Image d = height_to_normal(img, o).image;
    CHECK(d.get(13, 16, 0) > 0);  // left flank rises to the right: ∂h/∂u > 0
    CHECK(d.get(16, 19, 1) > 0);  // lower flank rises upwards in gl: ∂h/∂v > 0
}

TEST_CASE("periodic input has no seam", "[normal]") {
    const int w = 64, h = 48;
    auto f = [&](double x, double y) { return 0.5 + 0.2 * std::sin(2 * M_PI * (3 * x / w + 2 * y / h)); };
    NormalOptions o;
    o.encoding = NormalEncoding::float32;
    o.wrap = Wrap{WrapMode::periodic, WrapMode::periodic};
    const Image a = height_to_normal(field(w, h, f), o).image;
    const int sx = 17, sy = 11;  // the same field shifted: the seam moves inside
    const Image b = height_to_normal(field(w, h, [&](double x, double y) { return f(x + sx, y + sy); }), o).image;
    int diffs = 0;
    double worst = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) {
                const double d = std::abs(a.get((x + sx) % w, (y + sy) % h, c) - b.get(x, y, c));
                worst = std::max(worst, d);
                diffs += d > 1e-5;
            }
    CHECK(diffs == 0);
    CHECK(worst < 1e-5);
    o.wrap = Wrap{};  // clamp: the edge columns are wrong, proving the check can fail
    const Image c = height_to_normal(field(w, h, f), o).image;
    CHECK(std::abs(c.get(0, 5, 0) - a.get(0, 5, 0)) > 0.01);
    // Default edges come from the input's wrapmodes.
    Image tagged = field(w, h, f);
    tagged.spec().metadata["wrapmodes"] = "periodic,periodic";
    NormalOptions def;
    CHECK(to_string(height_to_normal(tagged, def).wrap) == "periodic,periodic");
}

TEST_CASE("no half-texel or one-texel shift", "[normal]") {
    const int cx = 20, cy = 27;
    const Image img = field(48, 48, [&](double x, double y) {
        return std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / 20.0);
    });
    for (DerivKernel k : all_kernels) {
        NormalOptions o;
        o.kernel = k;
        o.encoding = NormalEncoding::float32;
        const Image n = height_to_normal(img, o).image;
        CHECK(n.get(cx, cy, 0) == Approx(0).margin(1e-6));  // flat at the peak (float cancellation only)
        CHECK(n.get(cx, cy, 1) == Approx(0).margin(1e-6));
        for (int d = 1; d < 6; ++d) {
            CHECK(n.get(cx + d, cy, 0) == Approx(-n.get(cx - d, cy, 0)).margin(1e-6));
            CHECK(n.get(cx, cy + d, 1) == Approx(-n.get(cx, cy - d, 1)).margin(1e-6));
        }
    }
    // A step between columns 10 and 11: the response is symmetric about 10.5.
    const Image step = field(24, 8, [](double x, double) { return x >= 11 ? 1.0 : 0.0; });
    const auto hp = height_plane(step, HeightChannel::luma);
    std::vector<float> gx(hp.size()), gy(hp.size());
    height_gradient(hp.data(), 24, 8, derivative_taps(DerivKernel::scharr), {}, gx.data(), gy.data());
    CHECK(gx[4 * 24 + 10] == 0.5f);
    CHECK(gx[4 * 24 + 11] == 0.5f);
    CHECK(gx[4 * 24 + 9] == 0.f);
    CHECK(gx[4 * 24 + 12] == 0.f);
}

TEST_CASE("encodings: 8-bit flat is 128,128,255, xy, signed, bumpslopes layout", "[normal]") {
    const Image flat = field(5, 3, [](double, double) { return 0.4; }, DataType::uint8);
    NormalOptions o;
    const Image u = height_to_normal(flat, o).image;
    REQUIRE(u.storage() == DataType::uint8);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x) {
            CHECK(int(u.row<uint8_t>(y)[3 * x]) == 128);
            CHECK(int(u.row<uint8_t>(y)[3 * x + 1]) == 128);
            CHECK(int(u.row<uint8_t>(y)[3 * x + 2]) == 255);
        }
    const Image bump = field(17, 17, [](double x, double y) { return std::exp(-((x - 8) * (x - 8) + (y - 8) * (y - 8)) / 8.0); });
    o.encoding = NormalEncoding::float32;
    const Image f = height_to_normal(bump, o).image;
    o.encoding = NormalEncoding::xy;
    const Image xy = height_to_normal(bump, o).image;
    REQUIRE(xy.channels() == 2);
    const auto dec = decode_normals(xy, NormalEncoding::xy);
    o.encoding = NormalEncoding::snorm;
    const Image s = height_to_normal(bump, o).image;
    CHECK(s.storage() == DataType::half);
    for (int i = 0; i < 17 * 17; ++i) {
        const int x = i % 17, y = i / 17;
        CHECK(angle_deg(dec[3 * i], dec[3 * i + 1], dec[3 * i + 2], f.get(x, y, 0), f.get(x, y, 1), f.get(x, y, 2)) < 0.1);
        CHECK(s.get(x, y, 0) == Approx(f.get(x, y, 0)).margin(1e-3));
    }
    // bumpslopes: maketx's channels; a ramp rising to the right by 1/15 per texel and downwards.
    o.output = NormalOutput::bumpslopes;
    o.scale = 2;
    const Image bs = height_to_normal(field(16, 16, [](double x, double y) { return x / 15 + y / 30; }), o).image;
    REQUIRE(bs.channels() == 6);
    CHECK(bs.spec().channel_names[5] == "b5_dh2dsdt");
    CHECK(bs.get(7, 7, 0) == Approx(7 / 15. + 7 / 30.));
    CHECK(bs.get(7, 7, 1) == Approx(2 / 15.).epsilon(1e-5));
    CHECK(bs.get(7, 7, 2) == Approx(2 / 30.).epsilon(1e-5));
    CHECK(bs.get(7, 7, 3) == Approx(4 / 225.).epsilon(1e-5));
    CHECK(bs.get(7, 7, 5) == Approx(4 / 450.).epsilon(1e-5));
}

TEST_CASE("physical units, channels and the quantization warning", "[normal]") {
    NormalOptions o;
    o.height_range = 0.05;
    o.tile_size = 2.0;  // 0.02 m per texel at width 100
    CHECK(strength(o, 100) == Approx(2.5));
    o = {};
    const Image h8 = field(32, 32, [](double x, double) { return x / 64; }, DataType::uint8);
    CHECK(height_to_normal(h8, o).warnings.empty());
    o.scale = 30;  // one 1/255 step at Scharr's half-step response: atan(30 / 510) ≈ 3.4°
    const NormalResult r = height_to_normal(h8, o);
    REQUIRE(r.warnings.size() == 1);
    CHECK_THAT(r.warnings[0], Catch::Contains("8-bit"));
    CHECK(quantization_tilt_degrees(o, 32, DataType::uint8) == Approx(std::atan(30 / 510.) * 180 / M_PI));
    CHECK(height_to_normal(h8.converted(DataType::float32), o).warnings.empty());
    // Channels: R, G, B, A and luma of an RGBA image.
    Image rgba(4, 4, 4, DataType::float32);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x)
            for (int c = 0; c < 4; ++c) rgba.set(x, y, c, float(c + 1) * x);
    CHECK(height_plane(rgba, HeightChannel::b)[1] == 3.f);
    CHECK(height_plane(rgba, HeightChannel::a)[2] == 8.f);
    CHECK(height_plane(rgba, HeightChannel::luma)[1] == Approx(0.2126 + 0.7152 * 2 + 0.0722 * 3));
    Image grey(4, 4, 1);
    CHECK_THROWS_AS(height_plane(grey, HeightChannel::g), Error);
}

TEST_CASE("extreme inputs: 1x1, 1xN, huge and non-finite heights", "[normal]") {
    NormalOptions o;
    o.encoding = NormalEncoding::float32;
    const Image one = height_to_normal(field(1, 1, [](double, double) { return 0.3; }), o).image;
    CHECK(one.get(0, 0, 2) == 1.f);
    const Image line = height_to_normal(field(1, 9, [](double, double y) { return y; }), o).image;
    CHECK(line.get(0, 4, 1) == Approx(1 / std::sqrt(2.0)).margin(1e-6));  // gl: rising downwards → n.y > 0
    const Image huge = height_to_normal(field(8, 8, [](double x, double) { return x * 1e37; }), o).image;
    for (int c = 0; c < 3; ++c) CHECK(std::isfinite(huge.get(4, 4, c)));
    CHECK(huge.get(4, 4, 0) == Approx(-1).margin(1e-6));
    Image nan = field(4, 4, [](double, double) { return 0.0; });
    nan.set(1, 1, 0, NAN);
    CHECK_THROWS_AS(height_to_normal(nan, o), Error);
    o.kernel = DerivKernel::gaussian;
    o.sigma = 0.1;
    CHECK_THROWS_AS(height_to_normal(one, o), UsageError);
}

TEST_CASE("normal-map pyramids: unit levels, roughness where normals vary", "[normal][pyramid]") {
    CHECK(roughness_from_length(0.5, NormalRoughness::vmf, 0) == Approx((1.5 - 0.125) / 0.75));
    CHECK(roughness_from_length(0.5, NormalRoughness::toksvig, 32) == Approx(0.5 / 16.5));
    CHECK(roughness_from_length(1, NormalRoughness::toksvig, 32) == 1);
    // A bumpy half (noise heights) beside a flat half.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    Image h(64, 64, 1);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) h.set(x, y, 0, x < 32 ? float(u(rng)) : 0.5f);
    NormalOptions no;
    no.scale = 3;
    const Image n8 = height_to_normal(h.converted(DataType::uint8), no).image;
    for (NormalRoughness m : {NormalRoughness::toksvig, NormalRoughness::vmf}) {
        NormalMipOptions mo;
        mo.roughness = m;
        const Pyramid p = build_normal_mip(n8, mo);
        REQUIRE(p.levels.size() == 7);
        CHECK(p.levels[2].channels() == 4);
        CHECK(p.levels[2].spec().channel_names[3] == (m == NormalRoughness::vmf ? "kappa" : "toksvig"));
        double prev = 1e30;
        for (std::size_t k = 0; k < p.levels.size(); ++k) {
            const Image& lv = p.levels[k];
            double worst = 0, rough = 0;
            for (int y = 0; y < lv.height(); ++y)
                for (int x = 0; x < lv.width(); ++x) {
                    std::vector<float> raw(lv.channels());
                    for (int c = 0; c < 3; ++c) raw[c] = 2 * lv.get(x, y, c) - 1;
                    worst = std::max(worst, std::abs(std::sqrt(double(raw[0]) * raw[0] + raw[1] * raw[1] + raw[2] * raw[2]) - 1));
                    if (x < lv.width() / 2) rough += lv.get(x, y, 3);
                }
            CHECK(worst < (m == NormalRoughness::vmf ? 1e-5 : 0.01));  // unit length (8-bit: quantization)
            if (lv.width() < 2) continue;  // the 1×1 level mixes both halves
            rough /= (lv.width() / 2) * lv.height();
            CHECK(rough <= prev * 1.0001);  // the bumpy side loses length level after level
            prev = rough;
            if (k >= 1 && lv.width() >= 4) {
                CHECK(lv.get(lv.width() - 1, 0, 3) > lv.get(0, 0, 3));  // flat side keeps r ≈ 1
            }
        }
        CHECK(prev < (m == NormalRoughness::vmf ? 100 : 0.9));
    }
}
