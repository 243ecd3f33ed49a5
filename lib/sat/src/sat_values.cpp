// Texture values for summed-area tables: what Texture's sat lookups sum (texture.cpp's to_level),
// so a table mksat --texture writes serves texrender exactly like the one it would build.
#include "sat_internal.h"

#include <parvo/color.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace parvo {

void detail::texture_row(const Image& src, int y, float* row) {
    src.get_row(y, row);
    decode_row(src.spec(), row, src.width(), true);
    // The lookups clamp finite texels to 1e38 (differences stay finite); NaN and Inf stay
    // for the table's own non-finite policy.
    for (std::size_t i = 0, n = std::size_t(src.width()) * src.channels(); i < n; ++i)
        if (std::isfinite(row[i])) row[i] = std::clamp(row[i], -1e38f, 1e38f);
}

Image texture_values(const Image& src) {
    ImageSpec spec = src.spec();
    Image out(spec, DataType::float32, Uninitialized{});
    out.spec().colorspace = ColorSpace::linear;
    tbb::parallel_for(0, src.height(), [&](int y) { detail::texture_row(src, y, out.row<float>(y)); });
    return out;
}

}  // namespace parvo
