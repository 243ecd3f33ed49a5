// The float-storage row kernel of the order-1 builder, shared by the in-memory strips
// (sat_build.cpp) and the streamed table (sat_stream_float.cpp): one set of kernels, one order of
// additions, the same bits.
#pragma once
#include "sat_kernels.h"

#include <parvo/image.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

namespace parvo::detail {

// Float input (half/float/double) into float32 or float64 words via double accumulation.
template <class InT, class W>
struct FloatKernel {
    using In = InT;
    using A = double;
    using Word = W;
    static constexpr bool needs_scratch = std::is_same_v<InT, double>;
    const Image& img;
    const double* offset;
    bool stream = false;
    const In* row(int y, In* scratch) const {
        if constexpr (std::is_same_v<InT, float>) {
            return img.row<float>(y);
        } else {  // double, or any other type converted exactly to double
            if (img.storage() == DataType::float64) return img.row<double>(y);
            img.get_row(y, scratch);
            return scratch;
        }
    }
    const double* offset_row;  // offset[ch] repeated per pixel: pass 1 is one vector loop
    bool strip_totals(int y0, int y1, A* tot) const {
        const int c = img.channels();
        if constexpr (std::is_same_v<In, float>) {  // AVX-512, AVX2 or the scalar twin: the same bits
            const std::size_t n = std::size_t(img.width()) * c;
            const float* in = img.row<float>(y0);
            if constexpr (kernels::x86) {
                if ((c == 1 || c == 2 || c == 4) && kernels::avx512::available())
                    return kernels::avx512::totals_f32(in, n, y1 - y0, tot, n, offset, c), true;
                if ((c == 1 || c == 2 || c == 4) && kernels::avx2::available())
                    return kernels::avx2::totals_f32(in, n, y1 - y0, tot, n, offset, c), true;
            }
            kernels::float_totals(in, n, y1 - y0, tot, n, offset, c);
            return true;
        }
        return false;
    }
    void totals(const In* in, A* tot, int w, int c) const {
        const std::size_t n = std::size_t(w) * c;
        for (std::size_t i = 0; i < n; ++i) tot[i] += double(in[i]) - offset_row[i];
    }
    void rows(const In* in, const double* prev, double* acc, Word* out, int w, int c, double* mx, double* abs) const {
        if constexpr (kernels::x86 && std::is_same_v<In, float>) {
            if (c == 1 && kernels::avx2::available())
                return kernels::avx2::row_f32_c1(in, prev, acc, out, w, offset[0], mx, abs);
            if (c == 4 && kernels::avx512::available())
                return kernels::avx512::row_f32_c4(in, prev, acc, out, w, offset, mx, abs, stream);
            if (c == 4 && kernels::avx2::available())
                return kernels::avx2::row_f32_c4(in, prev, acc, out, w, offset, mx, abs, stream);
        }
        if (c == 1) kernels::float_row_c1_tail(in, prev, acc, out, w, offset[0], 0.0, mx, abs);
        else if (c == 4) kernels::float_row_c4(in, prev, acc, out, w, offset, mx, abs);
        else kernels::float_row_any(in, prev, acc, out, w, c, offset, mx, abs);
    }
};

// Each channel's mean estimated from up to 64 evenly spaced rows, offered top to bottom (a
// stream reads them in order), summed per channel in pixel order, rounded to float (exact in
// either word); 0 where the mean is not finite.
struct OffsetEstimate {
    int w, h, c, samples, next = 0;
    std::vector<double> sum;
    OffsetEstimate(int w, int h, int c) : w(w), h(h), c(c), samples(std::min(h, 64)), sum(std::size_t(c), 0.0) {}
    bool wants(int y) const { return next < samples && y == int((long(next) * h) / samples); }
    void add(const double* row) {
        for (std::size_t j = 0, n = std::size_t(w) * c; j < n; j += std::size_t(c))
            for (int ch = 0; ch < c; ++ch) sum[std::size_t(ch)] += row[j + std::size_t(ch)];
        ++next;
    }
    std::vector<double> offsets() const {
        std::vector<double> o(std::size_t(c), 0.0);
        for (int ch = 0; ch < c; ++ch) {
            const double m = sum[std::size_t(ch)] / (double(samples) * w);
            o[std::size_t(ch)] = std::isfinite(m) ? double(float(m)) : 0.0;
        }
        return o;
    }
};

}  // namespace parvo::detail
