// parvo/tiled.h — chains of levels as tiled files: MIP/RIP OpenEXR, MIP TIFF, and other tiled
// formats through OpenImageIO (layer: io). texfile.h builds pyramid files on these.
//
//   parvo::AtomicOutput out("brick.tx");
//   parvo::write_tiled_tiff(out.path(), "brick.tx", levels, attrs, {.tile = 64});
//   out.commit();
//
// The writers fill `file` (a temporary, see AtomicOutput) and name `shown` in messages.
// `levels` are finest first; for RIP files row-major nx × ny (levels[ly * nx + lx]). `attrs` are
// string attributes written into every level (EXR header attributes, TIFF tags where TIFF has
// one). EXR ZIP/ZIPS and uncompressed tiles, and every TIFF codec, are compressed in parallel
// on oneTBB, in file order, a bounded number of tiles in flight.
// Pitfalls: OpenEXR has no 8/16-bit integers (they become half) nor doubles (float); an
// OpenEXR MIP file holds every level to 1×1; TIFF tiles are multiples of 16 texels.
#pragma once
#include <parvo/image.h>
#include <parvo/io.h>
#include <parvo/levels.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace parvo {

struct TiledOptions {
    std::optional<DataType> type;  // default: each level's original type
    std::string compression;       // "" = zip (EXR, TIFF)
    int tile = 64;    // tile width
    int tile_h = 0;   // tile height; 0: tile (square)
    int height() const { return tile_h > 0 ? tile_h : tile; }
};

using Attributes = std::map<std::string, std::string>;

// MIP (nx = ny = count, only the diagonal used) or RIP (rip) OpenEXR; `rounding` is recorded.
void write_tiled_exr(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                     int nx, int ny, bool rip, Rounding rounding, const Attributes& attrs, const TiledOptions& o);
// A MIP TIFF as maketx writes it (reduced-resolution subfiles); level 0 keeps its windows when
// `first_is_level0`.
void write_tiled_tiff(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                      const Attributes& attrs, const TiledOptions& o, bool first_is_level0);
// Any other format OIIO writes tiled MIP levels in; `avg` is oiio:AverageColor.
void write_tiled_oiio(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                      bool first_is_level0, Rounding rounding, const Attributes& attrs, const std::string& avg,
                      const TiledOptions& o);
// One plain image into `file` in the format its name says (write_image without the rename).
void write_image_into(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt);

// A RIP-mapped OpenEXR file's levels (float, row-major nx × ny) and its string attributes.
struct RipLevels {
    int nx = 0, ny = 0;
    Rounding rounding = Rounding::down;
    std::vector<Image> levels;
    Attributes attrs;  // e.g. "wrapmodes"
};
RipLevels read_rip_levels(const std::string& path, const ReadOptions& ro = {});

}  // namespace parvo
