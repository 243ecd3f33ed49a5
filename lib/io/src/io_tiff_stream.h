// The MIP TIFF writer's steps, one call each (io_tiff_write.cpp), for the streamed writer
// (io_tiled_stream.cpp): the same tags, directories and tile bytes as write_tiled_tiff.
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
    // A level's tags and its directory, before its pixels; rows come in `storage`.
    void begin(const ImageSpec& level, DataType storage, const Attributes& attrs, bool windows);
    // One row of tiles of the level begun: `band` its rows (tile height, or fewer at the bottom);
    // each tile's bytes appended to out.data, out.ends[i] where tile i ends.
    void encode_row(const Image& band, Band& out);
    void write_tile(uint32_t index, unsigned char* data, std::size_t n);
    void end_level();
    void finish(const Attributes& attrs);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace parvo::detail
