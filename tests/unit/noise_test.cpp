#include <parvo/noise.h>

#include <catch2/catch.hpp>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace parvo;

namespace {

constexpr NoiseType kAll[] = {NoiseType::trilinear, NoiseType::triquadratic, NoiseType::tricubic, NoiseType::gradient};

// FNV-1a over the bits of a float array: a fingerprint of exact results.
std::uint64_t fingerprint(const std::vector<float>& v) {
    std::uint64_t h = 1469598103934665603ull;
    for (float f : v) {
        std::uint32_t b;
        std::memcpy(&b, &f, 4);
        for (int k = 0; k < 4; ++k) h = (h ^ ((b >> (8 * k)) & 0xff)) * 1099511628211ull;
    }
    return h;
}

// Rows of points that wander through many cells: a start, then steps of ~0.37 cells.
void wander(std::uint64_t seed, double scale, std::size_t n, std::vector<double>& x, std::vector<double>& y,
            std::vector<double>& z) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-scale, scale);
    x.resize(n), y.resize(n), z.resize(n);
    for (std::size_t i = 0; i < n; i += 1000) {
        const double x0 = u(rng), y0 = u(rng), z0 = u(rng);
        for (std::size_t k = i; k < std::min(n, i + 1000); ++k) {
            const double t = double(k - i);
            x[k] = x0 + 0.3719 * t, y[k] = y0 + 0.0113 * t, z[k] = z0 + 0.0071 * t;
        }
    }
}

double raw(NoiseType t, const Lattice& l, double x, double y, double z) {
    return noise_reference(t, l, x, y, z) * noise_range(t).raw_bound;
}

}  // namespace

TEST_CASE("value noise hits the lattice values, gradient noise is zero there", "[noise]") {
    Lattice l;
    l.seed = 42;
    std::mt19937_64 rng(3);
    double sum = 0, sum2 = 0;
    const int n = 2000;
    for (int i = 0; i < n; ++i) {
        // Lattice points near the origin, at 1e9 and at 1e12.
        const double base = i % 3 == 0 ? 0.0 : (i % 3 == 1 ? 1e9 : 1e12);
        const double x = base + double(std::int64_t(rng() % 2001) - 1000), y = -base + double(rng() % 1000),
                     z = double(rng() % 1000);
        const double lin = raw(NoiseType::trilinear, l, x, y, z);
        // Catmull-Rom interpolates: the same lattice value.
        CHECK(raw(NoiseType::tricubic, l, x, y, z) == Approx(lin).margin(1e-12));
        // The quadratic B-spline blends the 3x3x3 neighbours with weights 1/8, 3/4, 1/8.
        double q = 0;
        const double w[3] = {0.125, 0.75, 0.125};
        for (int c = 0; c < 3; ++c)
            for (int b = 0; b < 3; ++b)
                for (int a = 0; a < 3; ++a)
                    q += w[a] * w[b] * w[c] * raw(NoiseType::trilinear, l, x + a - 1, y + b - 1, z + c - 1);
        CHECK(raw(NoiseType::triquadratic, l, x, y, z) == Approx(q).margin(1e-12));
        CHECK(noise(NoiseType::gradient, l, x, y, z) == 0.0f);
        CHECK(noise_reference(NoiseType::gradient, l, x, y, z) == 0.0);
        sum += lin, sum2 += lin * lin;
    }
    // Lattice values are uniform in [-1, 1): mean 0, variance 1/3.
    CHECK(std::fabs(sum / n) < 0.05);
    CHECK(sum2 / n == Approx(1.0 / 3.0).epsilon(0.06));
}

TEST_CASE("noise is continuous across cell faces at |p| = 1e9 (C0 linear, C1 others)", "[noise]") {
    Lattice l;
    l.seed = 9;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double h = std::ldexp(1.0, -17);  // exactly representable steps at 1e9
    for (NoiseType t : kAll) {
        const double face_offset = t == NoiseType::triquadratic ? 0.5 : 0.0;  // B-spline cells are shifted
        int kinks = 0, tries = 0;
        for (int i = 0; i < 300; ++i) {
            for (int axis = 0; axis < 3; ++axis) {
                double p[3] = {1e9 + 1000 * u(rng), -1e9 - 1000 * u(rng), 1e9 * (u(rng) - 0.5)};
                p[axis] = std::floor(p[axis]) + face_offset;
                auto at = [&](double d) {
                    std::array<double, 3> q = {p[0], p[1], p[2]};
                    q[std::size_t(axis)] += d;
                    return q;
                };
                const auto qm = at(-h), qc = at(0), qp = at(h);
                auto f = [&](const std::array<double, 3>& q) { return noise_reference(t, l, q[0], q[1], q[2]); };
                auto g = [&](const std::array<double, 3>& q) { return double(noise(t, l, q[0], q[1], q[2])); };
                // C0: no jump between the two sides (fast path and reference).
                CHECK(std::fabs(f(qp) - f(qm)) < 1e-3);
                CHECK(std::fabs(g(qp) - g(qm)) < 1e-3);
                // C1: one-sided difference quotients agree.
                const double dm = (f(qc) - f(qm)) / h, dp = (f(qp) - f(qc)) / h;
                ++tries;
                if (std::fabs(dp - dm) > 0.01) ++kinks;
            }
        }
        if (t == NoiseType::trilinear) CHECK(kinks > tries / 2);  // the test sees kinks where they exist
        else CHECK(kinks == 0);
    }
}

TEST_CASE("noise stays finite and varying up to |p| = 1e12 - NaN in gives NaN out", "[noise]") {
    Lattice l;
    for (NoiseType t : kAll) {
        for (double base : {1e8, 1e10, 1e12, -1e12}) {
            std::vector<float> v;
            for (int i = 0; i < 64; ++i) {
                const float n = noise(t, l, base + i + 0.37, 0.5 * base + 0.21, -0.25 * base + 0.61);
                REQUIRE(std::isfinite(n));
                CHECK(n == Approx(noise_reference(t, l, base + i + 0.37, 0.5 * base + 0.21, -0.25 * base + 0.61))
                               .margin(2e-6));
                v.push_back(n);
            }
            int distinct = 0;
            for (std::size_t i = 1; i < v.size(); ++i) distinct += v[i] != v[i - 1];
            CHECK(distinct > 56);  // float noise repeats x and x+1 from 1e8 on
        }
        const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
        CHECK(std::isnan(noise(t, l, nan, 0, 0)));
        CHECK(std::isnan(noise(t, l, 0, inf, 0)));
        CHECK(std::isnan(noise_reference(t, l, 0, 0, -inf)));
        CHECK(std::isfinite(noise(t, l, 1e300, -1e300, 4e18)));
    }
}

TEST_CASE("measured range within the stated bound over 10^7 samples", "[noise]") {
    const std::size_t n = 2'500'000;  // per type: 4 types, 10^7 samples
    for (NoiseType t : kAll) {
        const NoiseRange r = noise_range(t);
        CHECK(r.measured <= r.worst_case);
        CHECK(r.measured <= 1.0);
        std::vector<double> x, y, z;
        wander(100 + int(t), 1e6, n, x, y, z);
        std::vector<float> v(n);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 65536), [&](const tbb::blocked_range<std::size_t>& b) {
            noise(t, Lattice{5, {0, 0, 0}}, x.data() + b.begin(), y.data() + b.begin(), z.data() + b.begin(),
                  b.size(), v.data() + b.begin());
        });
        double mx = 0, mean_abs = 0;
        for (float f : v) mx = std::max(mx, double(std::fabs(f))), mean_abs += std::fabs(f);
        mean_abs /= double(n);
        INFO(to_string(t) << ": max " << mx << " mean|n| " << mean_abs);
        CHECK(mx <= 1.0);
        CHECK(mx >= 0.8 * r.measured);  // normalisation is not wasteful
        CHECK(mean_abs == Approx(r.mean_abs).epsilon(0.02));
    }
}

TEST_CASE("noise is bit-identical across SIMD paths, thread counts and call forms", "[noise]") {
    std::vector<double> x, y, z;
    wander(7, 1e4, 20000, x, y, z);
    for (NoiseType t : kAll) {
        Lattice l{123, {0, 0, 0}};
        std::vector<float> simd(x.size()), base(x.size()), one(x.size()), threads(x.size());
        noise(t, l, x.data(), y.data(), z.data(), x.size(), simd.data());
        const bool had = noise_simd(false);
        noise(t, l, x.data(), y.data(), z.data(), x.size(), base.data());
        noise_simd(true);
        INFO(to_string(t) << " (AVX2 available: " << had << ")");
        CHECK(fingerprint(simd) == fingerprint(base));
        for (std::size_t i = 0; i < x.size(); ++i) one[i] = noise(t, l, x[i], y[i], z[i]);
        CHECK(fingerprint(one) == fingerprint(simd));
        for (int nt : {1, 2, 3}) {
            tbb::global_control gc(tbb::global_control::max_allowed_parallelism, nt);
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, x.size(), 97), [&](const tbb::blocked_range<std::size_t>& b) {
                noise(t, l, x.data() + b.begin(), y.data() + b.begin(), z.data() + b.begin(), b.size(),
                      threads.data() + b.begin());
            });
            CHECK(fingerprint(threads) == fingerprint(simd));
        }
    }
}

TEST_CASE("known answers: the noise of a seed never changes", "[noise]") {
    // Fingerprints of 20000 values per type, seed 123. A change here breaks every saved bake.
    const std::uint64_t expected[4] = {13777090966118153062ull, 11043051462942935761ull, 3515879825208196538ull,
                                       11130519148370668245ull};
    std::vector<double> x, y, z;
    wander(7, 1e4, 20000, x, y, z);
    for (NoiseType t : kAll) {
        std::vector<float> v(x.size());
        noise(t, Lattice{123, {0, 0, 0}}, x.data(), y.data(), z.data(), x.size(), v.data());
        INFO(to_string(t) << " fingerprint " << fingerprint(v));
        CHECK(fingerprint(v) == expected[int(t)]);
    }
}

TEST_CASE("periodic noise repeats with integer periods", "[noise]") {
    Lattice l{77, {5, 3, 0}};
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-50, 50);
    for (NoiseType t : kAll)
        for (int i = 0; i < 500; ++i) {
            const double x = u(rng), y = u(rng), z = u(rng);
            CHECK(noise(t, l, x, y, z) == noise(t, l, x + 5, y, z));
            CHECK(noise(t, l, x, y, z) == noise(t, l, x - 10, y + 3, z));
        }
    // Not periodic along z, and the period is not smaller than asked.
    int same = 0;
    for (int i = 0; i < 100; ++i) same += noise(NoiseType::gradient, l, 0.3, 0.4, 0.5 + i) == noise(NoiseType::gradient, l, 0.3, 0.4, 1.5 + i);
    CHECK(same < 5);
}

TEST_CASE("octave weights: whole below Nyquist, gone above, smooth between", "[noise]") {
    CHECK(octave_weight(4, 1.0 / 64) == 1.0);     // 16 samples per cell
    CHECK(octave_weight(16, 1.0 / 64) == 1.0);    // 4 samples per cell
    CHECK(octave_weight(32, 1.0 / 64) == 0.0);    // 2 samples per cell: at Nyquist
    const double mid = octave_weight(24, 1.0 / 64);
    CHECK(mid > 0.0);
    CHECK(mid < 1.0);
    double prev = 1;
    for (double f = 16; f <= 32; f += 0.01) {
        const double w = octave_weight(f, 1.0 / 64);
        CHECK(w <= prev);
        CHECK(prev - w < 0.01);
        prev = w;
    }
    CHECK(octave_weight(4, 0) == 1.0);
    CHECK(octave_weight(4, std::numeric_limits<double>::quiet_NaN()) == 0.0);
    // 64² keeps 3 octaves of 4·2^i cells per unit; 4096² keeps 9.
    CHECK(octaves_below_nyquist(4, 2, 1.0 / 64) == 3);
    CHECK(octaves_below_nyquist(4, 2, 1.0 / 4096) == 9);
    CHECK(octaves_below_nyquist(4, 2, 0, 20) == 20);
    CHECK(octave_seed(1, 0) != octave_seed(1, 1));
    CHECK(octave_seed(1, 0) != octave_seed(2, 0));
}
