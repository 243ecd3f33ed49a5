// The MIP writers' steps, one call each, for the streamed writer (io_tiled_stream.cpp): TIFF
// (io_tiff_write.cpp) with write_tiled_tiff's tags, directories and tiles, OpenEXR
// (io_exr_encode.cpp) with write_exr_tiled_core's header and chunks.
#pragma once
#include <parvo/tiled.h>

#include "band_pipeline.h"

#include <cstdint>
#include <memory>

namespace parvo::detail {

bool tiff_big(std::size_t file_bytes);  // BigTIFF for these uncompressed bytes (write_tiff_levels' rule)

class TiffLevels {
public:
    TiffLevels(const std::string& file, const std::string& shown, const TiledOptions& o, bool big);
    ~TiffLevels();
    static DataType type_of(const ImageSpec& level, const TiledOptions& o);  // the file's sample type
    // A level's tags and its directory, before its pixels (level 0's: at end_level, after its
    // tiles, as write_tiled_tiff puts it); rows come in `storage`.
    void begin(const ImageSpec& level, DataType storage, const Attributes& attrs, bool windows);
    // One row of tiles of the level begun: `band` its rows (tile height, or fewer at the bottom);
    // each tile's bytes appended to out.data, out.ends[i] where tile i ends.
    void encode_row(const Image& band, Band& out);
    void write_tile(uint32_t index, unsigned char* data, std::size_t n);
    void end_level(const Attributes* late = nullptr);  // late: the string tags' final values
    void finish(const Attributes& attrs);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// A MIP OpenEXR through the C core: the header at construction (`type`: the file's, as
// write_tiled_exr decides it), then every chunk in chunk order (level 0's tiles row-major, then
// level 1's, ...), which the core requires unless the line order is RANDOM_Y.
class ExrLevels {
public:
    ExrLevels(const std::string& file, const std::string& shown, const ImageSpec& l0, int levels, Rounding rounding,
              const Attributes& attrs, const TiledOptions& o, DataType type);
    ~ExrLevels();
    void encode_row(const Image& band, Band& out);  // as TiffLevels::encode_row, any level
    void write_tile(int tx, int ty, int level, const unsigned char* data, std::size_t n);
    void finish();
    static bool encodes(const TiledOptions& o);  // the core writes this compression (else OpenEXR's C++ writer)

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace parvo::detail
