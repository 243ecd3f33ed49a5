// Shared by the streamed table's sources (sat_stream.cpp, sat_stream_float.cpp).
#pragma once
#include "sat_internal.h"

#include <parvo/stream.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace parvo::detail {

// Bands of the rows a table sums, as Images: the stored values, or texture values (float32,
// linear light, texture_row) for SatOptions::texture_values.
class BandSource {
public:
    BandSource(const std::string& input, const ReadOptions& ro, bool texture);
    const ImageSpec& spec() const { return spec_; }  // of the values summed
    DataType storage() const { return texture_ ? DataType::float32 : in_->storage(); }
    int next_row() const { return in_->next_row(); }
    Image next(int rows);  // the next min(rows, rows left) rows
    const RowReader& reader() const { return *in_; }

private:
    std::unique_ptr<RowReader> in_;
    bool texture_;
    ImageSpec spec_;
};

// Float storage's statistics before any row is written: the mean offsets (OffsetEstimate),
// then sum |v - offset| and max |T| by the strips build_sat runs (same kernels, same order).
struct FloatSums {
    std::vector<double> offset, abs_sum, max_abs;
    int strips = 1;
};
// Two passes; nullopt when a value is not finite (the in-memory path repairs or refuses it).
std::optional<FloatSums> scan_float(const std::string& input, const ReadOptions& ro, bool texture);
// The table rows of `storage` (float32 or float64) into `out`, a third pass.
void write_float_rows(BandSource& src, SatStorage storage, const std::vector<double>& offset, RowWriter& out);
// The strip height of the float build for these values: build_sat's (Strips::strip_height).
int float_strip_height(int w, int h, int c, DataType summed);

}  // namespace parvo::detail
