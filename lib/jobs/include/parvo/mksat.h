// parvo/mksat.h — the mksat job: read an image, build its summed-area table, write it, report. (layer: jobs)
//
//   parvo::MakeSatOptions o;  o.sat.order = 2;  o.measure = true;
//   parvo::JobResult r = parvo::run_mksat("in.png", "in.sat.exr", o);
//
// Warnings: overflow (automatic float32 widened to float64), wrap (exact storage whose largest
// boxes wrap; the note says from what area), nonfinite (texels repaired). The report holds the storage chosen (and why), sizes, times (read/build/write), throughput,
// peak memory, `streamed` and `working_set_bytes`, the stated bounds and, with `measure`, the error measured against brute-force
// sums (parvo/sat_check.h). With sat.texture_values, set read.colorspace to the texture's (the
// default, raw, sums data as stored), or `color` to an OpenColorIO config's spaces (texture
// values only: the values mkmip stores with the same conversion, linear). Pitfalls: the output must be OpenEXR; it may not be the input.
#pragma once
#include <parvo/io.h>
#include <parvo/job.h>
#include <parvo/ocio.h>
#include <parvo/sat.h>
#include <parvo/sat_check.h>
#include <parvo/streaming.h>

#include <string>

namespace parvo {

struct MakeSatOptions {
    SatOptions sat;
    ReadOptions read = [] { ReadOptions r; r.colorspace = ColorSpace::raw; return r; }();
    bool measure = false;  // brute-force error report (costs about one pass per sampled box)
    SatCheckOptions check;
    ColorConversion color;  // with sat.texture_values: the input's space (and the texture's)
    std::string build_key;  // recorded in the output (parvo/build_key.h); "" records none
    // Streamed (parvo/sat_stream.h): exact order-1 tables of the stored values written row by
    // row, the same file. auto streams when the image and its table would exceed read.max_memory
    // and the table is one of those; on always (others are a UsageError). A streamed report's
    // `error` says it was not measured (the check needs the whole table).
    Streaming streaming = Streaming::auto_;
};

JobResult run_mksat(const std::string& input, const std::string& output, const MakeSatOptions& opt);

}  // namespace parvo
