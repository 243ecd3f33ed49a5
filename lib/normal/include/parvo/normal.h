// parvo/normal.h — height map → tangent-space normal map, and normal-map MIP pyramids. (layer: normal)
//
//   parvo::NormalOptions o;  o.height_range = 0.02;  o.tile_size = 1.0;   // 2 cm relief, 1 m tile
//   parvo::NormalResult r = parvo::height_to_normal(height, o);          // r.image, r.warnings
//   parvo::Pyramid p = parvo::build_normal_mip(r.image, {});             // renormalized levels
//
// Slopes: every kernel is a separable pair (derivative taps d along the axis, smoothing taps s
// across it) scaled so a ramp h = x gives exactly 1 (Σ k·d_k = 1, Σ s_k = 1), so one strength
// means the same for all kernels. World slope = strength · (per-texel slope of the 0..1 height),
//   strength = scale · height_range / texel_size,   texel_size = tile_size / width if given.
// Frame: u to the right (+x, columns); v up in `gl` (towards row 0, glTF/OpenGL) or down in
// `dx`. n = normalize(−∂h/∂u, −∂h/∂v, 1). A bump's right flank has n.x > 0, its upper flank
// (rows nearer y = 0) n.y > 0 in gl and < 0 in dx.
// Encodings: unsigned c = (n+1)/2 rounded to nearest (flat = 128,128,255 in 8 bits); signed
// c = n (half); xy = unsigned X,Y only (reader: z = sqrt(1 − x² − y²)); float = n in float32.
// Outputs: normal, derivative (∂h/∂u, ∂h/∂v, world slopes in the chosen frame), bumpslopes
// (maketx --bumpslopes layout: b0_h = h, b1_dhds, b2_dhdt, b3_dhds2 = (∂h/∂s)², b4_dhdt2 =
// (∂h/∂t)², b5_dh2dsdt = ∂h/∂s·∂h/∂t; s right, t down the rows, per texel times strength —
// with strength 1 the same units as maketx without --uvslopes_scale; b3..b5 are the first and
// second moments of the slopes, not second derivatives, so they MIP-map into slope variance).
//
// Pitfalls: heights are read as data (ColorSpace::raw); an sRGB-tagged PNG is not linearized.
// 8/16-bit heights step by 1/255 or 1/65535: a strong strength turns each step into a facet
// (see quantization_tilt_degrees). Edges default to the image's `wrapmodes` metadata, else clamp.
#pragma once
#include <parvo/filter.h>
#include <parvo/image.h>
#include <parvo/pyramid.h>

#include <optional>
#include <string>
#include <vector>

namespace parvo {

enum class DerivKernel { central, sobel, prewitt, scharr, gaussian };
template <> struct EnumNames<DerivKernel> {
    static constexpr std::string_view what = "kernel";
    static constexpr std::pair<DerivKernel, std::string_view> names[] = {
        {DerivKernel::central, "central"}, {DerivKernel::sobel, "sobel"},  {DerivKernel::prewitt, "prewitt"},
        {DerivKernel::scharr, "scharr"},   {DerivKernel::gaussian, "gaussian"}};
};

enum class NormalConvention { gl, dx };
template <> struct EnumNames<NormalConvention> {
    static constexpr std::string_view what = "convention";
    static constexpr std::pair<NormalConvention, std::string_view> names[] = {{NormalConvention::gl, "gl"},
                                                                              {NormalConvention::dx, "dx"}};
};

enum class NormalEncoding { unorm, snorm, xy, float32 };
template <> struct EnumNames<NormalEncoding> {
    static constexpr std::string_view what = "encoding";
    static constexpr std::pair<NormalEncoding, std::string_view> names[] = {
        {NormalEncoding::unorm, "unsigned"}, {NormalEncoding::snorm, "signed"},
        {NormalEncoding::xy, "xy"},          {NormalEncoding::float32, "float"}};
};

enum class HeightChannel { luma, r, g, b, a };
template <> struct EnumNames<HeightChannel> {
    static constexpr std::string_view what = "height channel";
    static constexpr std::pair<HeightChannel, std::string_view> names[] = {
        {HeightChannel::luma, "luma"}, {HeightChannel::r, "r"}, {HeightChannel::g, "g"},
        {HeightChannel::b, "b"},       {HeightChannel::a, "a"}};
};

enum class NormalOutput { normal, derivative, bumpslopes };
template <> struct EnumNames<NormalOutput> {
    static constexpr std::string_view what = "output kind";
    static constexpr std::pair<NormalOutput, std::string_view> names[] = {
        {NormalOutput::normal, "normal"}, {NormalOutput::derivative, "derivative"},
        {NormalOutput::bumpslopes, "bumpslopes"}};
};

struct NormalOptions {
    DerivKernel kernel = DerivKernel::scharr;
    double sigma = 1.0;         // gaussian kernel only, in texels (taps to ±ceil(3σ))
    double height_range = 1.0;  // world height spanned by height values 0..1
    double texel_size = 0;      // world size of one texel; 0 = from tile_size, else 1
    double tile_size = 0;       // world width of the whole texture; 0 = unused
    double scale = 1.0;         // plain multiplier on top
    std::optional<Wrap> wrap;   // default: the image's `wrapmodes`, else clamp
    NormalConvention convention = NormalConvention::gl;
    NormalEncoding encoding = NormalEncoding::unorm;
    HeightChannel channel = HeightChannel::luma;  // luma = Rec. 709 weights on raw values
    NormalOutput output = NormalOutput::normal;
    std::optional<DataType> type;  // default: unsigned/xy 8-bit from 8-bit input, else 16-bit
    double facet_warning_degrees = 1.0;  // warn when one quantization step tilts more than this
};

// The separable kernel: derivative taps d[0..2r] and smoothing taps s[0..2r], centre at r.
struct DerivativeTaps {
    int radius = 1;
    std::vector<double> d, s;
};
DerivativeTaps derivative_taps(DerivKernel k, double sigma = 1.0);

double strength(const NormalOptions& o, int width);  // scale · height_range / texel_size

// The tilt (degrees) a single quantization step q of the height produces: atan(strength · q ·
// Σ_{k≥1} d_k), the kernel's peak response to a one-step edge. 0 for float heights.
double quantization_tilt_degrees(const NormalOptions& o, int width, DataType height_type);

// The height plane (w·h floats, row-major) from the chosen channel, raw values.
std::vector<float> height_plane(const Image& img, HeightChannel c);
// Throws an Error with the count and first position of non-finite heights (the --fixnan hint).
void check_finite_heights(const float* h, int w, int hgt);

// Per-texel slopes of a height plane (unit ramp gain): gx = ∂h/∂x (columns), gy = ∂h/∂y (rows,
// downwards). Threaded over rows; the inner loops vectorize.
void height_gradient(const float* h, int w, int hgt, const DerivativeTaps& k, Wrap wrap, float* gx, float* gy);

struct NormalResult {
    Image image;
    std::vector<std::string> warnings;  // for the tool to print; the library never prints
    Wrap wrap;                          // the edges used
    double strength = 1;
};
NormalResult height_to_normal(const Image& height, const NormalOptions& o = {});
// The same into an existing image of the right shape and any storage (say, from a first call),
// for callers that reuse buffers: no allocation, float32 outputs written in place.
void height_to_normal(const float* h, int w, int hgt, const NormalOptions& o, Wrap wrap, Image& out);

// Decodes an encoded normal map (any storage) to unit float vectors, 3 per texel.
std::vector<float> decode_normals(const Image& img, NormalEncoding e);
// The encoding of a file: parvo:normal_encoding metadata, else unsigned for integer storage,
// two channels as xy, signed otherwise.
NormalEncoding guess_encoding(const Image& img);

// --- Normal-map pyramids -------------------------------------------------------------------
// Levels are built by build_mip on the decoded unit normals (raw float data), then each texel
// is renormalized, n = a/|a|, and the lost length r = |a| (1 at level 0, smaller where the
// normals under the footprint disagree) is exported as a fourth channel:
//   toksvig: f = r / (r + p·(1 − r)), Toksvig's factor for specular power p (the shader uses
//            p·f); it comes from the normal-variance estimate σ² = (1 − r)/r.
//   vmf:     κ = (3r − r³)/(1 − r²), the von Mises–Fisher concentration fitted to r (Banerjee
//            et al. 2005, as in Han et al. 2007); κ → ∞ when r → 1, stored capped at 1e8 in float.
//   length:  r itself.   none: no fourth channel.
enum class NormalRoughness { none, toksvig, vmf, length };
template <> struct EnumNames<NormalRoughness> {
    static constexpr std::string_view what = "roughness mapping";
    static constexpr std::pair<NormalRoughness, std::string_view> names[] = {
        {NormalRoughness::none, "none"}, {NormalRoughness::toksvig, "toksvig"},
        {NormalRoughness::vmf, "vmf"},   {NormalRoughness::length, "length"}};
};

struct NormalMipOptions {
    PyramidOptions pyramid;  // filter, wrap, rounding, levels; storage is ignored
    NormalRoughness roughness = NormalRoughness::toksvig;
    double specular_power = 32;             // toksvig only
    std::optional<NormalEncoding> encoding; // of the input; default guess_encoding()
};
double roughness_from_length(double r, NormalRoughness m, double specular_power);
// Levels keep the input's encoding and storage (vmf forces float32); channel 3 is "toksvig",
// "kappa" or "length".
Pyramid build_normal_mip(const Image& normals, const NormalMipOptions& o = {});

}  // namespace parvo
