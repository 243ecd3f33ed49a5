// parvo/levels.h — the sizes of a MIP chain, by OpenEXR's rounding rules (layer: core).
//
//   parvo::mip_sizes(5, 3, parvo::Rounding::down)   // {5,3} {2,1} {1,1}
//   parvo::level_size(5, 1, parvo::Rounding::up)    // 3
//
// down: floor(n / 2^k), up: ceil(n / 2^k), never below 1; the chain ends at 1×1. Files record
// the rule (OpenEXR's roundingMode, parvo:rounding) so a reader gets the writer's sizes.
#pragma once
#include <parvo/enums.h>

#include <utility>
#include <vector>

namespace parvo {

enum class Rounding { down, up };
template <> struct EnumNames<Rounding> {
    static constexpr std::string_view what = "rounding";
    static constexpr std::pair<Rounding, std::string_view> names[] = {{Rounding::down, "down"},
                                                                      {Rounding::up, "up"}};
};

// Level sizes from (w, h) to 1×1.
std::vector<std::pair<int, int>> mip_sizes(int w, int h, Rounding r);
int level_size(int n, int level, Rounding r);

}  // namespace parvo
