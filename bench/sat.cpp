// mksat's core (parvo::build_sat) against OpenCV's cv::integral, in one process.
// Packages: libopencv-dev (core, imgproc).
//
//   sat                     every case, JSON list of case objects on stdout
//   sat --runs N            runs per side (default 7, alternating ours/peer), medians reported
//   sat --only CASE SIDE    build one case once, for peak-memory measurement (SIDE: ours|opencv)
//
// Pairs compare equal output widths: 8-bit input -> exact32 vs CV_32S (both modular 32-bit,
// exact for boxes below 2^32/255 texels), float input -> our float32 table (mean offset, double
// accumulation) vs CV_32F, and our float64 vs CV_64F. Both sides reuse their output buffers.
// Each case also reports both sides' measured error on random boxes against a brute-force
// int64/long double sum, and our stated bound.
#include <parvo/report.h>
#include <parvo/sat.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace {

struct Case {
    int n, channels;
    bool is_float;
    parvo::SatStorage ours;
    int cv_depth;
    std::string name() const {
        return fmt::format("sat {}x{} {}ch {} {} vs cv::integral {}", n, n, channels, is_float ? "float" : "8-bit",
                           parvo::to_string(ours), cv_depth == CV_32S ? "32S" : cv_depth == CV_32F ? "32F" : "64F");
    }
};

std::vector<Case> cases() {
    std::vector<Case> v;
    for (int n : {4096, 8192})
        for (int c : {1, 4}) {
            v.push_back({n, c, false, parvo::SatStorage::exact32, CV_32S});
            v.push_back({n, c, true, parvo::SatStorage::float32, CV_32F});
            v.push_back({n, c, true, parvo::SatStorage::float64, CV_64F});
        }
    return v;
}

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Inputs {
    cv::Mat mat;
    parvo::Image img;
};

Inputs make_inputs(const Case& c) {
    Inputs in;
    const int type = c.is_float ? CV_MAKETYPE(CV_32F, c.channels) : CV_MAKETYPE(CV_8U, c.channels);
    in.mat.create(c.n, c.n, type);
    cv::theRNG().state = 12345;
    if (c.is_float) cv::randu(in.mat, 0.0, 1.0);
    else cv::randu(in.mat, 0, 256);
    in.img = parvo::Image(c.n, c.n, c.channels, c.is_float ? parvo::DataType::float32 : parvo::DataType::uint8);
    for (int y = 0; y < c.n; ++y) std::memcpy(in.img.row<unsigned char>(y), in.mat.ptr(y), in.img.row_bytes());
    return in;
}

// Largest |error| over random boxes, in value units (8-bit codes count 1/255).
struct Errors {
    double ours = 0, peer = 0, bound = 0;
};

Errors measure(const Case& c, const Inputs& in, const parvo::Sat& t, const cv::Mat& sum) {
    Errors e;
    std::mt19937 rng(99);
    std::vector<double> ours(static_cast<std::size_t>(c.channels)), err(static_cast<std::size_t>(c.channels));
    const double scale = c.is_float ? 1.0 : 1.0 / 255.0;
    for (int k = 0; k < 400; ++k) {
        const int size = k < 100 ? 1 : k < 200 ? 8 : k < 300 ? 64 : 1 + int(rng() % 2048);
        std::uniform_int_distribution<int> pos(0, c.n - size);
        const int x0 = pos(rng), y0 = pos(rng), x1 = x0 + size, y1 = y0 + size;
        t.box_sum(x0, y0, x1, y1, {}, ours.data(), err.data());
        std::vector<__int128> codes(static_cast<std::size_t>(c.channels));
        if (!c.is_float) t.box_sum_codes(x0, y0, x1, y1, {}, codes.data());  // exact: compare integers
        for (int ch = 0; ch < c.channels; ++ch) {
            long double ref = 0;
            for (int y = y0; y < y1; ++y) {
                if (c.is_float) {
                    const float* r = in.mat.ptr<float>(y);
                    for (int x = x0; x < x1; ++x) ref += r[x * c.channels + ch];
                } else {
                    const unsigned char* r = in.mat.ptr<unsigned char>(y);
                    for (int x = x0; x < x1; ++x) ref += r[x * c.channels + ch];
                }
            }
            double peer = 0;
            auto at = [&](int y, int x) -> double {
                if (c.cv_depth == CV_32S) return double(sum.ptr<std::uint32_t>(y)[x * c.channels + ch]);
                if (c.cv_depth == CV_32F) return sum.ptr<float>(y)[x * c.channels + ch];
                return sum.ptr<double>(y)[x * c.channels + ch];
            };
            if (c.cv_depth == CV_32S) {  // modular, like exact32
                const std::uint32_t s = std::uint32_t(at(y1, x1)) - std::uint32_t(at(y0, x1)) - std::uint32_t(at(y1, x0)) +
                                        std::uint32_t(at(y0, x0));
                peer = double(s);
            } else {
                peer = at(y1, x1) - at(y0, x1) - at(y1, x0) + at(y0, x0);
            }
            const long double mine = c.is_float ? (long double)ours[ch] : (long double)codes[std::size_t(ch)] * scale;
            e.ours = std::max(e.ours, double(std::abs(mine - ref * scale)));
            e.peer = std::max(e.peer, double(std::abs((long double)peer - ref) * scale));
            e.bound = std::max(e.bound, err[ch]);
        }
    }
    return e;
}

}  // namespace

int main(int argc, char** argv) {
    int runs = 7;
    std::string only, side;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--runs" && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
        else if (a == "--only" && i + 2 < argc) only = argv[++i], side = argv[++i];
    }
    const auto all = cases();
    if (!only.empty()) {
        for (const auto& c : all) {
            if (c.name() != only) continue;
            Inputs in = make_inputs(c);
            if (side == "ours") {
                parvo::SatOptions o;
                o.storage = c.ours;
                parvo::Sat t = parvo::build_sat(in.img, o);
            } else {
                cv::Mat sum;
                cv::integral(in.mat, sum, c.cv_depth);
            }
            return 0;
        }
        fmt::print(stderr, "sat: no case named '{}'\n", only);
        return 2;
    }
    parvo::Json out = parvo::Json::array();
    const int threads = tbb::this_task_arena::max_concurrency();
    for (const auto& c : all) {
        Inputs in = make_inputs(c);
        parvo::SatOptions o;
        o.storage = c.ours;
        parvo::Sat t = parvo::build_sat(in.img, o);  // warm-up, and the buffer to recycle
        cv::Mat sum;
        cv::integral(in.mat, sum, c.cv_depth);
        std::vector<double> to, tp;
        for (int r = 0; r < runs; ++r) {
            double t0 = now();
            t = parvo::build_sat(in.img, o, std::move(t));
            to.push_back(now() - t0);
            t0 = now();
            cv::integral(in.mat, sum, c.cv_depth);
            tp.push_back(now() - t0);
        }
        std::sort(to.begin(), to.end());
        std::sort(tp.begin(), tp.end());
        const double mo = to[to.size() / 2], mp = tp[tp.size() / 2];
        const Errors e = measure(c, in, t, sum);
        const double mpix = double(c.n) * c.n / 1e9;
        const double in_mib = double(in.img.bytes()) / 1048576.0;
        parvo::Json j;
        j["case"] = c.name();
        j["ours_s"] = mo;
        j["peer"] = "opencv";
        j["peer_s"] = mp;
        j["ratio"] = mp / mo;
        j["ours_peak_mib"] = nullptr;  // filled in by bench/sat.sh from separate runs
        j["peer_peak_mib"] = nullptr;
        j["ours_gpix_per_s"] = mpix / mo;
        j["peer_gpix_per_s"] = mpix / mp;
        j["ours_table_mib"] = double(t.table_bytes()) / 1048576.0;
        j["peer_table_mib"] = double(sum.total() * sum.elemSize()) / 1048576.0;
        j["input_mib"] = in_mib;
        j["ours_threads"] = threads;
        j["peer_threads"] = 1;  // cv::integral has no parallel loop (cv::getNumThreads() is the pool)
        j["runs"] = runs;
        j["ours_max_error"] = e.ours;
        j["ours_error_bound"] = e.bound;
        j["peer_max_error"] = e.peer;
        j["error_units"] = c.is_float ? "value" : "value (code/255)";
        out.push_back(j);
        fmt::print(stderr, "{}: ours {:.4f} s ({:.2f} Gpix/s), opencv {:.4f} s, ratio {:.2f}, error ours {:.3g} (bound {:.3g}) opencv {:.3g}\n",
                   c.name(), mo, mpix / mo, mp, mp / mo, e.ours, e.bound, e.peer);
    }
    fmt::print("{}\n", out.dump(2));
    return 0;
}
