#include <parvo/compare.h>
#include <parvo/stopwatch.h>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace parvo {

namespace {

volatile double g_sink = 0;  // keeps the timed lookups from being optimised away

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

std::vector<float> pixels(const Image& img) {
    std::vector<float> out(std::size_t(img.width()) * img.height() * img.channels());
    for (int y = 0; y < img.height(); ++y) img.get_row(y, out.data() + std::size_t(y) * img.width() * img.channels());
    return out;
}

// RMS over the masked pixels of Σ (a − b)², three channels each.
template <class F>
double masked_rms(const std::vector<char>& mask, F diff) {
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < mask.size(); ++i)
        if (mask[i])
            for (int c = 0; c < 3; ++c) {
                const double d = diff(i * 3 + c);
                sum += d * d, ++n;
            }
    return n ? std::sqrt(sum / double(n)) : 0.0;
}

std::vector<char> judged(const Reference& r, const GBuffer& g) {
    std::vector<char> m(g.px.size());
    for (std::size_t i = 0; i < m.size(); ++i) m[i] = r.full(i) && g.px[i].w > 0;
    return m;
}

}  // namespace

double time_lookups(const GBuffer& g, const Texture& t, const SampleOptions& so, int repeat, std::size_t* lookups) {
    const Sampler sample(t, so);
    std::vector<double> times;
    std::size_t n = 0;
    for (int r = 0; r < std::max(1, repeat); ++r) {
        Stopwatch sw;
        const double sink = tbb::parallel_reduce(
            tbb::blocked_range<int>(0, g.height), 0.0,
            [&](const tbb::blocked_range<int>& rows, double acc) {
                for (int y = rows.begin(); y < rows.end(); ++y)
                    for (int x = 0; x < g.width; ++x) {
                        const GSample& p = g.at(x, y);
                        if (p.w <= 0) continue;
                        float out[4];
                        sample(p.u, p.v, p.d, out);
                        acc += out[0];
                    }
                return acc;
            },
            [](double a, double b) { return a + b; });
        times.push_back(sw.seconds());
        g_sink = sink;
    }
    for (const GSample& p : g.px) n += p.w > 0;
    if (lookups) *lookups = n;
    return median(times);
}

namespace {

void report(const CompareOptions& co, const std::string& what, double f) {
    if (co.progress) co.progress(what, f);
}

// The reference rendered twice with independent samples (seeds s and s + 1); the mean of the
// two is what the methods are judged against.
struct References {
    Reference a, b;
    std::vector<float> pa, pb, mean;
};

References render_references(const Scene& scene, int width, int height, const Maps& maps, const CompareOptions& co,
                             Comparison& c) {
    ReferenceOptions ra = co.reference, rb = co.reference;
    rb.seed = ra.seed + 1;
    References r{render_reference(scene, width, height, maps, ra, [&](double f) { report(co, "reference", f / 2); }),
                 render_reference(scene, width, height, maps, rb, [&](double f) { report(co, "reference", 0.5 + f / 2); }),
                 {}, {}, {}};
    r.pa = pixels(r.a.image), r.pb = pixels(r.b.image);
    r.mean.resize(r.pa.size());
    for (std::size_t i = 0; i < r.pa.size(); ++i) r.mean[i] = float(0.5 * (double(r.pa[i]) + double(r.pb[i])));
    c.reference = Image(width, height, 3, DataType::float32);
    for (int y = 0; y < height; ++y) c.reference.set_row(y, r.mean.data() + std::size_t(y) * width * 3);
    c.reference_samples = r.a.samples + r.b.samples;
    return r;
}

// What each result renders with: the methods sample the bake when the solid is baked.
struct Entry {
    Method method;
    std::string name;
    const Maps* maps;
};

std::vector<Entry> entries_of(const Maps& maps, const Maps& sampled, const CompareOptions& co) {
    std::vector<Entry> entries;
    if (maps.solid && co.procedural) entries.push_back({co.sample.method, "procedural", &maps});
    if (!maps.solid || co.baked)
        for (Method mt : co.methods) entries.push_back({mt, std::string(to_string(mt)), &sampled});
    return entries;
}

// One entry rendered and timed (after a warm-up), its lookups timed alone, its error measured
// over the judged pixels.
MethodResult measure(const Scene& scene, int width, int height, const GBuffer& g, const Entry& e,
                     const CompareOptions& co, const std::vector<char>& mask, const std::vector<float>& mean) {
    MethodResult m;
    m.method = e.method;
    m.name = e.name;
    const Maps& mm = *e.maps;
    SampleOptions opt = co.sample;
    opt.method = m.method;
    m.image = render(scene, width, height, mm, opt);  // warm-up: caches, pages, threads
    std::vector<double> times;
    for (int r = 0; r < std::max(1, co.repeat); ++r) {
        RenderStats st;
        m.image = render(scene, width, height, mm, opt, &st);
        times.push_back(st.raster_s + st.shade_s);
    }
    m.render_s = median(times);
    if (mm.color && !mm.solid && sat_order(m.method)) {
        m.table_s = mm.color->sat_seconds(sat_order(m.method));
        m.table_bytes = mm.color->sat_bytes(sat_order(m.method));
    }
    if (mm.color && !mm.solid) m.lookup_s = time_lookups(g, *mm.color, opt, co.repeat, &m.lookups);
    m.lookups_per_s = m.lookup_s > 0 ? double(m.lookups) / m.lookup_s : 0.0;
    const std::vector<float> pm = pixels(m.image);
    std::vector<float> got;
    std::vector<double> want;
    for (std::size_t i = 0; i < mask.size(); ++i)
        if (mask[i])
            for (int ch = 0; ch < 3; ++ch) got.push_back(pm[i * 3 + ch]), want.push_back(mean[i * 3 + ch]);
    m.error = compare(got.data(), want.data(), got.size());
    return m;
}

// The frames of a small rotation sweep: the reference's and each method's, and the pixels
// judged in every frame.
struct Sweep {
    std::vector<std::vector<float>> ref_frames;
    std::vector<std::vector<std::vector<float>>> frames;  // per method
    std::vector<char> mask;
};

Sweep render_sweep(const SceneOptions& so, int width, int height, const Maps& maps, const CompareOptions& co,
                   const std::vector<Entry>& entries, const Comparison& c, std::size_t npixels) {
    Sweep sw{{}, std::vector<std::vector<std::vector<float>>>(c.methods.size()), std::vector<char>(npixels, 1)};
    for (int f = 0; f < co.sweep_frames; ++f) {
        report(co, "sweep", double(f) / co.sweep_frames);
        SceneOptions sf = so;
        sf.angle = so.angle + f * co.sweep_step;
        const Scene s = make_scene(sf, co.displacement);
        ReferenceOptions rs = co.reference;
        rs.strata = co.sweep_strata;  // same seed every frame: the jitter does not flicker
        const Reference r = render_reference(s, width, height, maps, rs);
        const GBuffer gf = rasterize_scene(s, width, height);
        const std::vector<char> mf = judged(r, gf);
        for (std::size_t i = 0; i < mf.size(); ++i) sw.mask[i] = sw.mask[i] && mf[i];
        sw.ref_frames.push_back(pixels(r.image));
        for (std::size_t k = 0; k < c.methods.size(); ++k) {
            SampleOptions opt = co.sample;
            opt.method = c.methods[k].method;
            sw.frames[k].push_back(pixels(shade(gf, s, *entries[k].maps, opt)));
        }
    }
    return sw;
}

// Popping and flicker: RMS frame-to-frame changes over the sweep's frame pairs.
void measure_popping(const Sweep& sw, int sweep_frames, Comparison& c) {
    const int pairs = sweep_frames - 1;
    auto over_pairs = [&](auto diff) {
        double s2 = 0;
        for (int f = 0; f < pairs; ++f) {
            const double r = masked_rms(sw.mask, [&](std::size_t i) { return diff(f, i); });
            s2 += r * r;
        }
        return std::sqrt(s2 / pairs);
    };
    const auto& ref_frames = sw.ref_frames;
    auto dref = [&](int f, std::size_t i) { return double(ref_frames[f + 1][i]) - ref_frames[f][i]; };
    c.reference_flicker = over_pairs(dref);
    for (std::size_t k = 0; k < c.methods.size(); ++k) {
        const auto& fr = sw.frames[k];
        auto dm = [&](int f, std::size_t i) { return double(fr[f + 1][i]) - fr[f][i]; };
        c.methods[k].flicker = over_pairs(dm);
        c.methods[k].popping = over_pairs([&](int f, std::size_t i) { return dm(f, i) - dref(f, i); });
    }
}

}  // namespace

Comparison compare_methods(const SceneOptions& so, int width, int height, const Maps& maps, const CompareOptions& co) {
    Comparison c;
    c.threads = tbb::this_task_arena::max_concurrency();
    const Scene scene = make_scene(so, co.displacement);
    const References ref = render_references(scene, width, height, maps, co, c);

    const GBuffer g = rasterize_scene(scene, width, height);
    std::vector<char> mask = judged(ref.a, g);
    for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = mask[i] && ref.b.full(i);
    c.judged_pixels = std::size_t(std::count(mask.begin(), mask.end(), 1));
    c.reference_change = masked_rms(mask, [&](std::size_t i) { return 0.5 * (double(ref.pa[i]) - double(ref.pb[i])); });

    Maps sampled = maps;
    if (maps.solid && co.baked) sampled.solid = nullptr, sampled.color = co.baked;
    const std::vector<Entry> entries = entries_of(maps, sampled, co);
    for (std::size_t k = 0; k < entries.size(); ++k) {
        report(co, entries[k].name, double(k) / entries.size());
        c.methods.push_back(measure(scene, width, height, g, entries[k], co, mask, ref.mean));
    }
    double smallest = std::numeric_limits<double>::infinity();
    for (const MethodResult& m : c.methods) smallest = std::min(smallest, m.error.rmse);
    c.converged = c.reference_change < smallest;

    if (co.sweep_frames >= 2)  // popping over a small rotation sweep
        measure_popping(render_sweep(so, width, height, maps, co, entries, c, mask.size()), co.sweep_frames, c);
    report(co, "done", 1.0);
    return c;
}

}  // namespace parvo
