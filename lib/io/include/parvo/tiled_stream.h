// parvo/tiled_stream.h — a maketx-layout MIP TIFF or a MIP OpenEXR written as its levels' rows
// arrive (layer: io).
//
//   parvo::TiledMipStream out(tmp, "brick.tx", false, specs, DataType::uint8, DataType::uint8, attrs, {.tile = 64}, true);
//   out.rows(level, y0, band);   // any level, bands of rows in any order, each row once
//   out.finish();                // then AtomicOutput::commit
//
// The file is byte for byte what write_tiled_tiff / write_tiled_exr write for the same levels
// (with late_attributes, for the attributes given there):
// libtiff writes a file's directories in sequence, and OpenEXR's C core a part's chunks in chunk
// order (level 0's tiles, then level 1's, ...) unless the line order is RANDOM_Y, which would
// change the header. So level 0's tiles go to the file as its tile rows complete and the coarser
// levels' tiles, encoded as theirs complete, wait in a spool file beside the output (unlinked
// at once: nothing is left behind), appended in tile order by finish().
// Memory: the unfinished tile rows of each level (a tile row each, two under periodic wrap,
// whose first rows come last) and the tile row being encoded; the spool holds the coarser
// levels' compressed bytes (about a third of level 0's).
// Pitfalls: LZW (libtiff codes it in file order) and the OpenEXR codecs of OpenEXR's C++ writer
// (piz, dwaa, ...) are not streamed: blocker() says so. An OpenEXR MIP holds every level.
#pragma once
#include <parvo/tiled.h>

#include <memory>
#include <string>
#include <vector>

namespace parvo {

class TiledMipStream {
public:
    // exr: OpenEXR (recording `rounding`), else TIFF; levels: each level's spec, finest first
    // (level 0's windows kept when first_is_level0); first: the storage of level 0's rows, rest:
    // of the others'.
    TiledMipStream(const std::string& file, const std::string& shown, bool exr, std::vector<ImageSpec> levels,
                   DataType first, DataType rest, const Attributes& attrs, const TiledOptions& o, bool first_is_level0,
                   Rounding rounding = Rounding::down);
    ~TiledMipStream();
    // Rows y0 .. y0 + band.height() - 1 of level `level` (entry of `levels`).
    void rows(int level, int y0, const Image& band);
    // TIFF: the attributes' final values (the same keys), for hints measured on level 0's rows
    // as they came: level 0's directory is written by finish(), after its tiles, so it and every
    // later one carry these. OpenEXR (its header is written first): std::logic_error.
    void late_attributes(const Attributes& attrs);
    void finish();
    // "" when a file of these options streams, else what does not ("LZW compression").
    static std::string blocker(bool exr, const TiledOptions& o);
    // Bytes held at most besides the caller's bands (unfinished tile rows, one encoded row).
    static std::size_t working_bytes(const std::vector<ImageSpec>& levels, DataType storage, const TiledOptions& o);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace parvo
