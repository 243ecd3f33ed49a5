// parvo/pyramid_stream.h — MIP levels built from level 0 streamed in bands of rows, each level's
// rows handed on as they complete, so no level is held whole (layer: pyramid).
//
//   parvo::stream_mip(w, h, nc, opt,
//       [&](int y0, int n, float* rows) { ...level-0 rows y0 .. y0+n-1, linear premultiplied... },
//       [&](int level, int y0, int n, const float* rows) { ...encode, tile, write... });
//
// The rows are what build_mip filters: float, linear, premultiplied, width × nc values each (the
// caller decodes sRGB and associates alpha, as load_linear_row). The sink gets every row of levels
// max(1, finest) .. coarsest in those same float values, bit-identical to build_mip's levels
// before store_encoded_row (encode them with it to get build_mip's images): the box cascade
// filters level k+1 from level k's rows through a window of rows, the direct filters every level
// from level 0's rows, each level keeping only the horizontally filtered rows that its vertical
// taps still need (a few rows per level; mip_stream_bytes predicts them).
//
// Order: a level's rows come in increasing runs; under periodic wrap along t the first rows
// of a level read its last ones, so they (and, in a cascade, the first rows of every coarser
// level) arrive after the last. Sink calls are serial, from the calling thread.
//
// Wide values: build_mip filters in double when level 0's largest finite magnitude as stored is
// above 1e30 (filters_in_double, pyramid.h), so sums of ±1e38 do not overflow, and clamps the
// levels to ±FLT_MAX. stream_mip cannot know that before the last band, so the caller measures
// it (mkmip's first pass does; 0 will do for integer data) and passes it as max_abs: then every
// level keeps double rows (twice the bytes: mip_stream_bytes with the same max_abs) and gives
// build_mip's bits.
//
// Pitfalls: options that need the whole image (mip_stream_blocker) are refused; non-finite
// values throw an Error at the band that holds them (a caller that measured level 0 refuses
// them first, with nonfinite_refusal's words), so a caller keeps its output atomic; max_abs is
// of the stored values (before sRGB decoding), as build_mip measures it; a value beyond 1e30
// with max_abs at most 1e30 is the caller's mistake (a source that changed between passes) and
// throws too.
#pragma once
#include <parvo/pyramid.h>

#include <cstddef>
#include <functional>
#include <string>

namespace parvo {

using MipRowSource = std::function<void(int y0, int n, float* rows)>;
using MipRowSink = std::function<void(int level, int y0, int n, const float* rows)>;

// What in the options needs the whole image ("" when stream_mip builds them): a repair of
// non-finite values, highlight compression, sharpening, alpha coverage, lat-long rows.
std::string mip_stream_blocker(const PyramidOptions& opt);

// Builds levels 1 .. of a w×h image of nc channels; level 0 is read in bands of `band` rows.
void stream_mip(int w, int h, int nc, const PyramidOptions& opt, const MipRowSource& source, const MipRowSink& sink,
                int band = 32, double max_abs = 0);

// The bytes stream_mip holds at most (kept filtered rows of every level, the bands in flight).
std::size_t mip_stream_bytes(int w, int h, int nc, const PyramidOptions& opt, int band = 32, double max_abs = 0);

}  // namespace parvo
