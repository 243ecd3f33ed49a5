// Separable polyphase resampling of interleaved float/double rows; shared by pyramid.cpp.
#pragma once
#include <parvo/filter.h>
#include <parvo/color.h>
#include <parvo/image.h>

#include <parvo/detail/simd.h>

#include <functional>
#include <optional>
#include <vector>

namespace parvo::detail {

// Row callbacks: load(y, out) fills input row y (n_w * nc values, linear premultiplied);
// store(y, row) receives output row y (m_w * nc values). store is called concurrently for
// different rows.
template <class T>
struct ResampleJob {
    int nw = 0, nh = 0, nc = 0, mw = 0, mh = 0;
    Kernel kernel;
    Wrap wrap;
    bool clamp_to_range = false;  // clamp each output to the min/max of its footprint
    std::function<void(int, T*)> load;
    std::function<void(int, const T*)> store;
};

template <class T> void resample(const ResampleJob<T>& job);
extern template void resample<float>(const ResampleJob<float>&);
extern template void resample<double>(const ResampleJob<double>&);

// Whether the kernel has negative lobes (and so can overshoot).
bool has_negative_lobes(Filter f);


namespace simd {

// Weights of a horizontal pass without branches: black taps (-1) point at pixel nw (zero), and
// for the footprint's range a zero-weight tap points at a tap that counts (duplicates leave a
// min/max unchanged), so both loops run over every tap.
struct HorizontalTaps {
    int taps = 0, nw = 0;
    std::vector<int> index, range_index;
    const double* weight = nullptr;
    // Outputs run_begin .. run_end - 1 read pixels start[x] .. start[x] + taps - 1 (no black or
    // wrapped tap), and the taps that count are first[x] .. last[x]: the longest such run, where
    // a pass may read pixels by offset rather than by index (empty when there is none);
    // same_weights[x]: output x's weights are output x - 1's, bit for bit. range_step: the run's
    // outputs count the same taps, a whole number of range_step pixels, range_step pixels apart
    // (0 when not).
    int run_begin = 0, run_end = 0, range_step = 0;
    std::vector<int> start, first, last;
    std::vector<char> same_weights;
    HorizontalTaps(const Weights& w, int nw);

  private:
    void find_run(const Weights& w);
};

// filter_row for 3 or 4 float channels (resample_avx2.cpp): same bits as the scalar loop. `in`
// holds nw + 1 pixels (the last black) and one more float of padding.
void filter_row_f32(const float* in, int nc, const HorizontalTaps& h, int mw, float* out, float* lo, float* hi);
}  // namespace simd

// Row primitives of the resampler, for the streaming builder (pyramid_stream.cpp), the same
// code as resample's passes. filter_row_any: one horizontal pass (`in` as filter_row_f32's);
// fast_taps: the SIMD taps resample uses for float rows of nc channels, or none (double rows
// take the scalar loop, as resample<double> does).
template <class T>
void filter_row_any(const T* in, int nc, const Weights& wx, const simd::HorizontalTaps* fast, int nw, int mw, T* out,
                    T* lo, T* hi);
extern template void filter_row_any<float>(const float*, int, const Weights&, const simd::HorizontalTaps*, int, int,
                                           float*, float*, float*);
extern template void filter_row_any<double>(const double*, int, const Weights&, const simd::HorizontalTaps*, int, int,
                                            double*, double*, double*);
std::optional<simd::HorizontalTaps> fast_taps(const Weights& wx, int nw, int nc);
// Output row y of the vertical pass: row(iy, row, lo, hi) names filtered input row iy's values
// and range (iy < 0: the black row); acc, res (and olo/ohi when clamping) hold out_row values.
template <class T> using RowOf = std::function<void(int, const T*&, const T*&, const T*&)>;
template <class T>
void combine_row_any(const Weights& wy, int y, std::size_t out_row, bool clamp, const RowOf<T>& row, double* acc,
                     T* res, T* olo, T* ohi);
extern template void combine_row_any<float>(const Weights&, int, std::size_t, bool, const RowOf<float>&, double*,
                                            float*, float*, float*);
extern template void combine_row_any<double>(const Weights&, int, std::size_t, bool, const RowOf<double>&, double*,
                                             double*, double*, double*);

}  // namespace parvo::detail
