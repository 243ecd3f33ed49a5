// Baking: rows of texels through SurfaceMap and SolidSampler, in parallel, with the report.
#include <parvo/bake.h>
#include <parvo/stopwatch.h>
#include <parvo/color.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

namespace parvo {

namespace {

// Calls progress(fraction) at most every 1%, from one thread at a time.
class Progress {
public:
    Progress(const std::function<void(double)>& f, std::size_t total) : f_(f), total_(total) {}
    void add(std::size_t n) {
        if (!f_) return;
        const std::size_t done = done_ += n;
        const int pct = int(100 * done / std::max<std::size_t>(total_, 1));
        std::lock_guard<std::mutex> lock(m_);
        if (pct > last_) f_(double(done) / double(total_)), last_ = pct;
    }

private:
    const std::function<void(double)>& f_;
    std::size_t total_;
    std::atomic<std::size_t> done_{0};
    std::mutex m_;
    int last_ = -1;
};

// Pattern values to output channels: scalar or ramp colour (display values; linear for
// float storage), plus coverage alpha when `alpha`.
void compose(const BakeOptions& o, bool linear_out, bool alpha, const float* v, const unsigned char* covered,
             int n, float* out, std::vector<float>& rgb) {
    const int nc = (o.ramp ? 3 : 1) + (alpha ? 1 : 0);
    if (o.ramp && !alpha && !linear_out) {  // display RGB: the ramp writes the row itself
        o.ramp->apply(v, std::size_t(n), out);
        for (int x = 0; x < n; ++x)
            if (!covered[x]) out[3 * x] = out[3 * x + 1] = out[3 * x + 2] = 0;
        return;
    }
    if (o.ramp) {
        rgb.resize(3 * std::size_t(n));
        o.ramp->apply(v, std::size_t(n), rgb.data());
        if (linear_out) srgb_to_linear(rgb.data(), rgb.data(), rgb.size());
    }
    for (int x = 0; x < n; ++x) {
        float* p = out + std::size_t(x) * nc;
        const bool in = covered[x] != 0;
        if (o.ramp)
            std::copy_n(rgb.data() + 3 * std::size_t(x), 3, p);
        else
            p[0] = v[x];
        if (!in)
            for (int c = 0; c < nc; ++c) p[c] = 0;
        if (alpha) p[nc - 1] = in ? 1.0f : 0.0f;
    }
}

void finish(const SolidSampler& sampler, BakeReport* r, double fmin, double fmax, std::size_t samples,
            double seconds) {
    if (!r) return;
    r->footprint_min = fmin, r->footprint_max = fmax;
    r->bands = sampler.bands(fmin);
    r->octaves_max = r->bands.used;
    r->octaves_min = sampler.bands(fmax).used;
    r->samples = samples;
    r->seconds = seconds;
    r->samples_per_s = seconds > 0 ? double(samples) / seconds : 0;
}

// Fast values against the double reference on about n texels of a row source.
template <class RowFn>
ErrorStats check_reference(const SolidSampler& sampler, int w, int h, int n, RowFn row) {
    std::vector<float> fast;
    std::vector<double> ref;
    const int side = std::max(1, int(std::sqrt(double(std::max(n, 1)))));
    const int rows = std::min(h, side), cols = std::min(w, std::max(1, n / rows));
    const std::size_t n_w = static_cast<std::size_t>(w);
    std::vector<double> px(n_w), py(n_w), pz(n_w), fp(n_w);
    std::vector<unsigned char> cov(n_w);
    std::vector<float> v(n_w);
    for (int k = 0; k < rows; ++k) {
        const int y = int((k + 0.5) * h / rows);
        row(y, px.data(), py.data(), pz.data(), fp.data(), cov.data());
        sampler.values(px.data(), py.data(), pz.data(), std::size_t(w), 0, v.data(), fp.data());
        for (int c = 0; c < cols; ++c) {
            const int x = int((c + 0.5) * w / cols);
            if (!cov[std::size_t(x)]) continue;
            fast.push_back(v[std::size_t(x)]);
            ref.push_back(sampler.reference({px[std::size_t(x)], py[std::size_t(x)], pz[std::size_t(x)]}, fp[std::size_t(x)]));
        }
    }
    return compare(fast.data(), ref.data(), fast.size());
}

}  // namespace

Tile bake_tile(const Surface& s) {
    if (s.kind != SurfaceKind::plane) throw UsageError("only plane bakes can be made tileable");
    Tile t;
    t.origin = s.origin;
    int used[3] = {0, 0, 0};
    for (const Vec3& e : {s.u_axis, s.v_axis}) {
        int nz = 0, axis = 0;
        for (int a = 0; a < 3; ++a)
            if (e[a] != 0) ++nz, axis = a;
        if (nz != 1 || used[axis]) throw UsageError("a tileable plane needs its u and v edges along two different axes");
        used[axis] = 1;
        t.size[axis] = std::fabs(e[axis]);
    }
    return t;
}

Tile bake_tile(const Box& b) { return Tile{b.origin, b.size}; }

Image bake_image(const Solid& solid, const Surface& surface, const BakeOptions& o, BakeReport* report) {
    const SurfaceMap map(surface, o.width, o.height);
    const int y0 = o.rows > 0 ? o.row0 : 0, ny = o.rows > 0 ? o.rows : o.height;
    if (y0 < 0 || y0 + ny > o.height) throw UsageError("bake rows outside the grid");
    Solid s = solid;
    if (o.tileable) s.tile = bake_tile(surface);
    const SolidSampler sampler(s);
    const bool alpha = surface.kind == SurfaceKind::mesh;
    const int nc = (o.ramp ? 3 : 1) + (alpha ? 1 : 0);
    Image img(o.width, ny, nc, o.type);
    ImageSpec& spec = img.spec();
    spec.channel_names = o.ramp ? std::vector<std::string>{"R", "G", "B"} : std::vector<std::string>{"Y"};
    if (alpha) spec.channel_names.push_back("A");
    spec.alpha_channel = alpha ? nc - 1 : -1;
    const bool linear_out = !is_integer(o.type);
    spec.colorspace = !o.ramp ? ColorSpace::raw : (linear_out ? ColorSpace::linear : ColorSpace::srgb);
    spec.metadata["parvo:pattern"] = std::string(to_string(s.pattern));
    spec.metadata["parvo:noise"] = std::string(to_string(s.noise));

    Progress progress(o.progress, std::size_t(ny));
    std::atomic<std::size_t> covered_count{0};
    std::mutex mm;
    double fmin = std::numeric_limits<double>::infinity(), fmax = 0;
    Stopwatch sw;
    tbb::parallel_for(tbb::blocked_range<int>(y0, y0 + ny, 4), [&](const tbb::blocked_range<int>& r) {
        const std::size_t w = std::size_t(o.width);
        std::vector<double> px(w), py(w), pz(w), fp(w);
        std::vector<unsigned char> cov(w);
        std::vector<float> v(w), out(w * nc), rgb;
        double lo = std::numeric_limits<double>::infinity(), hi = 0;
        std::size_t in = 0;
        for (int y = r.begin(); y < r.end(); ++y) {
            map.row(y, px.data(), py.data(), pz.data(), fp.data(), cov.data());
            sampler.values(px.data(), py.data(), pz.data(), w, 0, v.data(), fp.data());
            compose(o, linear_out, alpha, v.data(), cov.data(), o.width, out.data(), rgb);
            img.set_row(y - y0, out.data());
            for (std::size_t x = 0; x < w; ++x)
                if (cov[x]) lo = std::min(lo, fp[x]), hi = std::max(hi, fp[x]), ++in;
        }
        covered_count += in;
        {
            std::lock_guard<std::mutex> lock(mm);
            fmin = std::min(fmin, lo), fmax = std::max(fmax, hi);
        }
        progress.add(std::size_t(r.size()));
    });
    const double seconds = sw.seconds();
    if (report) {
        const std::size_t total = std::size_t(o.width) * std::size_t(ny);
        finish(sampler, report, std::isfinite(fmin) ? fmin : 0, fmax, total, seconds);
        report->coverage = double(covered_count) / double(total);
        report->error = check_reference(sampler, o.width, o.height, o.reference_samples,
                                        [&](int y, double* a, double* b, double* c, double* f, unsigned char* k) {
                                            map.row(y, a, b, c, f, k);
                                        });
    }
    return img;
}

Volume bake_volume(const Solid& solid, const Box& box, const BakeOptions& o, BakeReport* report) {
    if (box.nx < 1 || box.ny < 1 || box.nz < 1 || box.nx > 1 << 16 || box.ny > 1 << 16 || box.nz > 1 << 16)
        throw UsageError("volume resolution must be 1..65536 per axis");
    for (int a = 0; a < 3; ++a)
        if (!(box.size[a] > 0) || !(box.size[a] < 1e300) || !(std::fabs(box.origin[a]) < 1e300))
            throw UsageError("volume box needs a finite origin and positive finite size");
    Solid s = solid;
    if (o.tileable) s.tile = bake_tile(box);
    const SolidSampler sampler(s);
    const int nc = o.ramp ? 3 : 1;
    Volume vol(box.nx, box.ny, box.nz, nc);
    vol.origin = box.origin;
    vol.voxel = {box.size.x / box.nx, box.size.y / box.ny, box.size.z / box.nz};
    vol.colorspace = o.ramp ? ColorSpace::linear : ColorSpace::raw;
    const double footprint = std::max({vol.voxel.x, vol.voxel.y, vol.voxel.z});
    const int rows = box.ny * box.nz;
    Progress progress(o.progress, std::size_t(rows));
    // Voxel-centre coordinates of row (y, z) into px, py, pz.
    auto row = [&](int yz, double* px, double* py, double* pz, double* fp, unsigned char* cov) {
        const int y = yz % box.ny, z = yz / box.ny;
        for (int x = 0; x < box.nx; ++x) {
            px[x] = box.origin.x + (x + 0.5) * vol.voxel.x;
            py[x] = box.origin.y + (y + 0.5) * vol.voxel.y;
            pz[x] = box.origin.z + (z + 0.5) * vol.voxel.z;
            fp[x] = footprint, cov[x] = 1;
        }
    };
    Stopwatch sw;
    tbb::parallel_for(tbb::blocked_range<int>(0, rows, 4), [&](const tbb::blocked_range<int>& r) {
        const std::size_t w = std::size_t(box.nx);
        std::vector<double> px(w), py(w), pz(w), fp(w);
        std::vector<unsigned char> cov(w);
        std::vector<float> v(w), rgb;
        for (int yz = r.begin(); yz < r.end(); ++yz) {
            row(yz, px.data(), py.data(), pz.data(), fp.data(), cov.data());
            sampler.values(px.data(), py.data(), pz.data(), w, footprint, v.data());
            compose(o, true, false, v.data(), cov.data(), box.nx, vol.at(0, yz % box.ny, yz / box.ny), rgb);
        }
        progress.add(std::size_t(r.size()));
    });
    const double seconds = sw.seconds();
    if (report) {
        finish(sampler, report, footprint, footprint, std::size_t(box.nx) * box.ny * box.nz, seconds);
        report->error = check_reference(sampler, box.nx, rows, o.reference_samples, row);
    }
    return vol;
}

}  // namespace parvo
