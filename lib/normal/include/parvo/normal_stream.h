// parvo/normal_stream.h — height_to_normal a band of rows at a time, for streamed images. (layer: normal)
//
//   const parvo::NormalPlan plan = parvo::plan_normals(reader.spec(), reader.storage(), o);
//   parvo::Image band(band_spec, plan.type);   // the plan's spec, band rows high
//   parvo::height_to_normal_rows([&](int yy) { return window_row(yy); }, w, h, y0, y1, o, plan.wrap, band);
//
// Pitfalls: non-finite heights are the caller's to check (count_nonfinite_heights on each band,
// NonfiniteHeights::check at the end, before the output is kept); the kernel reads `radius` rows past the
// band on each side, so a caller keeps a window of 2·radius + band rows (and, for periodic
// vertical wrap, the first and last `radius` rows of the image).
#pragma once
#include <parvo/normal.h>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace parvo {

// Streaming (mknormal --streaming): what height_to_normal makes of a height image, without its
// pixels (the checks, output spec and type, edges, strength, warnings; `radius` the kernel's
// reach in rows), then output rows [y0, y1) from height rows given one at a time: `rows(yy)` is
// the height plane's row yy (w floats) for every yy the kernel reaches after wrapping (within
// radius of [y0, y1); periodic t wrap reaches the far edge's rows). `out` holds rows y0.. y1-1
// (the plan's channels and type). Bit for bit the rows of height_to_normal.
struct NormalPlan {
    ImageSpec spec;
    DataType type = DataType::float32;
    Wrap wrap;
    double strength = 1;
    std::vector<std::string> warnings;
    int radius = 1;
};
NormalPlan plan_normals(const ImageSpec& height, DataType storage, const NormalOptions& o);
void height_to_normal_rows(const std::function<const float*(int)>& rows, int w, int hgt, int y0, int y1,
                           const NormalOptions& o, Wrap wrap, Image& out);

// Non-finite heights band by band: count them in rows y0.. of a plane, add later bands, and
// check() throws check_finite_heights's error for the whole image.
struct NonfiniteHeights {
    std::size_t count = 0;
    int x = 0, y = 0;  // the first
    void add(const NonfiniteHeights& later);
    void check() const;
};
NonfiniteHeights count_nonfinite_heights(const float* h, int w, int rows, int y0);

}  // namespace parvo
