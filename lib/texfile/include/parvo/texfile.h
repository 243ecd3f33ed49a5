// parvo/texfile.h — pyramids to and from files: tiled MIP EXR/TIFF (.tx), RIP-mapped EXR, the
// (layer: texfile)
// single-image layout of Williams' paper, and one file per level.
//
//   parvo::TextureWriteOptions o;  o.layout = parvo::Layout::mip;
//   parvo::write_pyramid("brick.tx", pyramid, o);          // tiled MIP TIFF, maketx metadata
//   parvo::write_rip("brick.exr", ripmap, o);              // RIPMAP_LEVELS OpenEXR
//   parvo::Pyramid p = parvo::read_pyramid("brick.tx");    // any of the layouts back
//
// The .tx/.exr MIP files carry what maketx writes (`textureformat` "Plain Texture",
// `wrapmodes`, `oiio:AverageColor`) so OIIO's TextureSystem and renderers use them directly;
// parvo adds `parvo:filter` and `parvo:rounding`.
// Williams layout (Williams 1983, Fig. 1): a 2W×2H image, R in the top-left quadrant, G top-right,
// B bottom-left, and the next level recursively in the bottom-right; RGB only.
// Pitfalls: OpenEXR has no 8/16-bit integer channels (uint8/uint16 become half); PNG/JPEG per-level
// files can't hold float. Sizes follow the pyramid's rounding rule, recorded in the file.
#pragma once
#include <parvo/io.h>
#include <parvo/pyramid.h>

#include <functional>

namespace parvo {

enum class Layout { mip, rip, williams, levels };
template <> struct EnumNames<Layout> {
    static constexpr std::string_view what = "layout";
    static constexpr std::pair<Layout, std::string_view> names[] = {
        {Layout::mip, "mip"}, {Layout::rip, "rip"}, {Layout::williams, "williams"}, {Layout::levels, "levels"}};
};

// The layout a path implies: '%d' in the name -> levels, otherwise mip.
Layout layout_for_path(const std::string& path);

struct TextureWriteOptions {
    Layout layout = Layout::mip;
    std::optional<DataType> type;  // default: the levels' original type
    std::string compression;       // "" = zip (EXR, TIFF)
    int tile = 64;                 // tile width
    int tile_h = 0;                // tile height (0: tile)
    std::string format;            // extension for "-" (standard output)
};

void write_pyramid(const std::string& path, const Pyramid& p, const TextureWriteOptions& o = {});
void write_rip(const std::string& path, const RipMap& r, const TextureWriteOptions& o = {});

// A MIP .tx/.tif built and written in bands (stream_mip, TiledMipStream): the bytes that
// write_pyramid writes for build_mip's levels of the same image and options, holding a few tile
// rows per level. `rows(y0, band)` fills band.height() rows of level 0 from y0, as stored (`spec`,
// `storage`: the source's); `file_wrap` is recorded. mip_file_stream_blocker says what of the
// path and options is not streamed ("" when all is); mip_file_stream_bytes is the memory it holds.
// max_abs: level 0's largest finite magnitude as stored (stream_mip's: above 1e30, filtered in double).
// `late` (TIFF only), called once every row is read: stamps into a copy of `spec` the metadata
// measured on the rows (maketx's hints, whose keys `spec` must already carry as placeholders),
// which level 0's directory, written after its tiles, and every later one then record.
using StoredRows = std::function<void(int y0, Image& band)>;
using LateMetadata = std::function<void(ImageSpec& spec)>;
std::string mip_file_stream_blocker(const std::string& path, const ImageSpec& spec, const PyramidOptions& po,
                                    const TextureWriteOptions& o);
void stream_mip_file(const std::string& path, const ImageSpec& spec, DataType storage, const StoredRows& rows,
                     const PyramidOptions& po, const Wrap& file_wrap, const TextureWriteOptions& o,
                     double max_abs = 0, const LateMetadata& late = {});
std::size_t mip_file_stream_bytes(const ImageSpec& spec, DataType storage, const PyramidOptions& po,
                                  const TextureWriteOptions& o, double max_abs = 0);

// Reads a MIP file (levels of subimage 0), a Williams image (by its metadata), a RIP EXR's
// diagonal, or a plain image (one level). Levels keep the file's storage type.
Pyramid read_pyramid(const std::string& path, const ReadOptions& ro = {});
RipMap read_rip(const std::string& path, const ReadOptions& ro = {});

// maketx's pixel fingerprint (oiio:SHA-1, what TextureSystem shares identical textures by): the
// SHA-1 of the rows as float (integers times 1/max, as OIIO converts them), by blocks of 256
// rows whose hex digests are hashed again, then `extra` (maketx: the filter name and a space).
// Equal to maketx's for the same top level and extra.
std::string pixel_fingerprint(const Image& top, const std::string& extra);
// The same of an image taller than one block from its blocks' pixel_fingerprint(block, ""), in order.
std::string fingerprint_of_blocks(const std::vector<std::string>& digests, const std::string& extra);

// Williams layout in memory (exposed for tests): pack the first 3 channels of every level.
Image williams_pack(const Pyramid& p);
Pyramid williams_unpack(const Image& img, int w, int h, int levels, Rounding r);

}  // namespace parvo
