// mknormal's streamed path (mknormal_stream.cpp), for mknormal.cpp only: not a public header.
#pragma once
#include <parvo/mknormal.h>
#include <parvo/normal_stream.h>
#include <parvo/stream.h>

#include <cstddef>
#include <string>

namespace parvo::detail {

// What the streamed path holds: the reader's band, the window of height rows, a band of
// heights and of output, and the writer's `writer` bytes.
std::size_t streamed_normal_bytes(const RowReader& in, const NormalPlan& plan, std::size_t writer);

// Every row of `in` through height_to_normal_rows into `out`, then out.close(); non-finite
// heights are counted to the end and refused as height_to_normal refuses them (nothing kept).
void write_normals_streamed(const std::string& input, const MakeNormalOptions& o, RowReader& in,
                            const NormalPlan& plan, RowWriter& out);

}  // namespace parvo::detail
