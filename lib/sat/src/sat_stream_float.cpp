// Float-storage tables streamed (sat_stream_internal.h): build_sat's strips replayed one strip of
// rows at a time. A strip's column totals (the same kernel over the same rows) join the running
// column sums in strip order, the strip's rows start from their row prefix: every addition is the
// in-memory build's, in its order, so the entries and the bounds have the same bits.
#include "sat_float_kernel.h"
#include "sat_strips.h"
#include "sat_stream_internal.h"

#include <cmath>

namespace parvo::detail {

BandSource::BandSource(const std::string& input, const ReadOptions& ro, bool texture)
    : in_(RowReader::open(input, ro)), texture_(texture), spec_(in_->spec()) {
    if (texture_) spec_.colorspace = ColorSpace::linear;
}

Image BandSource::next(int rows) {
    ImageSpec s = in_->spec();
    s.height = std::min(rows, s.height - in_->next_row());
    Image band(s, in_->storage(), Uninitialized{});
    in_->read(s.height, band.raw());
    if (!texture_) return band;
    ImageSpec t = spec_;
    t.height = s.height;
    Image values(t, DataType::float32, Uninitialized{});
    for (int y = 0; y < s.height; ++y) texture_row(band, y, values.row<float>(y));
    return values;
}

int float_strip_height(int w, int h, int c, DataType summed) {
    const std::size_t n = std::size_t(w) * c;
    return summed == DataType::float32 ? Strips<FloatKernel<float, float>>::strip_height(n, h)
                                       : Strips<FloatKernel<double, float>>::strip_height(n, h);
}

namespace {

// One pass of the strips: bounds into `sums`, rows into `out` when given.
template <class In, class W>
void float_strips(BandSource& src, const std::vector<double>& offset, FloatSums& sums, RowWriter* out) {
    using K = FloatKernel<In, W>;
    const int w = src.spec().width, h = src.spec().height, c = src.spec().channels;
    const std::size_t n = std::size_t(w) * c, lanes = std::size_t(std::max(c, 16));
    const int sh = Strips<K>::strip_height(n, h), strips = (h + sh - 1) / sh;
    Row<double> offset_row(n), above(n, 0.0), buf(n), tot(n);
    for (std::size_t i = 0; i < n; ++i) offset_row[i] = offset[i % std::size_t(c)];
    Row<In> scratch(K::needs_scratch ? n : 0);
    std::vector<W> row(out ? n : 0);
    std::vector<double> abs(lanes, 0.0);
    sums.max_abs.assign(std::size_t(c), 0.0);
    sums.abs_sum.assign(std::size_t(c), 0.0);
    sums.strips = strips;
    for (int s = 0; s < strips; ++s) {
        const Image band = src.next(sh);
        const K k{band, offset.data(), false, offset_row.data()};
        std::fill(tot.begin(), tot.end(), 0.0);
        if (s + 1 < strips && !k.strip_totals(0, band.height(), tot.data()))
            for (int y = 0; y < band.height(); ++y) k.totals(k.row(y, scratch.data()), tot.data(), w, c);
        for (std::size_t i = 0; i < n; ++i) buf[i] = above[i], above[i] += tot[i];
        kernels::row_prefix_inplace(buf.data(), w, c);
        for (int y = 0; y < band.height(); ++y) {
            k.rows(k.row(y, scratch.data()), buf.data(), buf.data(), out ? row.data() : nullptr, w, c,
                   sums.max_abs.data(), abs.data());
            if (out) out->write(1, row.data());
        }
        for (std::size_t i = 0; i < lanes; ++i) sums.abs_sum[i % std::size_t(c)] += abs[i], abs[i] = 0.0;
    }
}

template <class W> void float_pass(BandSource& src, const std::vector<double>& offset, FloatSums& sums, RowWriter* out) {
    if (src.storage() == DataType::float32) float_strips<float, W>(src, offset, sums, out);
    else float_strips<double, W>(src, offset, sums, out);
}

// The mean offsets from the rows OffsetEstimate samples; nullopt at a non-finite value.
std::optional<std::vector<double>> scan_offsets(const std::string& input, const ReadOptions& ro, bool texture) {
    BandSource src(input, ro, texture);
    const ImageSpec& s = src.spec();
    OffsetEstimate est(s.width, s.height, s.channels);
    std::vector<double> row(std::size_t(s.width) * s.channels);
    while (src.next_row() < s.height) {
        const int y0 = src.next_row();
        const Image band = src.next(32);
        for (int y = 0; y < band.height(); ++y) {
            band.get_row(y, row.data());
            for (double v : row)
                if (!std::isfinite(v)) return std::nullopt;
            if (est.wants(y0 + y)) est.add(row.data());
        }
    }
    return est.offsets();
}

}  // namespace

std::optional<FloatSums> scan_float(const std::string& input, const ReadOptions& ro, bool texture) {
    auto offset = scan_offsets(input, ro, texture);
    if (!offset) return std::nullopt;
    FloatSums sums;
    sums.offset = std::move(*offset);
    BandSource src(input, ro, texture);
    float_pass<double>(src, sums.offset, sums, nullptr);  // max |T| and the sums are the word's too
    return sums;
}

void write_float_rows(BandSource& src, SatStorage storage, const std::vector<double>& offset, RowWriter& out) {
    FloatSums sums;
    if (storage == SatStorage::float32) float_pass<float>(src, offset, sums, &out);
    else float_pass<double>(src, offset, sums, &out);
}

}  // namespace parvo::detail
