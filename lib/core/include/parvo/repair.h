// parvo/repair.h — finding and repairing non-finite texels (layer: core).
//
//   parvo::NonFinite nf = parvo::find_nonfinite(img);          // count, first in row-major order
//   std::size_t n;  parvo::Image ok = parvo::repair_nonfinite(img, parvo::FixNan::box3, n);
//
// A NaN or infinity spreads through every filter tap and summed-area entry that reads it, so
// the kernels refuse such input unless told how to repair it:
//   black  the texel becomes 0
//   box3   the mean of its finite 3×3 neighbours (inside the image), accumulated in double;
//          0 when none is finite
// The repaired image keeps the input's storage type (a repaired half texel is rounded to half).
// Pitfall: find_nonfinite reads rows in double, so doubles above float's range stay finite.
#pragma once
#include <parvo/image.h>

#include <cstddef>
#include <string>

namespace parvo {

enum class FixNan { none, black, box3 };
template <> struct EnumNames<FixNan> {
    static constexpr std::string_view what = "fixnan mode";
    static constexpr std::pair<FixNan, std::string_view> names[] = {
        {FixNan::none, "none"}, {FixNan::black, "black"}, {FixNan::box3, "box3"}};
};

// Non-finite pixel census: count and the first one in row-major order.
struct NonFinite {
    std::size_t count = 0;
    int x = -1, y = -1, c = -1;
};
NonFinite find_nonfinite(const Image& img);

// "N non-finite value(s) (first at x=X, y=Y, channel C)", C the channel's name.
std::string describe(const NonFinite& nf, const Image& img);
std::string describe(const NonFinite& nf, const ImageSpec& spec);  // of an image not held (streamed)

// Non-finite values replaced as `mode` says (none: unchanged); `count` gets how many.
Image repair_nonfinite(const Image& img, FixNan mode, std::size_t& count);

}  // namespace parvo
