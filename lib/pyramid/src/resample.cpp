// The separable resampler: output rows in parallel blocks; each block filters the input rows
// it needs horizontally into a local buffer (so memory stays a few rows per thread), then
// combines them vertically.
#include "resample_internal.h"

#include <parvo/color.h>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <type_traits>

namespace parvo::detail {

bool has_negative_lobes(Filter f) {
    return f == Filter::lanczos3 || f == Filter::kaiser || f == Filter::mitchell;
}

simd::HorizontalTaps::HorizontalTaps(const Weights& w, int nw)
    : taps(w.taps), nw(nw), index(w.index), range_index(w.index), weight(w.weight_d.data()) {
    for (std::size_t x = 0; x * taps < index.size(); ++x) {
        const std::size_t b = x * taps;
        int counts = -1;  // a tap of this output with a nonzero weight
        for (int t = 0; t < taps && counts < 0; ++t)
            if (w.weight_d[b + t] != 0) counts = t;
        for (int t = 0; t < taps; ++t)
            if (index[b + t] < 0) index[b + t] = nw;
        for (int t = 0; t < taps; ++t) range_index[b + t] = w.weight_d[b + t] == 0 && counts >= 0 ? index[b + counts] : index[b + t];
    }
    find_run(w);
}

void simd::HorizontalTaps::find_run(const Weights& w) {
    const int m = taps > 0 ? int(index.size() / std::size_t(taps)) : 0;
    start.assign(m, -1), first.assign(m, 0), last.assign(m, -1), same_weights.assign(m, 0);
    for (int x = 0, begin = 0; x < m; ++x) {
        const std::size_t b = std::size_t(x) * taps;
        bool ok = w.index[b] >= 0;
        for (int t = 1; t < taps && ok; ++t) ok = w.index[b + t] == w.index[b] + t;
        int t0 = 0, t1 = taps - 1;
        while (t0 < taps && w.weight_d[b + t0] == 0) ++t0;
        while (t1 > t0 && w.weight_d[b + t1] == 0) --t1;
        for (int t = t0; t <= t1 && ok; ++t) ok = w.weight_d[b + t] != 0;  // zero taps only at the ends
        if (!ok || t0 == taps) {
            begin = x + 1;
            continue;
        }
        start[x] = w.index[b], first[x] = t0, last[x] = t1;
        const auto wx = w.weight_d.begin() + std::ptrdiff_t(b);
        same_weights[x] = x > 0 && std::equal(wx, wx + taps, wx - taps);
        if (x + 1 - begin > run_end - run_begin) run_begin = begin, run_end = x + 1;
    }
    if (run_end - run_begin < 2) return;
    const int b = run_begin, step = start[b + 1] - start[b], counted = last[b] - first[b] + 1;
    bool chunks = step > 0 && counted % step == 0;
    for (int x = b + 1; x < run_end && chunks; ++x)
        chunks = first[x] == first[b] && last[x] == last[b] && start[x] - start[x - 1] == step;
    range_step = chunks ? step : 0;
}

namespace {

// Accumulation is in double with double weights whatever T is: then a constant image stays
// exactly constant (float weights sum to 1 only to rounding), and the cost is small beside
// memory traffic.
using Acc = double;
inline const double* weights_of(const Weights& w) { return w.weight_d.data(); }

// One horizontal pass: in has nw+1 pixels (the last is zero, for black taps).
template <class T, int NC>
void filter_row(const T* in, int nc_dyn, const Weights& wx, const simd::HorizontalTaps* fast, int nw, int mw, T* out,
                T* lo, T* hi) {
    const int nc = NC > 0 ? NC : nc_dyn, taps = wx.taps;
    const Acc* wt = weights_of(wx);
    if constexpr (std::is_same_v<T, float>)
        if (fast) return simd::filter_row_f32(in, nc, *fast, mw, out, lo, hi);
    for (int x = 0; x < mw; ++x) {
        std::array<Acc, 8> acc{};
        T* o = out + std::size_t(x) * nc;
        const int* ix = wx.index.data() + std::size_t(x) * taps;
        const Acc* w = wt + std::size_t(x) * taps;
        if (NC > 0) {
            for (int t = 0; t < taps; ++t) {
                const T* p = in + std::size_t(ix[t] < 0 ? nw : ix[t]) * NC;
                for (int c = 0; c < NC; ++c) acc[c] += w[t] * p[c];
            }
            for (int c = 0; c < NC; ++c) o[c] = T(acc[c]);
        } else {
            for (int c0 = 0; c0 < nc; c0 += 8) {
                const int cn = std::min(8, nc - c0);
                acc.fill(0);
                for (int t = 0; t < taps; ++t) {
                    const T* p = in + std::size_t(ix[t] < 0 ? nw : ix[t]) * nc + c0;
                    for (int c = 0; c < cn; ++c) acc[c] += w[t] * p[c];
                }
                for (int c = 0; c < cn; ++c) o[c0 + c] = T(acc[c]);
            }
        }
        if (lo) {  // the range of the taps that count, kept in registers (lo/hi may alias nothing)
            if (NC > 0) {
                std::array<T, NC> l, h;
                l.fill(std::numeric_limits<T>::max());
                h.fill(std::numeric_limits<T>::lowest());
                for (int t = 0; t < taps; ++t) {
                    if (w[t] == 0) continue;
                    const T* p = in + std::size_t(ix[t] < 0 ? nw : ix[t]) * NC;
                    for (int c = 0; c < NC; ++c) l[c] = std::min(l[c], p[c]), h[c] = std::max(h[c], p[c]);
                }
                std::copy(l.begin(), l.end(), lo + std::size_t(x) * NC);
                std::copy(h.begin(), h.end(), hi + std::size_t(x) * NC);
            } else {
                for (int c = 0; c < nc; ++c) {
                    T l = std::numeric_limits<T>::max(), h = std::numeric_limits<T>::lowest();
                    for (int t = 0; t < taps; ++t) {
                        if (w[t] == 0) continue;
                        const T v = in[std::size_t(ix[t] < 0 ? nw : ix[t]) * nc + c];
                        l = std::min(l, v), h = std::max(h, v);
                    }
                    lo[std::size_t(x) * nc + c] = l;
                    hi[std::size_t(x) * nc + c] = h;
                }
            }
        }
    }
}

// Buffers live per thread for the whole job: fresh multi-MiB blocks per block of rows cost
// a page fault per 4 KiB (a third of the run time of wide kernels).
template <class T>
struct Scratch {
    std::vector<int> need;
    std::vector<T> in;
    std::vector<T, NoFill<T>> rows, lo, hi, res, olo, ohi;
    std::vector<Acc, NoFill<Acc>> out;
};

// The input rows that output rows y0 .. y1 - 1 read, sorted, each once.
void rows_needed(const Weights& wy, int y0, int y1, std::vector<int>& need) {
    need.clear();
    for (int y = y0; y < y1; ++y)
        for (int t = 0; t < wy.taps; ++t)
            if (wy.index[std::size_t(y) * wy.taps + t] >= 0) need.push_back(wy.index[std::size_t(y) * wy.taps + t]);
    std::sort(need.begin(), need.end());
    need.erase(std::unique(need.begin(), need.end()), need.end());
}

// The two passes are kept out of line ([[gnu::noinline]]): a split whose passes the compiler
// inlined back into one function made mkmip on a 4096² image 28% slower.

// Needed input rows need[r0 .. r1) loaded into `in` and filtered into their slots.
template <class T, int NC>
void filter_rows(const ResampleJob<T>& job, const Weights& wx, const simd::HorizontalTaps* fast, Scratch<T>& sc,
                 std::vector<T>& in, std::size_t r0, std::size_t r1) {
    const std::size_t out_row = std::size_t(job.mw) * job.nc;
    const bool clamp = job.clamp_to_range;
    for (std::size_t r = r0; r < r1; ++r) {
        job.load(sc.need[r], in.data());
        filter_row<T, NC>(in.data(), job.nc, wx, fast, job.nw, job.mw, sc.rows.data() + r * out_row,
                          clamp ? sc.lo.data() + r * out_row : nullptr, clamp ? sc.hi.data() + r * out_row : nullptr);
    }
}

// Horizontal pass: needed input row need[r] filtered into slot r of sc.rows (with its
// footprint's range in lo/hi when clamping); slot need.size() is the black row. `parallel`:
// the rows on the pool (one block of output rows for the whole level).
template <class T, int NC>
[[gnu::noinline]] void horizontal_pass(const ResampleJob<T>& job, const Weights& wx, const simd::HorizontalTaps* fast,
                                       Scratch<T>& sc, bool parallel) {
    const int nc = job.nc, mw = job.mw;
    const std::size_t out_row = std::size_t(mw) * nc;
    const bool clamp = job.clamp_to_range;
    const std::vector<int>& need = sc.need;
    std::vector<T>& in = sc.in;  // load() writes nw pixels; the black pixel and padding stay 0
    if (in.empty()) in.assign((std::size_t(job.nw) + 1) * nc + 1, T(0));
    // Rows are written by filter_row; only the last (black) row needs its zeros.
    auto& rows = sc.rows;
    auto& lo = sc.lo;
    auto& hi = sc.hi;
    rows.resize((need.size() + 1) * out_row);
    std::fill(rows.end() - std::ptrdiff_t(out_row), rows.end(), T(0));
    if (clamp) {
        lo.resize((need.size() + 1) * out_row);
        hi.resize((need.size() + 1) * out_row);
        std::fill(lo.end() - std::ptrdiff_t(out_row), lo.end(), T(0));
        std::fill(hi.end() - std::ptrdiff_t(out_row), hi.end(), T(0));
    }
    if (!parallel) return filter_rows<T, NC>(job, wx, fast, sc, in, 0, need.size());
    tbb::enumerable_thread_specific<std::vector<T>> ins(in);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, need.size()), [&](const tbb::blocked_range<std::size_t>& r) {
        filter_rows<T, NC>(job, wx, fast, sc, ins.local(), r.begin(), r.end());
    });
}

// Output row y of the vertical pass from its filtered input rows (slot(iy) gives the row, and
// its range in lo/hi when clamping; iy < 0 is the black row); one implementation for the
// whole-image pass and the streaming one, so both give the same bits.
template <class T, class Slot>
inline void combine_row(const Weights& wy, int y, std::size_t out_row, bool clamp, Slot&& slot, Acc* out, T* res,
                        T* olo, T* ohi) {
    std::fill(out, out + out_row, Acc(0));
    if (clamp) {
        std::fill(olo, olo + out_row, std::numeric_limits<T>::max());
        std::fill(ohi, ohi + out_row, std::numeric_limits<T>::lowest());
    }
    const Acc* wt = weights_of(wy);
    for (int t = 0; t < wy.taps; ++t) {
        const int iy = wy.index[std::size_t(y) * wy.taps + t];
        const Acc w = wt[std::size_t(y) * wy.taps + t];
        if (w == 0) continue;
        const T *src, *l, *h;
        slot(iy, src, l, h);
        for (std::size_t i = 0; i < out_row; ++i) out[i] += w * src[i];
        if (clamp)
            for (std::size_t i = 0; i < out_row; ++i) {
                olo[i] = std::min(olo[i], l[i]);
                ohi[i] = std::max(ohi[i], h[i]);
            }
    }
    for (std::size_t i = 0; i < out_row; ++i) res[i] = T(out[i]);
    if (clamp)
        for (std::size_t i = 0; i < out_row; ++i) res[i] = std::clamp(res[i], olo[i], ohi[i]);
}

// Vertical pass: output rows y0 .. y1 - 1 combined from the filtered rows (clamped to their
// footprint's range when asked) and stored.
template <class T>
[[gnu::noinline]] void vertical_pass(const ResampleJob<T>& job, const Weights& wy, int y0, int y1, const Scratch<T>& from,
                                     Scratch<T>& sc) {
    const std::size_t out_row = std::size_t(job.mw) * job.nc;
    const bool clamp = job.clamp_to_range;
    const std::vector<int>& need = from.need;
    sc.out.resize(out_row);
    sc.res.resize(out_row);
    sc.olo.resize(clamp ? out_row : 0);
    sc.ohi.resize(clamp ? out_row : 0);
    auto slot = [&](int iy, const T*& src, const T*& l, const T*& h) {
        const std::size_t s =
            iy < 0 ? need.size() : std::size_t(std::lower_bound(need.begin(), need.end(), iy) - need.begin());
        src = from.rows.data() + s * out_row;
        l = clamp ? from.lo.data() + s * out_row : nullptr;
        h = clamp ? from.hi.data() + s * out_row : nullptr;
    };
    for (int y = y0; y < y1; ++y) {
        combine_row<T>(wy, y, out_row, clamp, slot, sc.out.data(), sc.res.data(), sc.olo.data(), sc.ohi.data());
        job.store(y, sc.res.data());
    }
}

template <class T, int NC>
void run(const ResampleJob<T>& job) {
    const Weights wx = resample_weights(job.nw, job.mw, job.kernel, job.wrap.s);
    const Weights wy = resample_weights(job.nh, job.mh, job.kernel, job.wrap.t);
    std::optional<simd::HorizontalTaps> fast;
    if (std::is_same_v<T, float>) fast = fast_taps(wx, job.nw, job.nc);
    const std::size_t out_row = std::size_t(job.mw) * job.nc;
    // Blocks of output rows sized so one block's input rows are a few MiB.
    const int block = std::max(1, std::min(64, int((8u << 20) / (sizeof(T) * (out_row + 1) * std::max(1, wy.taps)))));
    const int blocks = (job.mh + block - 1) / block;
    // Small levels: all input rows filtered once, in parallel, then the output rows. In blocks a
    // small level was one task (64 rows or fewer: one core), or its blocks' footprints overlapped
    // (Lanczos-3 at 128²: each input row filtered 1.5 times). The filtered rows must fit 32 MiB
    // and a quarter of the input's floats, within what mkmip's memory model gives the resampler.
    const std::size_t whole = (std::size_t(job.nh) + 1) * out_row * sizeof(T) * (job.clamp_to_range ? 3 : 1);
    const std::size_t cap = std::min(std::size_t(32) << 20, std::size_t(job.nw) * job.nh * job.nc * sizeof(T) / 4);
    if (blocks == 1 || whole <= cap) {
        Scratch<T> all;  // the level's filtered rows, shared; each thread combines into its own
        tbb::enumerable_thread_specific<Scratch<T>> work;
        rows_needed(wy, 0, job.mh, all.need);
        horizontal_pass<T, NC>(job, wx, fast ? &*fast : nullptr, all, true);
        tbb::parallel_for(0, job.mh, [&](int y) { vertical_pass<T>(job, wy, y, y + 1, all, work.local()); });
        return;
    }
    tbb::enumerable_thread_specific<Scratch<T>> scratch;
    tbb::parallel_for(0, blocks, [&](int b) {
        Scratch<T>& sc = scratch.local();
        const int y0 = b * block, y1 = std::min(job.mh, y0 + block);
        rows_needed(wy, y0, y1, sc.need);
        horizontal_pass<T, NC>(job, wx, fast ? &*fast : nullptr, sc, false);
        vertical_pass<T>(job, wy, y0, y1, sc, sc);
    });
}

}  // namespace

template <class T>
void resample(const ResampleJob<T>& job) {
    switch (job.nc) {
        case 1: return run<T, 1>(job);
        case 2: return run<T, 2>(job);
        case 3: return run<T, 3>(job);
        case 4: return run<T, 4>(job);
        default: return run<T, 0>(job);
    }
}
template void resample<float>(const ResampleJob<float>&);
template void resample<double>(const ResampleJob<double>&);

template <class T>
void filter_row_any(const T* in, int nc, const Weights& wx, const simd::HorizontalTaps* fast, int nw, int mw, T* out,
                    T* lo, T* hi) {
    switch (nc) {
        case 1: return filter_row<T, 1>(in, nc, wx, fast, nw, mw, out, lo, hi);
        case 2: return filter_row<T, 2>(in, nc, wx, fast, nw, mw, out, lo, hi);
        case 3: return filter_row<T, 3>(in, nc, wx, fast, nw, mw, out, lo, hi);
        case 4: return filter_row<T, 4>(in, nc, wx, fast, nw, mw, out, lo, hi);
        default: return filter_row<T, 0>(in, nc, wx, fast, nw, mw, out, lo, hi);
    }
}
template void filter_row_any<float>(const float*, int, const Weights&, const simd::HorizontalTaps*, int, int, float*,
                                    float*, float*);
template void filter_row_any<double>(const double*, int, const Weights&, const simd::HorizontalTaps*, int, int,
                                     double*, double*, double*);

template <class T>
void combine_row_any(const Weights& wy, int y, std::size_t out_row, bool clamp, const RowOf<T>& row, double* acc,
                     T* res, T* olo, T* ohi) {
    combine_row<T>(wy, y, out_row, clamp, row, acc, res, olo, ohi);
}
template void combine_row_any<float>(const Weights&, int, std::size_t, bool, const RowOf<float>&, double*, float*,
                                     float*, float*);
template void combine_row_any<double>(const Weights&, int, std::size_t, bool, const RowOf<double>&, double*, double*,
                                      double*, double*);

std::optional<simd::HorizontalTaps> fast_taps(const Weights& wx, int nw, int nc) {
    std::optional<simd::HorizontalTaps> fast;
    if ((nc == 3 || nc == 4) && wx.taps > 1 && simd::available()) fast.emplace(wx, nw);
    return fast;
}

}  // namespace parvo::detail
