// stream_mip: each level a resampler fed input rows in any order. An output row is combined once
// every input row its nonzero vertical taps read has been filtered horizontally; a filtered row
// is dropped once no pending output row reads it.
#include <parvo/pyramid_stream.h>

#include "resample_internal.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <fmt/format.h>

namespace parvo {
namespace {

struct InRow {
    int y;
    const float* px;
};

// One level's resampler (nw×nh → mw×mh) over rows that arrive in any order, filtering in T:
// float, or double where build_mip accumulates in double (its wide levels, clamped to ±FLT_MAX).
template <class T>
class LevelStream {
public:
    LevelStream(int nw, int nh, int nc, int mw, int mh, const PyramidOptions& opt)
        : nw_(nw), nc_(nc), mw_(mw), mh_(mh), out_row_(std::size_t(mw) * nc),
          wx_(resample_weights(nw, mw, kernel(opt.filter), opt.wrap.s)),
          wy_(resample_weights(nh, mh, kernel(opt.filter), opt.wrap.t)),
          clamp_(detail::has_negative_lobes(opt.filter) && !opt.allow_negative),
          fast_(std::is_same_v<T, float> ? detail::fast_taps(wx_, nw, nc) : std::nullopt),
          missing_(std::size_t(mh), 0), uses_(std::size_t(nh), 0), slot_of_(std::size_t(nh), -1) {
        std::vector<std::vector<int>> deps(static_cast<std::size_t>(mh));
        for (int y = 0; y < mh; ++y) {
            auto& d = deps[std::size_t(y)];
            for (int t = 0; t < wy_.taps; ++t) {
                const std::size_t i = std::size_t(y) * wy_.taps + t;
                if (wy_.weight_d[i] != 0 && wy_.index[i] >= 0) d.push_back(wy_.index[i]);
            }
            std::sort(d.begin(), d.end());
            d.erase(std::unique(d.begin(), d.end()), d.end());
            missing_[std::size_t(y)] = int(d.size());
            for (int iy : d) ++uses_[std::size_t(iy)];
            if (d.empty()) ready_.push_back(y);
        }
        start_.assign(std::size_t(nh) + 1, 0);  // readers of each input row, CSR
        for (int iy = 0; iy < nh; ++iy) start_[std::size_t(iy) + 1] = start_[std::size_t(iy)] + uses_[std::size_t(iy)];
        readers_.resize(std::size_t(start_.back()));
        std::vector<int> fill(start_.begin(), start_.end() - 1);
        for (int y = 0; y < mh; ++y)
            for (int iy : deps[std::size_t(y)]) readers_[std::size_t(fill[std::size_t(iy)]++)] = y;
        black_.assign(out_row_, T(0));
    }

    int width() const { return mw_; }
    std::size_t row_values() const { return out_row_; }
    std::size_t kept_peak() const { return peak_; }

    // Filters `rows`, then combines the output rows they complete into `out` (their indices, in
    // increasing order, in `ys`).
    void push(const std::vector<InRow>& rows, std::vector<int>& ys, std::vector<float>& out) {
        std::vector<std::pair<int, int>> jobs;  // (row, slot) of the rows some output reads
        for (const InRow& r : rows)
            if (uses_[std::size_t(r.y)] > 0) jobs.emplace_back(int(&r - rows.data()), take_slot(r.y));
        tbb::parallel_for(std::size_t(0), jobs.size(), [&](std::size_t j) {
            const InRow& r = rows[std::size_t(jobs[j].first)];
            std::vector<T>& in = padded_.local();
            if (in.empty()) in.assign((std::size_t(nw_) + 1) * nc_ + 1, T(0));  // the black pixel, padding
            std::copy(r.px, r.px + std::size_t(nw_) * nc_, in.data());
            Slot& s = slots_[std::size_t(jobs[j].second)];
            detail::filter_row_any<T>(in.data(), nc_, wx_, fast_ ? &*fast_ : nullptr, nw_, mw_, s.v.data(),
                                          clamp_ ? s.lo.data() : nullptr, clamp_ ? s.hi.data() : nullptr);
        });
        for (const auto& [i, _] : jobs) {
            const int iy = rows[std::size_t(i)].y;
            for (int k = start_[std::size_t(iy)]; k < start_[std::size_t(iy) + 1]; ++k)
                if (--missing_[std::size_t(readers_[std::size_t(k)])] == 0) ready_.push_back(readers_[std::size_t(k)]);
        }
        std::sort(ready_.begin(), ready_.end());
        ys.swap(ready_);
        ready_.clear();
        out.resize(ys.size() * out_row_);
        combine(ys, out);
        release(ys);
    }

private:
    struct Slot {
        std::vector<T> v, lo, hi;
    };
    struct Acc {
        std::vector<double> acc;
        std::vector<T> olo, ohi, res;  // res: a double row before its clamp to float
    };

    int take_slot(int iy) {
        int s;
        if (!free_.empty()) {
            s = free_.back();
            free_.pop_back();
        } else {
            s = int(slots_.size());
            slots_.push_back({std::vector<T>(out_row_), std::vector<T>(clamp_ ? out_row_ : 0),
                              std::vector<T>(clamp_ ? out_row_ : 0)});
        }
        slot_of_[std::size_t(iy)] = s;
        peak_ = std::max(peak_, slots_.size() - free_.size());
        return s;
    }

    void combine(const std::vector<int>& ys, std::vector<float>& out) {
        const detail::RowOf<T> row = [&](int iy, const T*& v, const T*& l, const T*& h) {
            if (iy < 0) {
                v = l = h = black_.data();
                return;
            }
            const Slot& s = slots_[std::size_t(slot_of_[std::size_t(iy)])];
            v = s.v.data(), l = s.lo.data(), h = s.hi.data();
        };
        tbb::parallel_for(std::size_t(0), ys.size(), [&](std::size_t i) {
            Acc& a = acc_.local();
            a.acc.resize(out_row_);
            a.olo.resize(clamp_ ? out_row_ : 0);
            a.ohi.resize(clamp_ ? out_row_ : 0);
            float* o = out.data() + i * out_row_;
            if constexpr (std::is_same_v<T, float>) {
                detail::combine_row_any<float>(wy_, ys[i], out_row_, clamp_, row, a.acc.data(), o, a.olo.data(),
                                               a.ohi.data());
            } else {  // as build_mip's wide store
                a.res.resize(out_row_);
                detail::combine_row_any<double>(wy_, ys[i], out_row_, clamp_, row, a.acc.data(), a.res.data(),
                                                a.olo.data(), a.ohi.data());
                for (std::size_t j = 0; j < out_row_; ++j)
                    o[j] = float(std::clamp(a.res[j], -3.4028234663852886e38, 3.4028234663852886e38));
            }
        });
    }

    // The combined rows read their inputs for the last time: free the rows nobody reads now.
    void release(const std::vector<int>& ys) {
        for (int y : ys) {
            for (int t = 0; t < wy_.taps; ++t) {
                const std::size_t i = std::size_t(y) * wy_.taps + t;
                if (wy_.weight_d[i] != 0 && wy_.index[i] >= 0) seen_.push_back(wy_.index[i]);
            }
            std::sort(seen_.begin(), seen_.end());
            seen_.erase(std::unique(seen_.begin(), seen_.end()), seen_.end());
            for (int iy : seen_)
                if (--uses_[std::size_t(iy)] == 0) free_.push_back(slot_of_[std::size_t(iy)]), slot_of_[std::size_t(iy)] = -1;
            seen_.clear();
        }
    }

    int nw_, nc_, mw_, mh_;
    std::size_t out_row_;
    Weights wx_, wy_;
    bool clamp_;
    std::optional<detail::simd::HorizontalTaps> fast_;
    std::vector<int> missing_, uses_, slot_of_, start_, readers_, ready_, free_, seen_;
    std::vector<Slot> slots_;
    std::vector<T> black_;
    std::size_t peak_ = 0;
    tbb::enumerable_thread_specific<std::vector<T>> padded_;
    tbb::enumerable_thread_specific<Acc> acc_;
};

// The first non-finite value in a band, refused (a caller that measured level 0 refuses it first,
// with build_mip's words), and a magnitude beyond 1e30 when level 0 was measured below it.
void check_band(const float* v, int y0, int n, int w, int nc, bool wide) {
    const std::size_t row = std::size_t(w) * nc;
    // First a scan the compiler vectorizes, on the bits of |v| (ordered as the magnitudes, NaN
    // and infinities above every finite float): over `limit`, the largest float allowed, is
    // non-finite or (unless wide) beyond the float filter's range. A call per value here was
    // 0.2 s of the driver's serial time at 8192² RGB.
    float limit = wide ? std::numeric_limits<float>::max() : float(kFloatFilterMaxAbs);
    if (double(limit) > kFloatFilterMaxAbs) limit = std::nextafter(limit, 0.f);
    const std::uint32_t lim = std::bit_cast<std::uint32_t>(limit);
    std::uint32_t over = 0;
    for (std::size_t i = 0; i < row * std::size_t(n); ++i) over |= (std::bit_cast<std::uint32_t>(v[i]) & 0x7fffffffu) > lim;
    if (!over) return;
    for (std::size_t i = 0; i < row * std::size_t(n); ++i) {
        if (std::isfinite(v[i]) && (wide || !filters_in_double(std::abs(double(v[i]))))) continue;
        const int y = y0 + int(i / row), x = int(i % row) / nc, c = int(i % row) % nc;
        if (!std::isfinite(v[i]))
            throw Error(fmt::format("non-finite value (first at x={}, y={}, channel {}); a repair mode (black or "
                                    "box3) would replace them",
                                    x, y, c),
                        Remedy::repair_nonfinite);
        throw Error(fmt::format("value {} at x={}, y={}, channel {} is beyond 1e30, but level 0's largest "
                                "magnitude was given as at most 1e30 (stream_mip's max_abs): it is filtered in float",
                                v[i], x, y, c));
    }
}

struct Chain {
    std::vector<std::pair<int, int>> sizes;
    int last = 0;
};

Chain chain_of(int w, int h, const PyramidOptions& opt) {
    Chain c{mip_sizes(w, h, opt.rounding), 0};
    c.last = opt.coarsest < 0 ? int(c.sizes.size()) - 1 : std::min(opt.coarsest, int(c.sizes.size()) - 1);
    if (opt.finest < 0) throw UsageError("finest level must be >= 0");
    if (opt.finest > c.last)
        throw UsageError(fmt::format("finest level {} does not exist (the pyramid has {} levels)", opt.finest,
                                     c.sizes.size()));
    return c;
}

}  // namespace

std::string mip_stream_blocker(const PyramidOptions& opt) {
    if (opt.fix_nan != FixNan::none) return "repair of non-finite values";
    if (opt.highlight_compress) return "highlight compression";
    if (opt.sharpen > 0) return "sharpening";
    if (opt.coverage_alpha) return "alpha coverage";
    if (opt.solid_angle_rows) return "lat-long row weights";
    return "";
}

namespace {

// stream_mip's driver over levels filtering in T.
template <class T>
void drive(int w, int h, int nc, const PyramidOptions& opt, const Chain& ch, const MipRowSource& source,
           const MipRowSink& sink, int band) {
    const bool cascade = cascades(opt);
    std::vector<LevelStream<T>> lv;
    lv.reserve(std::size_t(ch.last));
    for (int k = 1; k <= ch.last; ++k) {
        const auto [nw, nh] = cascade ? ch.sizes[std::size_t(k) - 1] : ch.sizes[0];
        lv.emplace_back(nw, nh, nc, ch.sizes[std::size_t(k)].first, ch.sizes[std::size_t(k)].second, opt);
    }
    double total = 0, done = 0;
    for (int k = 1; k <= ch.last; ++k) total += double(ch.sizes[std::size_t(k)].first) * ch.sizes[std::size_t(k)].second;
    std::vector<std::vector<int>> ys_of(lv.size());
    std::vector<std::vector<float>> out_of(lv.size());
    // Hands level k's completed rows to the sink and, cascading, on to k + 1.
    std::function<void(int)> emit;
    auto feed = [&](int k, const std::vector<InRow>& rows) {
        lv[std::size_t(k) - 1].push(rows, ys_of[std::size_t(k) - 1], out_of[std::size_t(k) - 1]);
        emit(k);
    };
    emit = [&](int k) {
        LevelStream<T>& L = lv[std::size_t(k) - 1];
        const std::vector<int>& ys = ys_of[std::size_t(k) - 1];
        const std::vector<float>& out = out_of[std::size_t(k) - 1];
        for (std::size_t i = 0; i < ys.size();) {  // runs of consecutive rows
            std::size_t j = i + 1;
            while (j < ys.size() && ys[j] == ys[j - 1] + 1) ++j;
            if (k >= opt.finest) sink(k, ys[i], int(j - i), out.data() + i * L.row_values());
            i = j;
        }
        done += double(ys.size()) * L.width();
        if (opt.progress && total > 0) opt.progress(std::min(1.0, done / total));
        if (!cascade || k == ch.last || ys.empty()) return;
        std::vector<InRow> next(ys.size());
        for (std::size_t i = 0; i < ys.size(); ++i) next[i] = {ys[i], out.data() + i * L.row_values()};
        feed(k + 1, next);
    };
    std::vector<float> buf(std::size_t(std::max(1, band)) * w * nc);
    for (int y0 = 0; y0 < h; y0 += band) {  // level 0 is read even when it is the only level (1x1)
        const int n = std::min(band, h - y0);
        source(y0, n, buf.data());
        check_band(buf.data(), y0, n, w, nc, std::is_same_v<T, double>);
        if (ch.last == 0) continue;
        std::vector<InRow> rows(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) rows[std::size_t(i)] = {y0 + i, buf.data() + std::size_t(i) * w * nc};
        if (cascade) {
            feed(1, rows);
            continue;
        }
        // Direct: every level from the same band, the levels at once (a coarse level alone has
        // few rows to spread), then their rows to the sink in level order.
        tbb::parallel_for(1, ch.last + 1, [&](int k) {
            lv[std::size_t(k) - 1].push(rows, ys_of[std::size_t(k) - 1], out_of[std::size_t(k) - 1]);
        });
        for (int k = 1; k <= ch.last; ++k) emit(k);
    }
}

}  // namespace

void stream_mip(int w, int h, int nc, const PyramidOptions& opt, const MipRowSource& source, const MipRowSink& sink,
                int band, double max_abs) {
    if (const std::string b = mip_stream_blocker(opt); !b.empty()) throw UsageError(b + " needs the whole image");
    const Chain ch = chain_of(w, h, opt);
    if (filters_in_double(max_abs)) drive<double>(w, h, nc, opt, ch, source, sink, band);
    else drive<float>(w, h, nc, opt, ch, source, sink, band);
}

std::size_t mip_stream_bytes(int w, int h, int nc, const PyramidOptions& opt, int band, double max_abs) {
    const Chain ch = chain_of(w, h, opt);
    const Kernel kr = kernel(opt.filter);
    const bool cascade = cascades(opt);
    std::size_t bytes = std::size_t(band) * w * nc * sizeof(float);  // the level-0 band
    const int planes = detail::has_negative_lobes(opt.filter) && !opt.allow_negative ? 3 : 1;
    const std::size_t value = filters_in_double(max_abs) ? sizeof(double) : sizeof(float);  // a kept row's
    for (int k = 1; k <= ch.last; ++k) {
        const auto [mw, mh] = ch.sizes[std::size_t(k)];
        const int nh = cascade ? ch.sizes[std::size_t(k) - 1].second : h;
        const Weights wy = resample_weights(nh, mh, kr, opt.wrap.t);
        // kept rows: the taps of a band's outputs plus the band (and the first rows under periodic
        // wrap); the band's outputs themselves
        const double scale = double(nh) / mh;
        const std::size_t kept = std::size_t(wy.taps) * 2 + std::size_t(std::ceil(band / (cascade ? 1.0 : scale))) + 2;
        bytes += std::min<std::size_t>(kept, std::size_t(nh)) * mw * nc * value * planes;
        bytes += std::size_t(std::ceil(band / scale) + 1) * mw * nc * sizeof(float);
        bytes += std::size_t(wy.taps) * mh * sizeof(int) * 2;  // the dependency tables
        // the weight tables (index, float and double weights; the SIMD taps' two indices), which
        // for direct filters grow with the level's scale: tens of MiB over an 8192² chain
        const int nw = cascade ? ch.sizes[std::size_t(k) - 1].first : w;
        const std::size_t tx = std::size_t(std::ceil(2 * kr.radius * std::max(1.0, double(nw) / mw))) + 2;
        bytes += (tx * mw * 24 + std::size_t(wy.taps) * mh * 16);
    }
    return bytes;
}

}  // namespace parvo
