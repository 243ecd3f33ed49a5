// parvo/mknormal.h — the whole mknormal job: read heights as data, convert, write, measure. (layer: jobs)
//
//   parvo::MakeNormalOptions o;  o.normal.kernel = parvo::DerivKernel::sobel;  o.measure = true;
//   parvo::JobResult r = parvo::run_mknormal("height.png", "normal.png", o);
//   for (auto& w : r.warnings) ...print...;   r.report["seconds"]["convert"]
//
// Warnings: quantization (one height step tilts the normal past facet_warning_degrees).
// Report: also `streamed` and `working_set_bytes` (the chosen path's predicted memory).
//
// With `check_analytic` (normal output only) the report also has the kernel's accuracy on
// analytic fields with exact normals (check_analytic). The report always has the times and the conversion throughput (Mpixel/s). With `measure`, a
// normal-map output is also decoded back and compared with normals evaluated in double
// precision from the same heights, kernel and edges: the maximum and RMS angle (degrees) is
// what float arithmetic plus the encoding's quantization cost.
#pragma once
#include <parvo/io.h>
#include <parvo/job.h>
#include <parvo/ocio.h>
#include <parvo/normal.h>
#include <parvo/repair.h>
#include <parvo/streaming.h>

#include <string>
#include <vector>

namespace parvo {

struct MakeNormalOptions {
    ReadOptions read;  // colorspace is forced to raw: heights are never linearized
    NormalOptions normal;
    WriteOptions write;
    FixNan fix_nan = FixNan::none;  // none: non-finite heights are an error (height_to_normal)
    bool measure = false;
    bool check_analytic = false;  // also run the kernel on analytic fields (check_analytic below)
    // The height image's space in an OpenColorIO config: a colour space (a photo or painting used
    // as heights) is decoded into scene_linear first, what --channel weighs; data spaces as stored.
    ColorConversion color;
    std::string build_key;        // recorded in the output (parvo/build_key.h); "" records none
    // Streamed (parvo/stream.h): heights read band by band (RowReader) through a window of
    // rows, normals written as they complete into scanline OpenEXR, TIFF strips or PNG (RowWriter): the same file.
    // auto streams when the in-memory set (heights as read, as floats, the output) exceeds
    // read.max_memory; on always (fix_nan, color or another output format are then a UsageError).
    // A streamed report's error_vs_double says it was not measured (it needs the whole map).
    Streaming streaming = Streaming::auto_;
};

JobResult run_mknormal(const std::string& input, const std::string& output, const MakeNormalOptions& o);

// Angles (degrees) between the normals `encoded` holds and a double-precision evaluation from
// `height` with the options (kernel, edges, strength, convention): {"max_deg", "rms_deg"}.
Json normal_angle_error(const Image& encoded, const Image& height, const NormalOptions& o, Wrap wrap);

// Accuracy of a kernel on analytic heights with exact normals, on 40×40 (waves) or 48×48 (bump)
// float fields, interior texels only, strength 1: the maximum 3D angle between computed and exact
// normals, and the maximum error of the gradient direction (the normal's azimuth; texels with a
// slope under 0.1 resp. 0.02 are skipped there).
struct AnalyticError {
    double normal_deg = 0, direction_deg = 0;
};
// Plane waves A·sin(ω(x cos θ + y sin θ)), peak slope 0.5, θ = 0, 7.5, …, 90°.
AnalyticError analytic_wave_error(const NormalOptions& o, double omega);
// A Gaussian bump 2·exp(−r²/2σ²) centred between texels, peak slope ≈ 0.24 for σ = 5.
AnalyticError analytic_bump_error(const NormalOptions& o, double sigma = 5);
// Both at ω = 0.2, 0.4, 0.8, 1.2 rad/texel and σ = 5, as JSON.
Json check_analytic(const NormalOptions& o);

}  // namespace parvo
