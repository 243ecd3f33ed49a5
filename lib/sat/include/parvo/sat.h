// parvo/sat.h — summed-area tables (Crow 1984) that stay exact, and filtering with them. (layer: sat)
//
//   parvo::Sat t = parvo::build_sat(img);                  // storage picked by input type
//   double avg[4];
//   t.box_average(10.25, 3.5, 30.75, 9.0, {}, avg);         // texel coords, fractional corners
//   t.quad_average({{{0,0},{9,2},{11,8},{1,5}}}, {}, avg);   // any four-sided footprint
//   parvo::Sat t2 = parvo::build_sat(img, {.order = 2});   // tent and box from one table
//   t2.bspline_average(2, {cx, cy}, {hx, hy}, {}, avg);      // tent of half-width h
//
// A box sum is T(x1,y1) - T(x0,y1) - T(x1,y0) + T(x0,y0): a difference of large, nearly equal
// entries, so the storage decides the precision (the bounds are in value units, per channel):
//   exact32/64/128  integer codes, modular arithmetic: every box sum is exact while it fits the
//                   word (exact32: area * max code < 2^32, see max_exact_area()). Float input in
//                   these modes is fixed point: codes = round(v / unit()), error <= unit()/2
//                   per texel, and none for half input once unit() <= 2^-24 (auto does that).
//   float64         doubles of v - offset(c): |box sum error| <= entry_error(c) * 4, with
//                   entry_error = (W+2H+strips+4) * 2^-53 * sum|v - offset| (a rigorous bound).
//   float32         the same accumulated in double, stored as float: adds 2^-24 |T| per corner;
//                   mean-offset values keep |T| small (cv::integral's plain float32 table is off
//                   by up to 0.5 per texel on a 4096² image).
// Every query can return its own error bound in `err` (per channel, value units).
//
// Queries (texel coordinates: texel (i,j) covers [i,i+1)x[j,j+1), values as Image::get_row):
// - box_average: exact integral of the box-reconstructed texture over [x0,x1)x[y0,y1), divided
//   by the area; a zero-width side samples the texel it lies in. Wrap modes: all four.
// - quad_average: exact integral over a simple quadrilateral (convex or not) by Green's theorem,
//   cost O(perimeter in texels): each edge is integrated through the texel rows (steep edges)
//   or columns (shallow) it crosses. Zero-area quads fall back to their bounding box.
// - bspline_average (Heckbert 1986, repeated integration): order m <= order() B-spline of the
//   box-reconstructed texture, m=2 tent (support 2h), m=3 quadratic (support 3h), centred at c,
//   h = width of each of the m convolved boxes (for the variance of an s-wide box use
//   h = s/sqrt(m)). Exact at any real centre and width: table entries are the B-spline
//   coefficients of the m-fold integral, differences are taken in modular integers after
//   subtracting the local Newton polynomial, so only small local numbers meet floating point
//   (relative error ~1e-15 for h >= 1). Widths are clamped to [1/64, max(W,H)]; wrap modes
//   black, clamp, periodic.
//
// Pitfalls: tables sum the stored values — decode sRGB and premultiply first (parvo/color.h)
// if you need linear light, or set texture_values: then the table sums what Texture's sat
// lookups read (colour decoded to linear light by the image's colour space, alpha
// premultiplied, |v| <= 1e38), the file records it, and Texture::use_sat accepts the table. A NaN poisons every entry below and right of it, so non-finite
// input is an error unless fix_nan repairs it. Order 2/3 tables need exact storage (integer
// input, or float input in fixed point), 8-16 bytes per entry and channel. The builder uses
// AVX2 and AVX-512 where the CPU has them (checked at run time), with the same bits as without
// (PARVO_NO_AVX512=1 stops at AVX2, PARVO_NO_SIMD=1 forces scalar).
#pragma once
#include <parvo/filter.h>
#include <parvo/image.h>
#include <parvo/repair.h>

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace parvo {

enum class SatStorage { automatic, exact32, exact64, exact128, float32, float64 };
template <> struct EnumNames<SatStorage> {
    static constexpr std::string_view what = "storage mode";
    static constexpr std::pair<SatStorage, std::string_view> names[] = {
        {SatStorage::automatic, "auto"},     {SatStorage::exact32, "exact32"},
        {SatStorage::exact64, "exact64"},    {SatStorage::exact128, "exact128"},
        {SatStorage::float32, "float32"},    {SatStorage::float64, "float64"}};
};

struct SatOptions {
    SatStorage storage = SatStorage::automatic;  // auto: integers exact32 if every box fits,
                                                 // else exact64; half exact64 fixed point when
                                                 // lossless (else float64); float float32
                                                 // (float64 if it would overflow); double
                                                 // float64; order >= 2 exact64/exact128
    int order = 1;                  // 1 box (Crow), 2 tent, 3 quadratic B-spline
    FixNan fix_nan = FixNan::none;  // none: non-finite input is an Error naming count and place
    std::size_t max_memory = 0;     // bytes the table may take; 0 = no cap
    bool texture_values = false;    // sum texture values (see Pitfalls), stored as float32
    std::function<void(double)> progress;  // fraction done, called from one thread at a time
};

struct Vec2 {
    double x = 0, y = 0;
};

namespace detail { struct SatData; struct SatAccess; }

class Sat {
public:
    Sat() = default;
    bool empty() const { return !d_; }
    int width() const;  // of the image; the table has a zero border: (W+1) x (H+1) entries
    int height() const;
    int channels() const;
    int order() const;
    SatStorage storage() const;
    DataType input_type() const;
    const std::vector<std::string>& channel_names() const;
    double offset(int c) const;     // subtracted before summing (float storage), else 0
    double unit() const;            // value of one integer code (1/255 for uint8), 1 for float
    double entry_error(int c) const;  // bound on any table entry's error, value units
    std::uint64_t max_exact_area() const;  // texels a box may cover and stay exact (0: float)
    std::size_t repaired() const;   // non-finite texels fix_nan replaced
    const std::string& note() const;  // why this storage was chosen
    bool boxes_wrap() const;        // exact storage narrower than the largest box needs (see note)
    bool widened() const;           // automatic storage went from float32 to float64 (overflow)
    bool texture_values() const;    // sums texture values (SatOptions::texture_values)
    ColorSpace source_colorspace() const;  // the input's colour space as it was read
    std::size_t table_bytes() const;
    std::size_t nonfinite_entries() const;  // NaN/Inf entries: 0 for every table build_sat makes

    // Sum over integer box [x0,x1)x[y0,y1) (any order of corners, wrap applied), value units.
    void box_sum(long x0, long y0, long x1, long y1, Wrap wrap, double* out, double* err = nullptr) const;
    // The same in integer codes, exactly (exact storage only; throws Error otherwise).
    void box_sum_codes(long x0, long y0, long x1, long y1, Wrap wrap, __int128* out) const;
    void box_average(double x0, double y0, double x1, double y1, Wrap wrap, double* out,
                     double* err = nullptr) const;
    void quad_average(const std::array<Vec2, 4>& q, Wrap wrap, double* out, double* err = nullptr) const;
    void bspline_average(int m, Vec2 centre, Vec2 width, Wrap wrap, double* out, double* err = nullptr) const;

    // Raw table entry T_order(x, y) for 0 <= x <= W, 0 <= y <= H (tests, I/O), as stored words.
    const void* entry(int x, int y) const;
    std::size_t word_bytes() const;

private:
    friend struct detail::SatAccess;  // the builders and the file reader (sat_internal.h)
    explicit Sat(std::shared_ptr<detail::SatData> d) : d_(std::move(d)) {}
    std::shared_ptr<detail::SatData> d_;
};

Sat build_sat(const Image& img, const SatOptions& opt = {});
// What build_sat sums when fix_nan repairs: repair_nonfinite (parvo/repair.h).
// The same, reusing `recycle`'s memory when it holds the only handle to a table of that size
// (rebuilding every frame without fresh pages).
Sat build_sat(const Image& img, const SatOptions& opt, Sat&& recycle);

// The storage `automatic` resolves to for this input and order (what build_sat would pick
// before any float32 overflow check), and the bits an order-n exact table needs.
// What a texture-values table sums (SatOptions::texture_values): float32, colour decoded to
// linear light by the image's colour space, alpha premultiplied, finite values clamped to 1e38.
Image texture_values(const Image& src);

SatStorage default_storage(const ImageSpec& spec, DataType input, int order);
int exact_bits_needed(int width, int height, double max_code, int order, bool is_signed);

// File layout (OpenEXR; PXR24 for UINT words, zip for float32): W x H pixels, NO zero border:
// pixel (x,y) holds T(x+1, y+1), the sum over i <= x, j <= y. float32 tables are FLOAT
// channels with the image's channel names; exact32 UINT channels with those names;
// exact64/float64 (IEEE bits) two UINT words and exact128 four, named "w0.R", "w1.R", ...
// (w0 least significant). The string attribute "parvo:sat" holds JSON: storage, order, size,
// channels, input type, unit, offsets, bounds.
void write_sat(const std::string& path, const Sat& sat, const std::map<std::string, std::string>& metadata = {});
Sat read_sat(const std::string& path, std::size_t max_memory = 0);

}  // namespace parvo
