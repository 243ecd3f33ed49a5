// Noise throughput against libnoise (Debian: libnoise-dev). One case and one side per run, so
// each process's peak memory is its own:   noise CASE ours|peer [reps]
// prints {"seconds": median, "samples": ..., "evaluations": ..., "peak_mib": ..., ...}.
//
// Cases (3D gradient noise; ours is Perlin 2002 with a quintic fade, libnoise's Perlin module at
// its default QUALITY_STD, a cubic fade, which is a little cheaper):
//   rows1      1 octave on a 1024² plane slice through the noise, 16 cells across (single thread)
//   rows8      8 octaves of fBm on the same slice, 4 cells across at octave 0 (single thread)
//   scattered1 1 octave at 2^20 random points in [-1000, 1000]^3 (single thread)
//   marble     4096² marble, sin(2π·s·(x + A·Σ|n_i|/2^i)) with 8 octaves, through the same colour
//              ramp into 8-bit RGB, on 2 threads (libnoise side: GradientCoherentNoise3D per
//              octave, std::sin, the same ramp and parallel loop)
#include <parvo/bake.h>
#include <parvo/noise.h>
#include <parvo/report.h>
#include <parvo/solid.h>

#include <fmt/format.h>
#include <libnoise/noise.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <random>
#include <ctime>
#include <string>
#include <vector>

namespace {

constexpr int kSide = 1024;

double cpu_now() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// Median wall seconds of `reps` runs; `cpu` gets the median CPU seconds (all threads), which a
// loaded machine disturbs less.
double median_seconds(int reps, const std::function<void()>& f, double& cpu) {
    std::vector<double> t, c;
    for (int i = 0; i < reps; ++i) {
        parvo::Stopwatch sw;
        const double c0 = cpu_now();
        f();
        t.push_back(sw.seconds());
        c.push_back(cpu_now() - c0);
    }
    std::sort(t.begin(), t.end());
    std::sort(c.begin(), c.end());
    cpu = c[c.size() / 2];
    return t[t.size() / 2];
}

// Row y of the kSide² slice of [0, 1]² at z = 0.37.
void slice_row(int y, std::vector<double>& xs, std::vector<double>& ys, std::vector<double>& zs) {
    xs.resize(kSide), ys.assign(kSide, (y + 0.5) / kSide), zs.assign(kSide, 0.37);
    for (int x = 0; x < kSide; ++x) xs[std::size_t(x)] = (x + 0.5) / kSide;
}

parvo::Solid marble_solid() {
    parvo::Solid s;
    s.pattern = parvo::Pattern::marble;
    s.octaves = 8;
    s.frequency = 4;
    s.stripes = 2;
    s.amplitude = 0.5;
    s.clamp = false;  // the peer does not band-limit either (all 8 are below Nyquist at 4096²)
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        fmt::print(stderr, "usage: noise rows1|rows8|scattered1|marble ours|peer [reps]\n");
        return 2;
    }
    const std::string which = argv[1], side = argv[2];
    const bool ours = side == "ours";
    const int reps = argc > 3 ? std::atoi(argv[3]) : 5;
    const int threads = which == "marble" ? 2 : 1;
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
    parvo::Json out;
    double checksum = 0, err = -1;
    std::size_t samples = 0, evaluations = 0;
    double seconds = 0, cpu = 0;
    if (which == "rows1" || which == "rows8") {
        const int octaves = which == "rows1" ? 1 : 8;
        const double freq = octaves == 1 ? 16 : 4;
        samples = std::size_t(kSide) * kSide;
        evaluations = samples * std::size_t(octaves);
        std::vector<double> xs, ys, zs;
        std::vector<float> v(kSide);
        parvo::Solid s;
        s.pattern = parvo::Pattern::fbm, s.octaves = octaves, s.frequency = freq, s.clamp = false;
        const parvo::SolidSampler fbm(s);
        noise::module::Perlin perlin;
        perlin.SetOctaveCount(octaves), perlin.SetFrequency(freq), perlin.SetLacunarity(2), perlin.SetPersistence(0.5);
        seconds = median_seconds(reps, [&] {
            checksum = 0;
            for (int y = 0; y < kSide; ++y) {
                slice_row(y, xs, ys, zs);
                if (ours && octaves == 1) {
                    std::vector<double> lx(kSide), ly(kSide), lz(kSide);
                    for (int x = 0; x < kSide; ++x) lx[std::size_t(x)] = xs[std::size_t(x)] * freq, ly[std::size_t(x)] = ys[0] * freq, lz[std::size_t(x)] = zs[0] * freq;
                    parvo::noise(parvo::NoiseType::gradient, parvo::Lattice{}, lx.data(), ly.data(), lz.data(), kSide, v.data());
                } else if (ours) {
                    fbm.values(xs.data(), ys.data(), zs.data(), kSide, 0, v.data());
                } else {
                    for (int x = 0; x < kSide; ++x) v[std::size_t(x)] = float(perlin.GetValue(xs[std::size_t(x)], ys[0], zs[0]));
                }
                for (float f : v) checksum += f;
            }
        }, cpu);
        if (ours) {  // the float fast path against the double reference, on one row
            slice_row(kSide / 3, xs, ys, zs);
            fbm.values(xs.data(), ys.data(), zs.data(), kSide, 0, v.data());
            err = 0;
            for (int x = 0; x < kSide; ++x)
                err = std::max(err, std::fabs(v[std::size_t(x)] - fbm.reference({xs[std::size_t(x)], ys[0], zs[0]}, 0)));
        }
    } else if (which == "scattered1") {
        samples = evaluations = std::size_t(1) << 20;
        std::vector<double> xs(samples), ys(samples), zs(samples);
        std::mt19937_64 rng(1);
        std::uniform_real_distribution<double> u(-1000, 1000);
        for (std::size_t i = 0; i < samples; ++i) xs[i] = u(rng), ys[i] = u(rng), zs[i] = u(rng);
        std::vector<float> v(samples);
        noise::module::Perlin perlin;
        perlin.SetOctaveCount(1), perlin.SetFrequency(1);
        seconds = median_seconds(reps, [&] {
            if (ours) parvo::noise(parvo::NoiseType::gradient, parvo::Lattice{}, xs.data(), ys.data(), zs.data(), samples, v.data());
            else
                for (std::size_t i = 0; i < samples; ++i) v[i] = float(perlin.GetValue(xs[i], ys[i], zs[i]));
            checksum = 0;
            for (float f : v) checksum += f;
        }, cpu);
        if (ours) {
            err = 0;
            for (std::size_t i = 0; i < 4096; ++i)
                err = std::max(err, std::fabs(v[i] - parvo::noise_reference(parvo::NoiseType::gradient, {}, xs[i], ys[i], zs[i])));
        }
    } else if (which == "marble") {
        const int n = 4096;
        samples = std::size_t(n) * n;
        evaluations = samples * 8;
        const parvo::Solid s = marble_solid();
        parvo::BakeOptions o;
        o.width = o.height = n;
        o.ramp = parvo::parse_ramp("marble", parvo::RampInterp::catmull_rom);
        o.reference_samples = 1024;
        parvo::BakeReport rep;
        seconds = median_seconds(reps, [&] {
            if (ours) {
                const parvo::Image img = parvo::bake_image(s, parvo::Surface{}, o, &rep);
                checksum = img.get(n / 2, n / 2, 0);
                return;
            }
            parvo::Image img(n, n, 3, parvo::DataType::uint8);
            tbb::parallel_for(tbb::blocked_range<int>(0, n, 4), [&](const tbb::blocked_range<int>& r) {
                const std::size_t row = static_cast<std::size_t>(n);
                std::vector<float> v(row), rgb(3 * row);
                for (int y = r.begin(); y < r.end(); ++y) {
                    const double py = (y + 0.5) / n;
                    for (int x = 0; x < n; ++x) {
                        const double px = (x + 0.5) / n;
                        double turb = 0, f = s.frequency, a = 1;
                        for (int i = 0; i < 8; ++i, f *= 2, a *= 0.5)
                            turb += a * std::fabs(noise::GradientCoherentNoise3D(px * f, py * f, 0, i));
                        v[std::size_t(x)] = float(0.5 + 0.5 * std::sin(2 * M_PI * s.stripes * (px + s.amplitude * turb)));
                    }
                    o.ramp->apply(v.data(), std::size_t(n), rgb.data());
                    img.set_row(y, rgb.data());
                }
            });
            checksum = img.get(n / 2, n / 2, 0);
        }, cpu);
        if (ours) err = rep.error.max_abs;
    } else {
        fmt::print(stderr, "noise: unknown case '{}'\n", which);
        return 2;
    }
    out["seconds"] = seconds;
    out["cpu_seconds"] = cpu;
    out["samples"] = samples;
    out["evaluations"] = evaluations;
    out["threads"] = threads;
    out["peak_mib"] = parvo::peak_memory_mib();
    out["checksum"] = checksum;
    if (err >= 0) out["max_err_vs_double"] = err;
    fmt::print("{}\n", out.dump());
    return 0;
}
