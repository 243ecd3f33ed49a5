// In-memory mknormal throughput: height_to_normal on a 4096² float height map, per kernel and
// encoding, median of 5; the error of the float path against a double evaluation beside it.
// `normal [SIZE [N]]` runs the first N cases. Needs nothing beyond the library. Prints one JSON
// object per line (bench/normal.sh lists them); warm_cpu_s is the CPU time of all threads.
#include <parvo/mknormal.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>

namespace {

double cpu_now() {  // all threads: steadier than wall time while other work runs
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
    const int n = argc > 1 ? std::atoi(argv[1]) : 4096;
    parvo::Image h(n, n, 1, parvo::DataType::float32);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
            h.row<float>(y)[x] = float(0.5 + 0.25 * std::sin(0.05 * x + 0.3 * std::sin(0.01 * y)) * std::cos(0.07 * y));
    struct Case {
        parvo::DerivKernel k;
        parvo::NormalEncoding e;
        std::optional<parvo::DataType> t;
    } cases[] = {{parvo::DerivKernel::scharr, parvo::NormalEncoding::float32, {}},
                 {parvo::DerivKernel::scharr, parvo::NormalEncoding::unorm, parvo::DataType::uint8},
                 {parvo::DerivKernel::central, parvo::NormalEncoding::float32, {}},
                 {parvo::DerivKernel::gaussian, parvo::NormalEncoding::float32, {}}};
    const int only = argc > 2 ? std::atoi(argv[2]) : 4;  // the first N cases (quick checks)
    for (int ci = 0; ci < std::min(only, 4); ++ci) {
        const Case& c = cases[ci];
        parvo::NormalOptions o;
        o.kernel = c.k;
        o.encoding = c.e;
        o.type = c.t;
        o.scale = 8;
        std::vector<double> t;
        parvo::NormalResult r;
        for (int i = 0; i < 5; ++i) {
            parvo::Stopwatch sw;
            r = parvo::height_to_normal(h, o);
            t.push_back(sw.seconds());
        }
        std::sort(t.begin(), t.end());
        // Warm: into the same output again (no allocation, no first-touch page faults).
        std::vector<double> tw, cw;
        for (int i = 0; i < 5; ++i) {
            parvo::Stopwatch sw;
            const double c0 = cpu_now();
            parvo::height_to_normal(h.row<float>(0), n, n, o, r.wrap, r.image);
            tw.push_back(sw.seconds());
            cw.push_back(cpu_now() - c0);
        }
        std::sort(tw.begin(), tw.end());
        std::sort(cw.begin(), cw.end());
        const parvo::Json err = parvo::normal_angle_error(r.image, h, o, r.wrap);
        // No library peer converts heights in memory: the "peer" is the 500 Mpixel/s target.
        const double target = double(n) * n / 500e6;
        fmt::print("{{\"case\": \"height_to_normal {} {} {}² float in memory\", \"ours_s\": {:.5f}, "
                   "\"peer\": \"target 500 Mpixel/s\", \"peer_s\": {:.5f}, \"ratio\": {:.3f}, \"ours_peak_mib\": {:.1f}, "
                   "\"peer_peak_mib\": 0, \"mpixel_per_s\": {:.1f}, \"max_angle_vs_double_deg\": {:.3g}, "
                   "\"rms_angle_vs_double_deg\": {:.3g}, \"warm_s\": {:.5f}, \"warm_mpixel_per_s\": {:.1f}, "
                   "\"warm_cpu_s\": {:.5f}, \"warm_mpixel_per_cpu_s\": {:.1f}}}\n",
                   parvo::to_string(c.k), parvo::to_string(r.image.storage()), n, t[2], target, target / t[2],
                   parvo::peak_memory_mib(),
                   double(n) * n / 1e6 / t[2], err["max_deg"].get<double>(), err["rms_deg"].get<double>(), tw[2], double(n) * n / 1e6 / tw[2], cw[2],
                   double(n) * n / 1e6 / cw[2]);
    }
}
