// parvo/mknormal.h — the whole mknormal job: read heights as data, convert, write, measure.
//
//   parvo::MakeNormalOptions o;  o.normal.kernel = parvo::DerivKernel::sobel;  o.measure = true;
//   parvo::MakeNormalResult r = parvo::make_normal("height.png", "normal.png", o);
//   for (auto& w : r.warnings) ...print...;   r.report["seconds"]["convert"]
//
// The report always has the times and the conversion throughput (Mpixel/s). With `measure`, a
// normal-map output is also decoded back and compared with normals evaluated in double
// precision from the same heights, kernel and edges: the maximum and RMS angle (degrees) is
// what float arithmetic plus the encoding's quantization cost.
#pragma once
#include <parvo/io.h>
#include <parvo/normal.h>
#include <parvo/report.h>

#include <string>
#include <vector>

namespace parvo {

struct MakeNormalOptions {
    ReadOptions read;  // colorspace is forced to raw: heights are never linearized
    NormalOptions normal;
    WriteOptions write;
    bool measure = false;
};

struct MakeNormalResult {
    Json report;
    std::vector<std::string> warnings;
};

MakeNormalResult make_normal(const std::string& input, const std::string& output, const MakeNormalOptions& o);

// Angles (degrees) between the normals `encoded` holds and a double-precision evaluation from
// `height` with the options (kernel, edges, strength, convention): {"max_deg", "rms_deg"}.
Json normal_angle_error(const Image& encoded, const Image& height, const NormalOptions& o, Wrap wrap);

}  // namespace parvo
