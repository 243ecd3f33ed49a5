// parvo/sat_stream.h — a summed-area table file written row by row, without the table. (layer: sat)
//
//   if (auto plan = parvo::plan_streamed_sat("big.exr", ro, opt, "big.sat.exr"))  // float input: one pass
//       parvo::write_streamed_sat("big.exr", ro, *plan, "big.sat.exr", metadata);
//
// The file write_sat(build_sat(read_image(input, ro), opt)) writes, byte for byte, holding two
// rows of words: for tables whose entries are exact integers (modular sums do not depend on
// the order they are added in): integer input in exact storage, and float input in fixed point
// (automatic storage of half input when lossless, or exact storage asked for). Column sums
// run down the image; each row's prefix sums are added to them and written.
// plan_streamed_sat returns nullopt, having read at most the header and one pass, where the
// table needs the whole image: float storage (its mean offsets and error bounds), order > 1,
// texture values, or non-finite input (repair or the in-memory error). Float input is read once
// for max |v| (the fixed-point scale), then again to sum.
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
    int width = 0, height = 0, channels = 0;
    std::vector<std::string> channel_names;
    DataType input = DataType::uint8;
    double unit = 1, vmax = 0;
    bool wraps = false;        // as Sat::boxes_wrap()
    std::size_t working_bytes = 0;  // the reader's, two rows of words and the writer's
    std::size_t table_bytes = 0;    // what the table would take in memory (Sat::table_bytes)
    double entry_error = 0;         // Sat::entry_error, every channel
    std::uint64_t max_exact_area = 0;  // Sat::max_exact_area
};

// `output` only sizes the writer's share of working_bytes (nothing is written).
std::optional<StreamedSat> plan_streamed_sat(const std::string& input, const ReadOptions& ro, const SatOptions& opt,
                                             const std::string& output);
void write_streamed_sat(const std::string& input, const ReadOptions& ro, const StreamedSat& plan,
                        const std::string& output, const std::map<std::string, std::string>& metadata);

}  // namespace parvo
