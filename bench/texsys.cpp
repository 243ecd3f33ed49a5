// bench/texsys.cpp — lookup throughput and error: parvo's Sampler against OIIO's TextureSystem
// on the same tiled MIP file, single-threaded, warm cache, timed in thread CPU time.
// Packages: libopenimageio-dev openimageio-tools (maketx makes the pyramid file)
//
//   texsys brick OUT.exr SIZE            the built-in brick texture at SIZE² (for maketx)
//   texsys reference TEX REF.exr STRATA   the supersampled reference of the bench view (alpha = judged)
//   texsys ours TEX REF.exr [METHOD]      JSON: per method seconds, lookups/s, error
//   texsys peer TEX REF.exr               the same for TextureSystem
//
// The lookups are those of texrender's tilted brick plane (512×384, angle 80°): one per covered
// pixel with its analytic derivatives, in scanline order.
#include <parvo/compare.h>
#include <parvo/io.h>
#include <parvo/report.h>

#include <OpenImageIO/texture.h>
#include <fmt/format.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <ctime>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

using namespace parvo;

namespace {

constexpr int kWidth = 512, kHeight = 384, kRuns = 9;

Scene bench_scene() {
    SceneOptions so;
    so.tiles = 0.25;
    so.material.role = TextureRole::replace;
    so.background = {0, 0, 0};
    return make_scene(so);
}

struct Lookup {
    int pixel;
    float u, v;
    Derivs d;
};

std::vector<Lookup> lookups(const GBuffer& g) {
    std::vector<Lookup> out;
    for (std::size_t i = 0; i < g.px.size(); ++i)
        if (g.px[i].w > 0) out.push_back({int(i), g.px[i].u, g.px[i].v, g.px[i].d});
    return out;
}

volatile float g_sink = 0;

// CPU time of this thread: the bench machine is shared, and wall time would count the other
// processes' time slices (both sides alike, but noisily).
double thread_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The fastest of kRuns passes in thread-CPU seconds after one warm-up pass (which fills the
// caches): the run least disturbed by the other processes; the results of the last pass in `rgb`.
double time_pass(const std::vector<Lookup>& ls, std::vector<float>& rgb,
                 const std::function<void(const Lookup&, float*)>& one) {
    std::vector<double> t;
    for (int r = 0; r <= kRuns; ++r) {
        const double t0 = thread_seconds();
        float out[4], sum = 0;
        for (const Lookup& l : ls) {
            one(l, out);
            sum += out[0];
            std::copy(out, out + 3, rgb.begin() + std::ptrdiff_t(l.pixel) * 3);
        }
        g_sink = sum;
        if (r > 0) t.push_back(thread_seconds() - t0);
    }
    return *std::min_element(t.begin(), t.end());
}

Json error_of(const std::vector<float>& rgb, const Image& ref) {
    std::vector<float> got;
    std::vector<double> want;
    for (int y = 0; y < ref.height(); ++y)
        for (int x = 0; x < ref.width(); ++x) {
            if (ref.get(x, y, 3) < 0.5f) continue;  // not judged (silhouette or background)
            for (int c = 0; c < 3; ++c)
                got.push_back(rgb[(std::size_t(y) * ref.width() + x) * 3 + c]), want.push_back(ref.get(x, y, c));
        }
    return to_json(compare(got.data(), want.data(), got.size()));
}

// Fast lookups: reading the plain functor through std::function costs the same for both sides.
template <class F>
Json measure(const std::vector<Lookup>& ls, const Image& ref, F one) {
    std::vector<float> rgb(std::size_t(kWidth) * kHeight * 3, 0.f);
    const double s = time_pass(ls, rgb, one);
    Json e = error_of(rgb, ref);
    return {{"seconds", s}, {"lookups", ls.size()}, {"lookups_per_s", double(ls.size()) / s},
            {"rmse", e["rmse"]}, {"max_abs", e["max_abs"]}, {"psnr_db", e["psnr_db"]}};
}

int brick(const std::string& out, int size) {
    BrickOptions b;
    b.size = size;
    write_image(out, brick_texture(b));
    return 0;
}

int reference(const std::string& tex_path, const std::string& out, int strata) {
    const Scene scene = bench_scene();
    const Texture tex = Texture::load(tex_path);
    ReferenceOptions ra{strata, 1}, rb{strata, 2};
    const Reference a = render_reference(scene, kWidth, kHeight, {&tex}, ra);
    const Reference b = render_reference(scene, kWidth, kHeight, {&tex}, rb);
    const GBuffer g = rasterize_scene(scene, kWidth, kHeight);
    Image img(kWidth, kHeight, 4, DataType::float32);
    double change = 0;
    std::size_t n = 0;
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const std::size_t i = std::size_t(y) * kWidth + x;
            const bool judged = a.full(i) && b.full(i) && g.px[i].w > 0;
            for (int c = 0; c < 3; ++c) {
                const double va = a.image.get(x, y, c), vb = b.image.get(x, y, c);
                img.set(x, y, c, float(0.5 * (va + vb)));
                if (judged) change += 0.25 * (va - vb) * (va - vb), ++n;
            }
            img.set(x, y, 3, judged ? 1.f : 0.f);
        }
    write_image(out, img);
    std::printf("{\"samples_per_pixel\": %d, \"change_when_samples_doubled_rmse\": %.6g}\n", 2 * strata * strata,
                std::sqrt(change / double(std::max<std::size_t>(n, 1))));
    return 0;
}

int ours(const std::string& tex_path, const Image& ref, const std::vector<Lookup>& ls, const std::string& only) {
    const Texture tex = Texture::load(tex_path);
    Json methods;
    for (Method m : {Method::nearest, Method::bilinear, Method::mip_nearest, Method::trilinear, Method::aniso,
                     Method::ewa}) {
        if (!only.empty() && only != to_string(m)) continue;
        SampleOptions so;
        so.method = m;
        so.max_aniso = 16;
        const Sampler sample(tex, so);
        methods[std::string(to_string(m))] = measure(ls, ref, [&](const Lookup& l, float* out) { sample(l.u, l.v, l.d, out); });
    }
    std::printf("%s\n", Json{{"side", "ours"}, {"methods", methods}, {"peak_mib", peak_memory_mib()}}.dump().c_str());
    return 0;
}

int peer(const std::string& tex_path, const Image& ref, const std::vector<Lookup>& ls) {
    OIIO::TextureSystem* ts = OIIO::TextureSystem::create(false);
    ts->attribute("max_memory_MB", 4096.0f);
    OIIO::TextureSystem::TextureHandle* h = ts->get_texture_handle(OIIO::ustring(tex_path));
    OIIO::TextureSystem::Perthread* pt = ts->get_perthread_info();
    if (!h) throw Error(tex_path, "TextureSystem cannot open it");
    using TO = OIIO::TextureOpt;
    struct Mode {
        const char* name;
        TO::MipMode mip;
        TO::InterpMode interp;
    };
    const Mode modes[] = {{"nearest", TO::MipModeNoMIP, TO::InterpClosest},
                          {"bilinear", TO::MipModeNoMIP, TO::InterpBilinear},
                          {"mip-nearest", TO::MipModeOneLevel, TO::InterpBilinear},
                          {"trilinear", TO::MipModeTrilinear, TO::InterpBilinear},
                          {"aniso", TO::MipModeAniso, TO::InterpBilinear}};
    Json methods;
    for (const Mode& m : modes) {
        TO opt;
        opt.swrap = opt.twrap = TO::WrapPeriodic;
        opt.mipmode = m.mip;
        opt.interpmode = m.interp;
        opt.anisotropic = 16;
        methods[m.name] = measure(ls, ref, [&](const Lookup& l, float* out) {
            TO o = opt;  // texture() may adjust its options
            ts->texture(h, pt, o, l.u, l.v, l.d.dudx, l.d.dvdx, l.d.dudy, l.d.dvdy, 3, out);
        });
    }
    std::printf("%s\n", Json{{"side", "oiio-texturesystem"}, {"methods", methods}, {"peak_mib", peak_memory_mib()}}
                            .dump()
                            .c_str());
    OIIO::TextureSystem::destroy(ts);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const std::string mode = argc > 1 ? argv[1] : "";
        if (mode == "brick" && argc == 4) return brick(argv[2], std::stoi(argv[3]));
        if (mode == "reference" && argc == 5) return reference(argv[2], argv[3], std::stoi(argv[4]));
        if ((mode == "ours" || mode == "peer") && (argc == 4 || argc == 5)) {
            tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
            const Image ref = read_image(argv[3]);
            const std::vector<Lookup> ls = lookups(rasterize_scene(bench_scene(), kWidth, kHeight));
            return mode == "ours" ? ours(argv[2], ref, ls, argc == 5 ? argv[4] : "") : peer(argv[2], ref, ls);
        }
        std::fprintf(stderr, "usage: texsys brick OUT SIZE | reference TEX REF STRATA | ours|peer TEX REF [METHOD]\n");
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "texsys: error: %s\n", e.what());
        return 1;
    }
}
