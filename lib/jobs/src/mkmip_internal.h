// What mkmip's sources share inside jobs (mkmip.cpp, mkmip_shape.cpp, mkmip_latlong.cpp).
#pragma once
#include <parvo/image.h>
#include <parvo/mkmip.h>
#include <parvo/repair.h>

#include <memory>
#include <optional>
#include <vector>

namespace parvo {

// maketx's border-sampled lat-long edges: pole rows one value each, first and last columns equal.
void latlong_border(Image& level);

// prepare_source for a source read in `bands` bands of 256 rows (mkmip_shape.cpp): band(i, ...)
// for each, concurrently for different i, then finish() joins them in order, stamps the spec as
// prepare_source stamps the image and returns the report's "source" object. The options must
// not reshape the source (detections, channels, names) nor repair it.
class SourceScan {
public:
    SourceScan(int channels, int bands);
    ~SourceScan();
    void band(int i, const Image& rows, bool fingerprint);
    Json finish(ImageSpec& spec, const MakeTextureOptions& o);
    // After the bands: what build_mip measures of its source (the values as stored): the largest
    // finite magnitude (filters_in_double) and the non-finite census, first in row-major order.
    double max_abs() const;
    NonFinite nonfinite() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

void stamp_placeholder_hints(ImageSpec& spec, const MakeTextureOptions& o);  // finish's keys, no values

// mkmip.cpp's pieces that the streamed path shares.
Json input_json(const std::string& input, const ImageSpec& spec);
PyramidOptions level_options(DataType source, const std::string& output, const MakeTextureOptions& o,
                              bool streamed = false);
Json settings_json(const PyramidOptions& po, const MakeTextureOptions& o);

// mkmip streamed (mkmip_stream.cpp): the job's result when the options and the memory cap choose
// the streamed path, nothing when the in-memory path is to run.
std::optional<JobResult> run_mkmip_streamed(const std::string& input, const std::string& output,
                                            const MakeTextureOptions& o);

}  // namespace parvo
