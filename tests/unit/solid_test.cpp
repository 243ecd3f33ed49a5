#include <parvo/bake.h>
#include <parvo/io.h>
#include <parvo/ramp.h>
#include <parvo/solid.h>
#include <parvo/volume.h>

#include "test_util.h"

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <vector>

using namespace parvo;

namespace {

// Fraction of the (non-DC) energy of an n×n grid of samples that lies outside the band a
// `keep`×`keep` grid of the same region can hold (|kx| or |ky| above keep/2 cycles).
double energy_above(const std::vector<float>& v, int n, int keep) {
    const std::size_t N = std::size_t(n);
    std::vector<std::complex<double>> a(v.begin(), v.end()), tw(N);
    double mean = 0;
    for (float f : v) mean += f;
    mean /= double(v.size());
    for (auto& c : a) c -= mean;
    for (int k = 0; k < n; ++k) tw[std::size_t(k)] = std::polar(1.0, -2 * M_PI * k / n);
    std::vector<std::complex<double>> line(N), out(N);
    for (int pass = 0; pass < 2; ++pass)
        for (int r = 0; r < n; ++r) {
            for (int i = 0; i < n; ++i) line[std::size_t(i)] = pass ? a[std::size_t(i) * n + r] : a[std::size_t(r) * n + i];
            for (int k = 0; k < n; ++k) {
                std::complex<double> s = 0;
                for (int i = 0; i < n; ++i) s += line[std::size_t(i)] * tw[std::size_t((std::size_t(k) * i) % n)];
                out[std::size_t(k)] = s;
            }
            for (int i = 0; i < n; ++i) (pass ? a[std::size_t(i) * n + r] : a[std::size_t(r) * n + i]) = out[std::size_t(i)];
        }
    double total = 0, above = 0;
    for (int ky = 0; ky < n; ++ky)
        for (int kx = 0; kx < n; ++kx) {
            const int fx = std::min(kx, n - kx), fy = std::min(ky, n - ky);
            const double e = std::norm(a[std::size_t(ky) * n + kx]);
            total += e;
            if (fx > keep / 2 || fy > keep / 2) above += e;
        }
    return above / total;
}

// The pattern on an n×n grid of [0,1]² at z, band-limited to `footprint`.
std::vector<float> grid(const SolidSampler& s, int n, double footprint, double z = 0.37) {
    const std::size_t N = std::size_t(n);
    std::vector<float> v(N * N);
    std::vector<double> x(N), y(N), zz(N, z);
    for (int r = 0; r < n; ++r) {
        for (int i = 0; i < n; ++i) x[std::size_t(i)] = (i + 0.5) / n, y[std::size_t(i)] = (r + 0.5) / n;
        s.values(x.data(), y.data(), zz.data(), std::size_t(n), footprint, v.data() + std::size_t(r) * n);
    }
    return v;
}

Solid fbm(int octaves) {
    Solid s;
    s.pattern = Pattern::fbm;
    s.frequency = 4;
    s.octaves = octaves;
    s.seed = 3;
    return s;
}

}  // namespace

TEST_CASE("a 64² bake leaves out the octaves a 4096² bake keeps", "[solid][bandlimit]") {
    Solid s = fbm(8);
    const SolidSampler m(s);
    CHECK(m.bands(1.0 / 4096).used == 8);
    CHECK(m.bands(1.0 / 4096).below_nyquist == 8);
    CHECK(m.bands(1.0 / 64).used == 3);
    BakeOptions o;
    o.width = o.height = 64;
    BakeReport r;
    bake_image(s, Surface{}, o, &r);
    CHECK(r.octaves_max == 3);
    CHECK(r.octaves_min == 3);
    CHECK(r.bands.requested == 8);
    CHECK(r.error.max_abs < 1e-5);
    // --no-clamp keeps all eight.
    s.clamp = false;
    bake_image(s, Surface{}, o, &r);
    CHECK(r.octaves_max == 8);
    // Automatic: as many as the grid holds.
    s.clamp = true;
    s.octaves = 0;
    bake_image(s, Surface{}, o, &r);
    CHECK(r.octaves_max == 3);
    CHECK(SolidSampler(s).bands(1.0 / 4096).used == 9);
}

TEST_CASE("the band-limited 64² pattern has almost no energy above the 64² Nyquist", "[solid][bandlimit]") {
    // Sampled 4× finer than the bake it is limited for, so energy above its Nyquist shows up.
    const int n = 256, keep = 64;
    for (NoiseType t : {NoiseType::gradient, NoiseType::tricubic}) {
        Solid s = fbm(8);
        s.noise = t;
        const double limited = energy_above(grid(SolidSampler(s), n, 1.0 / keep), n, keep);
        s.clamp = false;
        const double full = energy_above(grid(SolidSampler(s), n, 1.0 / keep), n, keep);
        INFO(to_string(t) << ": energy above Nyquist " << limited << " band-limited, " << full << " all octaves");
        CHECK(limited < 0.005);
        CHECK(full > 0.02);
    }
}
