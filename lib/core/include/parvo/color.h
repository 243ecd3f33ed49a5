// parvo/color.h — sRGB <-> linear light and premultiplied alpha, on rows of float pixels
// (layer: core).
//
// Filtering must happen in linear light with premultiplied alpha, or dark fringes appear around
// bright texels and transparent edges. The usual sequence for one row:
//
//   parvo::decode_row(spec, row, width);   // sRGB -> linear on colour channels, premultiply
//   ... filter ...
//   parvo::encode_row(spec, row, width);   // un-premultiply, linear -> sRGB
//
// Alpha itself is never sRGB-encoded. Raw data (ColorSpace::raw) passes through untouched,
// including alpha (a height map's fourth channel is not coverage).
#pragma once
#include <parvo/image.h>

namespace parvo {

float srgb_to_linear(float v);   // IEC 61966-2-1, exact piecewise curve (the double one, rounded)
void srgb_to_linear(const float* in, float* out, std::size_t n);  // n values (in == out allowed)
float linear_to_srgb(float v);
double srgb_to_linear(double v);
double linear_to_srgb(double v);

// Decoding table for 8-bit codes: srgb8_to_linear_table()[code].
const float* srgb8_to_linear_table();

// Whether colour channel c of the spec is converted (not alpha, not raw data).
bool is_color_channel(const ImageSpec& spec, int c);

// In place, `width` interleaved pixels of spec.channels channels.
void decode_row(const ImageSpec& spec, float* row, int width, bool premultiply = true);
void encode_row(const ImageSpec& spec, float* row, int width, bool unpremultiply = true);

// Row y of `src` in that working form: linear, premultiplied (8-bit sRGB by table). Double
// rows of linear float data are exact copies (what double-precision references read).
void load_linear_row(const Image& src, int y, float* out);
void load_linear_row(const Image& src, int y, double* out);

// Encodes a linear premultiplied row into row y of `dst` (un-premultiply, sRGB, quantize; 8-bit
// sRGB by exact thresholds); alpha is multiplied by alpha_scale (coverage preservation) and
// clamped to [0, 1].
void store_encoded_row(Image& dst, int y, const float* row, float alpha_scale = 1.f);

// Highlight compression (maketx --hicomp, a curve of Sony Pictures Imageworks): identity up to
// 0.18 in magnitude, sign(x) (a + b ln(c |x| + 1)) beyond, with a = -0.545769, b = 0.183517,
// c = 284.358 (continuous at 0.18); range_expand is its inverse. A filter run on compressed
// values lets no bright texel dominate an average or ring its neighbours negative.
double range_compress(double x);
double range_expand(double y);
// In place on the channels of `width` interleaved pixels but the alpha.
void range_row(const ImageSpec& spec, float* row, int width, bool expand);
void range_row(const ImageSpec& spec, double* row, int width, bool expand);

}  // namespace parvo
