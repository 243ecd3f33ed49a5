// The pieces of parvo's TIFF writer shared by its MIP/tile writer (io_tiff_write.cpp) and its
// strip writer (io_tiff_strips.cpp): the open file and its error wording, the codec, the tags,
// the predictors and the row conversion into the file's type. Not a public header.
#pragma once
#include <parvo/tiled.h>

#include "band_pipeline.h"

#include <tiffio.h>

#include <cerrno>
#include <cstring>
#include <map>
#include <string>

namespace parvo::detail {

// Rows per strip of a plain (untiled) file: OIIO's, so the file is the one its writer makes.
constexpr int kStripRows = 32;

// libdeflate's level 1 by default, not OIIO's 6 (io_tiff_write.cpp says why).
struct Codec {
    uint16_t compression = COMPRESSION_NONE;
    int zip_level = 1;
};
Codec tiff_codec(const std::string& name);  // "" is zip; a UsageError for names it does not know

// One open file: libtiff's messages land here instead of stderr (the library never prints).
struct TiffFile {
    TIFF* tif = nullptr;
    int fd = -1;
    std::string shown, message;
    int err = 0;  // errno when libtiff reported the failure (a full disk, say)
    ~TiffFile();
    [[noreturn]] void fail(const char* what) const;
    // Runs one libtiff step; on failure names what failed and why (errno text if libtiff saw one).
    template <class F> void run(const char* what, F&& step) {
        message.clear();
        err = errno = 0;
        if (!step()) fail(what);
    }
};
void open_tiff(TiffFile& f, const std::string& file, bool big);
void close_tiff(TiffFile& f);

// How a level's samples are stored and coded (tiles: T × TH; strips: T 0).
struct TileCoder {
    int T, nc;  // T: tile width (TH its height)
    std::size_t es;  // bytes per sample
    DataType type;
    Codec codec;
    DataType from;  // the level's storage: rows not in the file's type are converted band by band
    int TH = 0;
    bool separate = false;  // PlanarConfig 2: a tile per channel (PRMan's textures)
    bool predict() const { return codec.compression == COMPRESSION_ADOBE_DEFLATE; }  // libtiff's own for LZW
    int planes() const { return separate ? nc : 1; }
    int spp() const { return separate ? 1 : nc; }  // samples per pixel within a tile
};

DataType tiff_file_type(const ImageSpec& s, const TiledOptions& o);  // the file's sample type
void set_tags(TiffFile& f, const ImageSpec& s, DataType type, const Codec& codec, const TiledOptions& o,
              const std::map<std::string, std::string>& attrs, bool windows, bool separate);
void set_attribute_tags(TiffFile& f, const std::map<std::string, std::string>& attrs);  // set_tags' strings
void write_exif(TiffFile& f, const std::map<std::string, std::string>& attrs);
// Rows y0 .. y0 + th - 1 of `src` in the file type, `stride` bytes apart: src's own rows or
// those rows converted into `band`.
const unsigned char* band_rows(const TileCoder& k, const Image& src, int y0, int th, Bytes& band, std::size_t& stride);
// `th` packed rows of `w` pixels predicted in place as libtiff would (horizontal or floating point).
void predict_rows(const TileCoder& k, unsigned char* rows, int w, int th, Bytes& tmp);

// Levels (or one plain tiled image: tiled false) as TIFF tiles; each directory is checkpointed
// before its pixels, but a MIP file's first, written after its tiles (after_tiles).
void write_tiff_levels(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                       const Attributes& attrs, const TiledOptions& o, bool first_is_level0, bool tiled);

}  // namespace parvo::detail
