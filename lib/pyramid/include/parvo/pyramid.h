// parvo/pyramid.h — MIP and RIP pyramids (Williams 1983), built in linear light. (layer: pyramid)
//
//   parvo::PyramidOptions o;  o.filter = parvo::Filter::lanczos3;
//   parvo::Pyramid p = parvo::build_mip(img, o);    // p.levels[0] is the input (or o.finest)
//   parvo::RipMap r = parvo::build_rip(img, o);     // r.at(lx, ly): width/2^lx × height/2^ly
//
// Levels are stored like the source: same storage type, channels, colour space and alpha
// association, so level 0 is bit-identical to the input. Filtering itself runs in float on
// linear, premultiplied values (sRGB decoded, alpha associated) and is encoded back per level.
// Cascade filters level k+1 from the float level k; direct filters every level from level 0
// (slower, no drift); auto (default) cascades the box filter only. Level sizes follow OpenEXR's ROUND_DOWN/ROUND_UP rules.
//
// Pitfalls: non-finite input is refused unless fix_nan says how to repair it; negative lobes
// (lanczos3, kaiser, mitchell) are clamped to the input's local range unless allow_negative.
#pragma once
#include <parvo/error.h>
#include <parvo/filter.h>
#include <parvo/image.h>
#include <parvo/levels.h>
#include <parvo/repair.h>

#include <functional>
#include <optional>
#include <utility>
#include <vector>

namespace parvo {

// How levels are made: each from the previous float level (cascade: fast, but a cascade of
// 2:1 steps of a windowed-sinc kernel drifts from the kernel at the level's scale) or each
// from level 0 (direct). auto cascades only the box filter, which cascades exactly on even sizes.
enum class Construction { auto_, cascade, direct };
template <> struct EnumNames<Construction> {
    static constexpr std::string_view what = "construction";
    static constexpr std::pair<Construction, std::string_view> names[] = {
        {Construction::auto_, "auto"}, {Construction::cascade, "cascade"}, {Construction::direct, "direct"}};
};

struct PyramidOptions {
    Filter filter = Filter::box;
    Rounding rounding = Rounding::down;
    Wrap wrap;
    Construction construction = Construction::auto_;
    bool allow_negative = false;    // keep negative-lobe overshoot (no clamping)
    FixNan fix_nan = FixNan::none;  // none: non-finite input is an error
    std::optional<float> coverage_alpha;  // keep alpha-test coverage at this threshold per level
    // Filter range_compress'ed values (color.h) and range_expand each level, clamped at 0
    // (maketx --hicomp): a cascade compresses and expands at every step, direct once per level.
    bool highlight_compress = false;
    // Unsharp mask of each level after it is filtered, at its own texel scale (sharpen_level):
    // 0 leaves every level as it was; the mask never feeds the next level (cascades drift only).
    float sharpen = 0;
    // A lat-long map's rows: filtered weighted by the solid angle of their band (latlong_row_weights)
    // and each level divided by its own rows' weights, so a texel is the solid-angle mean of what it
    // covers (exact under box cascades, whose weights halve exactly).
    bool solid_angle_rows = false;
    int finest = 0, coarsest = -1;  // keep levels [finest, coarsest]; -1 = to 1×1
    std::optional<DataType> storage;  // level storage type; default: the source's
    bool keep_level0 = false;  // level 0 stays the source as stored (for a writer that converts per tile)
    std::function<void(double)> progress;  // fraction done, may be empty
};

bool cascades(const PyramidOptions& o);  // the construction auto resolves to

// Level sizes: mip_sizes and level_size (parvo/levels.h).

struct Pyramid {
    std::vector<Image> levels;  // levels[0] is level `first_level` of the full chain
    int first_level = 0;        // index of levels[0] in the full chain (PyramidOptions::finest)
    // Level 0 of the full chain (0: unknown, then first_level is 0 and levels[0] is it). Kept so
    // that lookups measure λ against it: dropping finest levels then changes no lookup.
    int full_width = 0, full_height = 0;
    Filter filter = Filter::box;
    Rounding rounding = Rounding::down;
    Wrap wrap;
    std::vector<double> seconds;  // build time per entry of `levels` (0 for the source)
    double sharpen_seconds = 0;   // of those, spent in sharpen_level
};

struct RipMap {
    int nx = 0, ny = 0;         // level counts along x and y
    std::vector<Image> levels;  // row-major: levels[ly * nx + lx]
    std::vector<double> seconds;  // filtering time of each level (0 for level (0, 0))
    double sharpen_seconds = 0;   // of those, spent in sharpen_level
    Rounding rounding = Rounding::down;
    Wrap wrap;
    Image& at(int lx, int ly) { return levels[std::size_t(ly) * nx + lx]; }
    const Image& at(int lx, int ly) const { return levels[std::size_t(ly) * nx + lx]; }
};

Pyramid build_mip(Image src, const PyramidOptions& opt = {});  // move the source in to avoid a copy
RipMap build_rip(Image src, const PyramidOptions& opt = {});

// Resamples a whole image to w×h with the options' filter/wrap in linear light (what one
// pyramid step does); `ref` variants accumulate in double from the source, for error reports.
Image resample(const Image& src, int w, int h, const PyramidOptions& opt);
std::vector<double> resample_reference(const Image& src, int w, int h, const PyramidOptions& opt);

// Whether build_mip filters in double: level 0's largest finite magnitude as stored (max_abs)
// above 1e30, where float sums could overflow; the levels are then clamped to ±FLT_MAX.
inline constexpr double kFloatFilterMaxAbs = 1e30;
constexpr bool filters_in_double(double max_abs) { return max_abs > kFloatFilterMaxAbs; }
// The Error build_mip throws for non-finite level 0 without a repair mode (spec: the channel names).
Error nonfinite_refusal(const NonFinite& nf, const ImageSpec& spec);

// Lat-long rows of a level of height h: the mean of sin(pi t) over each row's band [j/h, (j+1)/h].
std::vector<double> latlong_row_weights(int h);

// The unsharp mask of opt.sharpen = a on one filtered level (w×h texels of spec.channels, row-major,
// interleaved, linear premultiplied): v + a·(v − G∗v), G the 3×3 Gaussian [k, 1−2k, k]² with
// k = e^(−8/9)/(1 + 2e^(−8/9)) ≈ 0.2256 (OIIO's "gaussian" of width 3, maketx's mask), its edges
// by opt.wrap (black reads as clamp: the mask sharpens the texels, not the edge against black).
// A step from 0 to 1 gets −a·k and 1 + a·k beside it; constant images and 1×1 levels are unchanged.
// With highlight_compress the mask works on the compressed values, expanded and clamped at 0 after.
// Results stay within ±FLT_MAX; negative values (overshoot below 0) stay, as in maketx.
void sharpen_level(float* px, int w, int h, const ImageSpec& spec, const PyramidOptions& opt);
void sharpen_level(double* px, int w, int h, const ImageSpec& spec, const PyramidOptions& opt);

}  // namespace parvo
