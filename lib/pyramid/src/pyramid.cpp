#include <parvo/pyramid.h>

#include <Imath/half.h>
#include <parvo/stopwatch.h>

#include "resample_internal.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <fmt/format.h>

namespace parvo {

std::vector<double> latlong_row_weights(int h) {
    // The band's mean of sin(pi t): these cascade exactly (a band's weight is the mean of its halves').
    std::vector<double> w(static_cast<std::size_t>(h));
    for (int j = 0; j < h; ++j)
        w[std::size_t(j)] = h / std::numbers::pi * (std::cos(std::numbers::pi * j / h) - std::cos(std::numbers::pi * (j + 1) / h));
    return w;
}

Error nonfinite_refusal(const NonFinite& nf, const ImageSpec& spec) {
    return Error(describe(nf, spec) + "; a repair mode (black or box3) would replace them", Remedy::repair_nonfinite);
}

bool cascades(const PyramidOptions& o) {
    return o.construction == Construction::cascade ||
           (o.construction == Construction::auto_ && o.filter == Filter::box);
}

namespace {

using detail::ResampleJob;

// A level being built: linear premultiplied float, the cascade's input for the next level.
struct Working {
    int w = 0, h = 0, nc = 0;
    std::vector<float, NoFill<float>> px;  // every texel is written by the resampler
    float* row(int y) { return px.data() + std::size_t(y) * w * nc; }
    const float* row(int y) const { return px.data() + std::size_t(y) * w * nc; }
};

// One parallel pass: non-finite census (count, first in row-major order) and the largest
// finite magnitude, which decides whether sums may overflow float.
struct Scan {
    NonFinite nf;
    double max_abs = 0;
};

Scan scan(const Image& img) {
    if (is_integer(img.storage())) return {{}, 1.0};
    const int nc = img.channels();
    return tbb::parallel_reduce(
        tbb::blocked_range<int>(0, img.height()), Scan{},
        [&](const tbb::blocked_range<int>& r, Scan s) {
            if (img.storage() == DataType::half) {  // on the bits: |h| orders like its magnitude bits
                const std::size_t n = std::size_t(img.width()) * nc;
                for (int y = r.begin(); y < r.end(); ++y) {
                    const uint16_t* h = img.row<uint16_t>(y);
                    uint16_t top = 0, all = 0;
                    for (std::size_t i = 0; i < n; ++i) {
                        const uint16_t m = h[i] & 0x7fff;
                        all |= uint16_t((m >= 0x7c00) ? 1 : 0);
                        top = std::max(top, uint16_t(m < 0x7c00 ? m : 0));
                    }
                    s.max_abs = std::max(s.max_abs, double(imath_half_to_float(top)));
                    if (all)
                        for (std::size_t i = 0; i < n; ++i)
                            if ((h[i] & 0x7fff) >= 0x7c00 && (s.nf.count++ == 0 || y < s.nf.y))
                                s.nf.x = int(i / nc), s.nf.y = y, s.nf.c = int(i % nc);
                }
                return s;
            }
            const std::size_t n = std::size_t(img.width()) * nc;
            std::vector<float> buf(img.storage() == DataType::float32 ? 0 : n);
            for (int y = r.begin(); y < r.end(); ++y) {
                const float* v = buf.empty() ? img.row<float>(y) : (img.get_row(y, buf.data()), buf.data());
                uint32_t top = 0;  // as for half: finite magnitudes order like their bits
                bool bad = false;
                for (std::size_t i = 0; i < n; ++i) {
                    const uint32_t m = std::bit_cast<uint32_t>(v[i]) & 0x7fffffffu;
                    bad |= m >= 0x7f800000u;
                    top = std::max(top, m < 0x7f800000u ? m : 0u);
                }
                s.max_abs = std::max(s.max_abs, double(std::bit_cast<float>(top)));
                if (bad)
                    for (std::size_t i = 0; i < n; ++i)
                        if (!std::isfinite(v[i]) && (s.nf.count++ == 0 || y < s.nf.y))
                            s.nf.x = int(i / nc), s.nf.y = y, s.nf.c = int(i % nc);
            }
            return s;
        },
        [](Scan a, const Scan& b) {
            const bool b_first = b.nf.count && (!a.nf.count || b.nf.y < a.nf.y);
            a.max_abs = std::max(a.max_abs, b.max_abs);
            const std::size_t n = a.nf.count + b.nf.count;
            if (b_first) a.nf = b.nf;
            a.nf.count = n;
            return a;
        });
}

// Repairs non-finite values (or refuses them). Returns the image to filter.
Image checked_source(Image src, FixNan fix, double* max_abs) {
    const Scan sc = scan(src);
    *max_abs = sc.max_abs;
    if (sc.nf.count == 0) return src;
    if (fix == FixNan::none) throw nonfinite_refusal(sc.nf, src.spec());
    Image wide = src.converted(DataType::float32);
    std::size_t repaired = 0;
    Image fixed = repair_nonfinite(wide, fix, repaired);
    fixed.spec().original_type = src.spec().original_type;
    return fixed;
}

// Fraction of texels whose alpha exceeds `threshold` after scaling alpha by `scale`.
double coverage(const Working& lv, int a, float threshold, float scale) {
    std::size_t n = 0;
    for (std::size_t i = a; i < lv.px.size(); i += lv.nc) n += std::min(1.f, lv.px[i] * scale) > threshold;
    return double(n) / double(std::size_t(lv.w) * lv.h);
}

// NVTT's scaleAlphaToCoverage: bisection on the alpha scale.
float coverage_scale(const Working& lv, int a, float threshold, double target) {
    float lo = 0.f, hi = 4.f;
    for (int i = 0; i < 12; ++i) {
        const float mid = 0.5f * (lo + hi);
        (coverage(lv, a, threshold, mid) < target ? lo : hi) = mid;
    }
    return 0.5f * (lo + hi);
}

// Highlight compression's last step, as maketx's: nothing below 0.
void clamp_below(float* v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) v[i] = std::max(v[i], 0.f);
}

// PyramidOptions::solid_angle_rows: the weights of a level's rows, or nothing to do.
struct Rows {
    std::vector<double> w;
    std::size_t n = 0;  // values per row
    Rows(const PyramidOptions& o, int h, std::size_t per_row) : n(per_row) {
        if (o.solid_angle_rows) w = latlong_row_weights(h);
    }
    template <class T> void weight(int y, T* row) const {
        if (w.empty()) return;
        const double k = w[std::size_t(y)];
        for (std::size_t i = 0; i < n; ++i) row[i] = T(row[i] * k);
    }
    template <class T> void unweight(int y, T* row) const {
        if (w.empty()) return;
        const double k = 1.0 / w[std::size_t(y)];
        for (std::size_t i = 0; i < n; ++i) row[i] = T(row[i] * k);
    }
};

struct Builder {
    const Image& src;
    const PyramidOptions& opt;
    bool clamp;
    bool wide;  // values near float's range: accumulate in double
    DataType storage;
    double pixels_total = 0, pixels_done = 0;

    // Direct highlight compression: level 0 compressed once, not per level; a half source needs
    // no copy (compress_lut: its colour samples compressed, by their bits, as cheap as widening).
    Working compressed;
    std::vector<float> compress_lut;

    Builder(const Image& s, const PyramidOptions& o, double max_abs)
        : src(s), opt(o), clamp(detail::has_negative_lobes(o.filter) && !o.allow_negative),
          wide(filters_in_double(max_abs)), storage(o.storage ? *o.storage : s.storage()) {
        if (!o.highlight_compress || wide) return;
        make_compress_lut();
        if (cascades(o) || !compress_lut.empty()) return;
        compressed = Working{s.width(), s.height(), s.channels(), {}};
        compressed.px.resize(std::size_t(s.width()) * s.height() * s.channels());
        tbb::parallel_for(0, s.height(), [&](int y) { load_compressed_row(y, compressed.row(y)); });
    }

    // A half source loads as its samples widened (load_linear_row: linear or raw, premultiplied), so
    // range_compress of each of the 65536 values once gives the very floats range_row would.
    // At 4096² RGBA the log was a third of --highlight-compression's extra CPU time, and the
    // 256 MiB float copy the rest and +1 s of the kernel's page clearing.
    void make_compress_lut() {
        const ImageSpec& s = src.spec();
        // load_linear_row's decode is the identity unless sRGB or premultiplying (decode_row).
        if (src.storage() != DataType::half || s.colorspace == ColorSpace::srgb ||
            (s.alpha_channel >= 0 && !s.alpha_premultiplied && s.colorspace != ColorSpace::raw))
            return;
        Image all(65536, 1, 1, DataType::half);
        for (int i = 0; i < 65536; ++i) all.row<uint16_t>(0)[i] = uint16_t(i);
        widen_lut.resize(65536);
        all.get_row(0, widen_lut.data());  // the source's own conversion
        compress_lut.resize(65536);
        for (int i = 0; i < 65536; ++i) compress_lut[std::size_t(i)] = float(range_compress(double(widen_lut[std::size_t(i)])));
    }
    std::vector<float> widen_lut;  // the alpha channel's: each half value widened

    // Source row y in linear light, its colour channels range-compressed (as range_row).
    void load_compressed_row(int y, float* row) const {
        if (compress_lut.empty()) {
            load_linear_row(src, y, row);
            return range_row(src.spec(), row, src.width(), false);
        }
        const uint16_t* bits = src.row<uint16_t>(y);
        const int nc = src.channels(), a = src.spec().alpha_channel;
        const float* lut[4] = {compress_lut.data(), compress_lut.data(), compress_lut.data(), compress_lut.data()};
        if (nc <= 4 && a >= 0) lut[a] = widen_lut.data();
        if (nc > 4) {
            for (std::size_t i = 0; i < std::size_t(src.width()) * nc; ++i)
                row[i] = (int(i % nc) == a ? widen_lut : compress_lut)[bits[i]];
            return;
        }
        for (std::size_t i = 0; i < std::size_t(src.width()) * nc; i += nc)
            for (int c = 0; c < nc; ++c) row[i + c] = lut[c][bits[i + c]];
    }

    ImageSpec level_spec(int w, int h) const {
        ImageSpec s = src.spec();
        s.width = w;
        s.height = h;
        s.data_window = s.display_window = Window{0, 0, w, h};
        return s;
    }

    void tick(int w, int h) {
        pixels_done += double(w) * h;
        if (opt.progress && pixels_total > 0) opt.progress(std::min(1.0, pixels_done / pixels_total));
    }

    // Whether a level goes straight into its encoded image, row by row, with no float level: no
    // later level is made from it (direct), nor its sharpened copy, nor an alpha scale that needs
    // the whole level. (The float level was a 64 MiB buffer at 2048² RGBA, and a pass.)
    bool encodes_rows(const Image* encoded) const {
        const bool alpha_scale = opt.coverage_alpha && src.spec().alpha_channel >= 0;
        return encoded && !wide && !cascades(opt) && opt.sharpen <= 0 && !alpha_scale;
    }

    // Resamples from `from` (the source when null) to w×h: float result, optionally encoded (the
    // float result is then empty where encodes_rows).
    Working step(const Working* from, int w, int h, Image* encoded) const {
        const bool direct_out = encodes_rows(encoded);
        Working out{w, h, src.channels(), {}};
        if (direct_out) *encoded = Image(level_spec(w, h), storage, Uninitialized{});
        else out.px.resize(std::size_t(w) * h * out.nc);
        const int nw = from ? from->w : src.width(), nh = from ? from->h : src.height();
        const bool hc = opt.highlight_compress;
        const Rows rows_in(opt, nh, std::size_t(nw) * out.nc), rows_out(opt, h, std::size_t(w) * out.nc);
        tbb::enumerable_thread_specific<std::vector<float>> rows;  // direct_out: a row to finish
        auto put = [&](int y, const float* row) {
            const std::size_t n = std::size_t(w) * out.nc;
            std::vector<float>* local = direct_out ? &rows.local() : nullptr;
            if (local) local->resize(n);
            float* o = std::copy(row, row + n, local ? local->data() : out.row(y)) - n;
            rows_out.unweight(y, o);
            if (hc) range_row(src.spec(), o, w, true), clamp_below(o, n);
            if (local) store_encoded_row(*encoded, y, o, 1.f);  // encode()'s, with no alpha scale
        };
        if (wide) {  // double accumulation so sums of ±1e38 don't overflow on the way
            ResampleJob<double> job{nw, nh, out.nc, w, h, kernel(opt.filter), opt.wrap, clamp, {}, {}};
            job.load = [&](int y, double* row) {
                if (from) std::copy(from->row(y), from->row(y) + std::size_t(nw) * out.nc, row);
                else load_linear_row(src, y, row);
                if (hc) range_row(src.spec(), row, nw, false);
                rows_in.weight(y, row);
            };
            job.store = [&](int y, const double* row) {
                float* o = out.row(y);
                for (std::size_t i = 0; i < std::size_t(w) * out.nc; ++i)
                    o[i] = float(std::clamp(row[i], -3.4028234663852886e38, 3.4028234663852886e38));
                rows_out.unweight(y, o);
                if (hc) range_row(src.spec(), o, w, true), clamp_below(o, std::size_t(w) * out.nc);
            };
            detail::resample(job);
        } else {
            ResampleJob<float> job{nw, nh, out.nc, w, h, kernel(opt.filter), opt.wrap, clamp, {}, put};
            const Working* base = from ? from : compressed.px.empty() ? nullptr : &compressed;
            job.load = [&](int y, float* row) {
                if (base) std::copy(base->row(y), base->row(y) + std::size_t(nw) * out.nc, row);
                else if (hc) load_compressed_row(y, row);
                else load_linear_row(src, y, row);
                if (hc && from) range_row(src.spec(), row, nw, false);
                rows_in.weight(y, row);
            };
            detail::resample(job);
        }
        if (direct_out) return out;  // encoded row by row
        if (encoded && opt.sharpen > 0 && !cascades(opt)) {  // no level is made from this one: in place
            sharpen(out);
            *encoded = encode(out);
        } else if (encoded) {
            *encoded = opt.sharpen > 0 ? encode(sharpened(out)) : encode(out);
        }
        return out;
    }

    // The level as stored: out sharpened (a copy: the cascade goes on from the unsharpened level).
    Working sharpened(const Working& out) const {
        Working s = out;
        sharpen(s);
        return s;
    }
    void sharpen(Working& s) const {
        Stopwatch sw;
        if (wide) {  // values near float's range: the differences in double, as the filter's sums
            std::vector<double> d(s.px.begin(), s.px.end());
            sharpen_level(d.data(), s.w, s.h, src.spec(), opt);
            std::copy(d.begin(), d.end(), s.px.begin());  // within ±FLT_MAX already
        } else {
            sharpen_level(s.px.data(), s.w, s.h, src.spec(), opt);
        }
        sharpen_seconds += sw.seconds();
    }
    mutable double sharpen_seconds = 0;

    Image encode(const Working& lv) const {
        Image img(level_spec(lv.w, lv.h), storage, Uninitialized{});
        float scale = 1.f;
        const int a = src.spec().alpha_channel;
        if (opt.coverage_alpha && a >= 0) scale = coverage_scale(lv, a, *opt.coverage_alpha, target_coverage);
        tbb::parallel_for(0, lv.h, [&](int y) { store_encoded_row(img, y, lv.row(y), scale); });
        return img;
    }

    double target_coverage = 0;
    void measure_coverage() {
        const int a = src.spec().alpha_channel;
        if (!opt.coverage_alpha || a < 0) return;
        std::size_t n = 0;
        for (int y = 0; y < src.height(); ++y)
            for (int x = 0; x < src.width(); ++x) n += src.get(x, y, a) > *opt.coverage_alpha;
        target_coverage = double(n) / (double(src.width()) * src.height());
    }
};

void check_options(const PyramidOptions& opt) {
    if (opt.finest < 0) throw UsageError("finest level must be >= 0");
    if (opt.coarsest >= 0 && opt.coarsest < opt.finest) throw UsageError("coarsest level is finer than the finest");
    if (opt.coverage_alpha && !(*opt.coverage_alpha > 0.f && *opt.coverage_alpha < 1.f))
        throw UsageError("alpha coverage threshold must be in (0, 1)");
    if (!(opt.sharpen >= 0.f && opt.sharpen <= 100.f)) throw UsageError("sharpening amount must be in [0, 100]");
}

}  // namespace

Pyramid build_mip(Image source, const PyramidOptions& opt) {
    check_options(opt);
    double max_abs = 0;
    Image src = checked_source(std::move(source), opt.fix_nan, &max_abs);
    const auto sizes = mip_sizes(src.width(), src.height(), opt.rounding);
    const int last = opt.coarsest < 0 ? int(sizes.size()) - 1 : std::min(opt.coarsest, int(sizes.size()) - 1);
    if (opt.finest > last) throw UsageError(fmt::format("finest level {} does not exist (the pyramid has {} levels)",
                                                        opt.finest, sizes.size()));
    Builder b(src, opt, max_abs);
    b.measure_coverage();
    for (int k = 1; k <= last; ++k) b.pixels_total += double(sizes[k].first) * sizes[k].second;
    Pyramid p;
    p.first_level = opt.finest;
    p.full_width = src.width(), p.full_height = src.height();
    p.filter = opt.filter;
    p.rounding = opt.rounding;
    p.wrap = opt.wrap;
    Working prev;
    for (int k = 1; k <= last; ++k) {
        Image enc;
        Stopwatch sw;
        const bool keep = k >= opt.finest;
        if (!keep && !cascades(opt)) {  // a direct level below finest feeds no other: not made
            b.tick(sizes[k].first, sizes[k].second);
            continue;
        }
        Working cur = b.step(cascades(opt) && k > 1 ? &prev : nullptr, sizes[k].first, sizes[k].second,
                             keep ? &enc : nullptr);
        if (keep) {
            p.levels.push_back(std::move(enc));
            p.seconds.push_back(sw.seconds());
        }
        prev = std::move(cur);
        b.tick(sizes[k].first, sizes[k].second);
    }
    p.sharpen_seconds = b.sharpen_seconds;
    if (opt.finest == 0) {
        if (b.storage != src.storage() && !opt.keep_level0) src = src.converted(b.storage);
        p.levels.insert(p.levels.begin(), std::move(src));
        p.seconds.insert(p.seconds.begin(), 0.0);
    }
    return p;
}

RipMap build_rip(Image source, const PyramidOptions& opt) {
    check_options(opt);
    double max_abs = 0;
    Image src = checked_source(std::move(source), opt.fix_nan, &max_abs);
    const auto xs = mip_sizes(src.width(), 1, opt.rounding), ys = mip_sizes(1, src.height(), opt.rounding);
    RipMap r;
    r.nx = int(xs.size());
    r.ny = int(ys.size());
    r.rounding = opt.rounding;
    r.wrap = opt.wrap;
    r.levels.resize(std::size_t(r.nx) * r.ny);
    r.seconds.assign(r.levels.size(), 0.0);
    Builder b(src, opt, max_abs);
    b.measure_coverage();
    for (auto [w, _] : xs)
        for (auto [__, h] : ys) b.pixels_total += double(w) * h;
    Working column;  // level (0, ly), the start of row ly
    for (int ly = 0; ly < r.ny; ++ly) {
        const int h = ys[ly].second;
        Stopwatch sw;
        if (ly > 0) column = b.step(cascades(opt) && ly > 1 ? &column : nullptr, src.width(), h, &r.at(0, ly));
        r.seconds[std::size_t(ly) * r.nx] = ly > 0 ? sw.seconds() : 0.0;
        Working prev;
        for (int lx = 1; lx < r.nx; ++lx) {
            const Working* from = ly == 0 ? (lx > 1 && cascades(opt) ? &prev : nullptr) : (cascades(opt) ? (lx > 1 ? &prev : &column) : nullptr);
            sw.reset();
            prev = b.step(from, xs[lx].first, h, &r.at(lx, ly));
            r.seconds[std::size_t(ly) * r.nx + lx] = sw.seconds();
            b.tick(xs[lx].first, h);
        }
    }
    r.sharpen_seconds = b.sharpen_seconds;
    r.at(0, 0) = b.storage != src.storage() ? src.converted(b.storage) : std::move(src);
    return r;
}

Image resample(const Image& src, int w, int h, const PyramidOptions& opt) {
    Builder b(src, opt, scan(src).max_abs);
    Image out;
    b.step(nullptr, w, h, &out);
    return out;
}

std::vector<double> resample_reference(const Image& src, int w, int h, const PyramidOptions& opt) {
    std::vector<double> out(std::size_t(w) * h * src.channels());
    const bool clamp = detail::has_negative_lobes(opt.filter) && !opt.allow_negative;
    ResampleJob<double> job{src.width(), src.height(), src.channels(), w, h, kernel(opt.filter), opt.wrap, clamp, {}, {}};
    const Rows rows_in(opt, src.height(), std::size_t(src.width()) * src.channels()),
        rows_out(opt, h, std::size_t(w) * src.channels());
    job.load = [&](int y, double* row) {
        load_linear_row(src, y, row);
        if (opt.highlight_compress) range_row(src.spec(), row, src.width(), false);
        rows_in.weight(y, row);
    };
    job.store = [&](int y, const double* row) {
        double* o = std::copy(row, row + std::size_t(w) * src.channels(), out.data() + std::size_t(y) * w * src.channels()) -
                    std::size_t(w) * src.channels();
        rows_out.unweight(y, o);
        if (!opt.highlight_compress) return;
        range_row(src.spec(), o, w, true);
        for (std::size_t i = 0; i < std::size_t(w) * src.channels(); ++i) o[i] = std::max(o[i], 0.0);
    };
    detail::resample(job);
    sharpen_level(out.data(), w, h, src.spec(), opt);
    return out;
}

}  // namespace parvo
