// parvo/mkmip.h — the whole mkmip job: read, check, build, write, measure. (layer: jobs)
//
//   parvo::MakeTextureOptions o;  o.pyramid.filter = parvo::Filter::lanczos3;
//   parvo::JobResult r = parvo::run_mkmip("in.png", "out.tx", o);   // r.report["levels"], ...
//
// With `measure`, every level is compared against a reference filtered directly from the
// original image in double precision with the same filter (not by cascading), and the other
// construction (direct when cascading, and vice versa) is timed too, so the report says what
// each costs and how far the cascade drifts. `compare_with` names another pyramid file (say,
// maketx's) whose levels are measured against the same reference.
// Errors are measured in linear light, premultiplied, on the values as stored (quantization
// included); RMSE/PSNR use peak 1.
// With `normal_map`, the input is read as raw data and built by build_normal_mip (normal.h):
// renormalized levels with a roughness channel; MIP layouts only, no filtering error report.
// With `bumpslopes`, the input is a height map (read as raw data) turned into maketx's six
// bump-slope channels by height_to_normal (normal.h, `bump` with output = bumpslopes, float),
// whose pyramid is then built and measured like any image's: one command for
// `mknormal --output-kind bumpslopes | mkmip`, without the file between them.
// With `color` (an OpenColorIO config's spaces, parvo/ocio.h), the input's stored values are
// converted from color.from into the config's scene_linear role, filtered there in float, and
// each level converted to color.to and stored in the output type (default: the input's); the
// errors are measured in scene_linear. Data spaces pass through as raw data, named.
#pragma once
#include <parvo/io.h>
#include <parvo/job.h>
#include <parvo/normal.h>
#include <parvo/ocio.h>
#include <parvo/pyramid.h>
#include <parvo/streaming.h>
#include <parvo/texfile.h>

#include <array>
#include <map>
#include <optional>
#include <string>

namespace parvo {

// maketx's rewrites of the source, before anything else and in its order (prepare_source).
struct ShapeOptions {
    bool constant = false;    // a constant image becomes one tile of its colour (maketx --constant-color-detect)
    bool opaque = false;      // drop a last alpha channel that is 1 everywhere (--opaque-detect)
    bool monochrome = false;  // RGB with R = G = B everywhere becomes one channel Y (--monochrome-detect)
    int channels = 0;         // keep the first N channels, new ones 0 (--nchannels); 0: as is; turns the detections off
    std::vector<std::string> names;  // rename channels in order ("" keeps one); "A"/"alpha" makes it the alpha
};

struct MakeTextureOptions {
    ReadOptions read;
    PyramidOptions pyramid;
    TextureWriteOptions write;
    bool measure = false;
    std::string compare_with;  // another pyramid file to measure against the same reference
    bool normal_map = false;   // build_normal_mip with `normal` (its pyramid options come from `pyramid`)
    NormalMipOptions normal;
    bool bumpslopes = false;  // height_to_normal(input, bump) first, output = bumpslopes
    NormalOptions bump;
    // u0, v0, u1, v1: texels of every level not touching this uv rectangle are written as 0
    // (texneeds' region: no lookup reads them, and zero tiles compress to almost nothing).
    // Periodic axes take it modulo 1 (u0 may be negative); others clamp it to [0, 1].
    std::optional<std::array<double, 4>> region;
    // W, H: the input is a level of a W×H texture's chain (texbuild's reduced bakes); the file
    // records which one (Pyramid::first_level, full size), so lookups measure λ against W×H.
    std::optional<std::array<int, 2>> full_size;
    ColorConversion color;  // none: the read's built-in colour space, as stored
    ShapeOptions shape;
    // The hints maketx writes and TextureSystem reads: oiio:AverageColor (always), oiio:ConstantColor
    // (a constant image), oiio:SHA-1 (with `fingerprint`: pixel_fingerprint of the shaped source
    // with `fingerprint_extra`, default "<filter> " as maketx, then "parvo_sharpen=A " when
    // sharpened; lower levels enter only through these words).
    bool fingerprint = true;
    std::optional<std::string> fingerprint_extra;
    std::string software;  // the Software tag; "": "maketx-compatible parvo VERSION" (OIIO trusts the hints then)
    // The wrap modes the file records, when not the filter's (pyramid.wrap): maketx filters
    // every level with clamped edges whatever the file says (black by default).
    std::optional<Wrap> file_wrap;
    std::map<std::string, std::string> attributes;  // NAME -> string VALUE, written into every level (after everything else)
    // A lat-long environment map (maketx --envlatl): textureformat "LatLong Environment", wrap
    // periodic in s and clamped in t, every filter weighted by the solid angle of the rows (the
    // mean of sin(pi t) over each row: exact under box cascades), an sRGB or unassociated-alpha
    // source refused. In OpenEXR, as maketx writes it there, oiio:sampleborder = 1 (texels on the
    // poles and the meridian): each level's pole rows are one value, its first and last columns equal.
    bool latlong = false;
    bool latlong_border = false;  // set by run_mkmip from the output format
    // PRMan's files (maketx --prman): tiles by the file's type (8-bit 64x64, half and float 32x32,
    // 32-bit integers as given; 16-bit refused: PRMan's are signed), separate planes in TIFF
    // (written through OIIO), and prman_metadata. MIP layout only.
    bool prman = false;
    // PixarTextureFormat (the textureformat again) and, in TIFF, no Exif directory (maketx
    // --prman-metadata: PRMan's older libtiff is confused by one).
    bool prman_metadata = false;
    std::string build_key;  // recorded in the output (parvo/build_key.h); "" records none
    // Streamed in bands (parvo/streaming.h): a MIP .tx/.tif/.exr of the plain options (filters, wrap,
    // rounding, type, compression, tiles, sRGB or linear, fingerprint) read in bands, once for an
    // integer input into TIFF (the hints measured as the levels are built), else twice (the
    // hints, then the levels), and written as tile rows complete; the rest needs the whole image.
    Streaming streaming = Streaming::auto_;
};

// Applies o.shape to `src` and sets its hints, Software and attributes in its metadata (the
// source's own hints dropped). Returns the report's "source" object: what was detected, the
// channels kept, the fingerprint.
Json prepare_source(Image& src, const MakeTextureOptions& o);
// After o.color converts from one space to another, the stored level 0 is not the source:
// its average and constant colour are taken again from it, and the fingerprint (of its stored
// values) names the conversion, so that differently converted textures never share one.
void restate_hints(Image& level0, const MakeTextureOptions& o);

// Zeroes the texels of `img` (one level) outside `region` (see MakeTextureOptions::region).
void zero_outside(Image& img, const std::array<double, 4>& region, const Wrap& wrap);

JobResult run_mkmip(const std::string& input, const std::string& output, const MakeTextureOptions& o);

// Error of `level` (any storage/encoding, decoded to linear premultiplied) against `ref`.
ErrorStats level_error(const Image& level, const std::vector<double>& ref);

}  // namespace parvo
