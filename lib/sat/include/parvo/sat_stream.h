// parvo/sat_stream.h — a summed-area table file written row by row, without the table. (layer: sat)
//
//   if (auto plan = parvo::plan_streamed_sat("big.exr", ro, opt, "big.sat.exr"))  // the passes before any row
//       parvo::write_streamed_sat("big.exr", ro, *plan, "big.sat.exr", metadata);
//
// The file write_sat(build_sat(read_image(input, ro), opt)) writes, byte for byte, without the
// image or the table, in every storage and order, of the stored values or texture values:
// - exact storage (integer input; float input in fixed point): modular column sums run down the
//   image, each row's prefix sums added to them; orders 2 and 3 integrate again per row (one
//   more row of running sums per order: T_k(row y) = T_k(row y-1) + prefix_x T_{k-1}(row y)).
//   Float input is read once for max |v| (the fixed-point unit), then again to sum.
// - float32/float64 (mean offsets): build_sat's strips replayed a strip at a time (same kernels,
//   same order of additions). The mean offsets and the bounds (sum |v - offset|, max |T|, which
//   the file's header records) need the whole image, so the input is read three times: the
//   offsets' sample rows, the sums (nothing written; float32 that would overflow becomes
//   float64 as in memory), then the table.
// - texture values: each row decoded to linear light and premultiplied (texture_values).
// plan_streamed_sat returns nullopt, having read at most the header and two passes, where the
// in-memory path has its own answer: non-finite input (repair or its error), float sums that
// overflow their storage (its error), order > 1 in float storage or too narrow an exact word
// (its usage error).
#pragma once
#include <parvo/sat.h>
#include <parvo/stream.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace parvo {

struct StreamedSat {
    SatStorage storage = SatStorage::exact32;
    std::string note;          // as Sat::note()
    int order = 1;
    bool texture = false;      // texture values (SatOptions::texture_values)
    ColorSpace source = ColorSpace::raw;  // the input's, as Sat::source_colorspace
    int width = 0, height = 0, channels = 0;
    std::vector<std::string> channel_names;
    DataType input = DataType::uint8;  // the input's rows (texture values sum float32)
    double unit = 1, vmax = 0;
    bool wraps = false;        // as Sat::boxes_wrap()
    bool widened = false;      // as Sat::widened()
    std::vector<double> offset, abs_sum, max_abs;  // per channel: float storage's (else 0)
    int strips = 1;
    std::size_t working_bytes = 0;  // the reader's, two rows of words and the writer's
    std::size_t table_bytes = 0;    // what the table would take in memory (Sat::table_bytes)
    std::vector<double> entry_error;  // Sat::entry_error, per channel
    std::uint64_t max_exact_area = 0;  // Sat::max_exact_area
};

// `output` only sizes the writer's share of working_bytes (nothing is written).
std::optional<StreamedSat> plan_streamed_sat(const std::string& input, const ReadOptions& ro, const SatOptions& opt,
                                             const std::string& output);
void write_streamed_sat(const std::string& input, const ReadOptions& ro, const StreamedSat& plan,
                        const std::string& output, const std::map<std::string, std::string>& metadata);

}  // namespace parvo
