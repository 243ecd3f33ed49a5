// Shared by the io sources only: not a public header.
#pragma once
#include <optional>
#include <parvo/io.h>
#include <parvo/tiled.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <vector>

#include <string>


struct tiff;  // libtiff's TIFF

namespace parvo::detail {

// An OIIO/codec message as one printable line, naming `shown` instead of the `real` temporary.
std::string one_line(std::string msg, const std::string& real, const std::string& shown);

// For "-" (standard input) and named pipes: the stream copied, once per process, to an unlinked
// temporary file in $TMPDIR (or /tmp), which every later StdinFile of the same name reuses (a
// probe, then the pixels; a streamed tool's second pass). path() is "/proc/self/fd/N", a
// seekable view of it, so the copy vanishes with the process however it ends. The first copy
// refuses more than `max_bytes` (a memory cap: a read holding the image) or, with SIZE_MAX (a
// reader in bands), more than the temporary folder's free space less 64 MiB; a later one with a
// smaller cap than the copy's size refuses too. Other paths pass through.
class StdinFile {
public:
    StdinFile(const std::string& path, std::size_t max_bytes);
    const std::string& path() const { return path_; }    // what to open
    const std::string& shown() const { return shown_; }  // what to name in messages

private:
    std::string path_, shown_;
};

// f(), its errors naming `shown` instead of `path` (a spooled stream's /proc/self/fd/N) and an
// allocation failure worded.
template <class F>
auto named_call(const std::string& path, const std::string& shown, F f) -> decltype(f()) {
    try {
        return f();
    } catch (const Error& e) {
        if (path == shown) throw;
        const std::string what = e.what();
        const std::string reason = what.rfind(path + ": ", 0) == 0 ? what.substr(path.size() + 2) : what;
        throw Error(shown, one_line(reason, path, shown), e.remedy());
    } catch (const std::bad_alloc&) {
        throw Error(shown, "out of memory while reading it");
    }
}

// Writes one image with OIIO (the plugin) to `file` (a temporary path), checking for a full
// disk; errors name `shown` (the destination).
void write_oiio(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt);


// A new empty file "<dir>/.<base>.parvo-tmp-<random>.<ext>" (mode 0666 less the umask; O_EXCL, so
// parallel runs never share a name), registered so SIGINT, SIGTERM, SIGHUP, SIGQUIT and SIGPIPE
// remove it before the process dies; `*slot` names the registration (-1 if the table was full).
std::string make_temp_path(const std::string& dir, const std::string& base, const std::string& ext, int* slot);
void forget_temp(int slot);                         // renamed into place: no cleanup any more
void remove_temp(const std::string& path, int slot);  // unlink and forget

// OIIO's channel order for EXR's alphabetical names: R, G, B, A (Y first), then the rest.
std::vector<int> standard_channel_order(const std::vector<std::string>& names);

// OpenEXR through OpenEXR's C core (io_exr.cpp): validated headers, parallel chunk decoding.
ImageInfo probe_exr(const std::string& path, const ReadOptions& opt);
Image read_exr(const std::string& path, const ReadOptions& opt);
bool exr_core_decodes(const std::string& path, const ReadOptions& opt);  // false: OIIO reads it

// TIFF through libtiff, strips or tiles decoded in parallel (io_tiff_read.cpp); nullopt: a kind
// only OIIO reads as parvo expects (palette, CMYK, signed, odd depths, unknown tags, ...).
std::optional<ImageInfo> probe_tiff(const std::string& path, const std::string& shown, const ReadOptions& opt);
std::optional<Image> read_tiff(const std::string& path, const std::string& shown, const ReadOptions& opt);

// A TIFF directory's data and display windows as OIIO's readspec sets them; false where this
// reader declines (io_tiff_hints.cpp).
bool tiff_windows(::tiff* t, ImageSpec& s);
// The hints maketx and OIIO hide in a TIFF's ImageDescription made attributes of their own
// (io_tiff_hints.cpp); oiio:SHA-1 dropped from files that are not maketx textures.
void description_hints(std::map<std::string, std::string>& md, bool tiled);

// What a file's "oiio:ColorSpace" name means; without a known name, 8-bit PNG, JPEG, BMP, Targa
// and GIF are sRGB and everything else linear.
ColorSpace colorspace_from_name(std::string cs, DataType original, const std::string& format);

// Plain 8/16-bit PNGs without OIIO (io_png.cpp); nullopt: not one, or damaged (OIIO decides).
std::optional<ImageInfo> probe_png(const std::string& path, const std::string& shown, const ReadOptions& opt);
std::optional<Image> read_png(const std::string& path, const std::string& shown, const ReadOptions& opt);

// A plain image as TIFF strips (or tiles, WriteOptions::tile_width) through libtiff, deflated in
// parallel (io_tiff_write.cpp); false: not a .tif/.tiff/.tx name, or what only OIIO writes
// (JPEG/PackBits, separate planes, IPTC/XMP metadata).
bool write_tiff(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt);

// String metadata to write into an EXR header: without the attributes the writer sets itself.
std::map<std::string, std::string> metadata_attributes(const std::map<std::string, std::string>& attrs);

// The lossless ZIP family and uncompressed, encoded by us in parallel (io_exr_encode.cpp).
bool core_encodes(const std::string& compression);
void write_exr_tiled_core(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                          int nx, int ny, bool rip, Rounding rounding, const std::map<std::string, std::string>& attrs,
                          const TiledOptions& o, DataType type);

// A plain image as a scanline EXR (io_exr_scanline.cpp): compression "", "zip", "zips" or "none",
// the file OIIO's writer makes from write_oiio's spec. Returns false, having written nothing,
// where OIIO must decide (other compressions, tiles, metadata it rewrites, uint32 from others).
bool write_exr_scanline(const std::string& file, const std::string& shown, const ImageRows& img,
                        const WriteOptions& opt);

// One file's rows a band at a time, for RowReader (stream_read.cpp): band k is rows
// [k * band_rows, ...), decoded in `type` (the file's, or float32 where the codec converts).
class BandSource {
public:
    virtual ~BandSource() = default;
    ImageSpec spec;  // as read_image gives it
    DataType type = DataType::float32;
    int band_rows = 1;
    std::size_t codec_bytes = 0;  // what decoding holds besides the band
    // Rows [y0, y0 + rows) of a band, in order, into dst (width × channels samples of `type`).
    virtual void decode(int y0, int rows, unsigned char* dst) = 0;
};
// The readers above, band by band; the TIFF and PNG ones return null where their whole-image
// reader declines (OIIO's to read). Every size check is against the band, not the image.
std::unique_ptr<BandSource> exr_bands(const std::string& path, const ReadOptions& opt);
std::unique_ptr<BandSource> tiff_bands(const std::string& path, const std::string& shown, const ReadOptions& opt);
std::unique_ptr<BandSource> png_bands(const std::string& path, const std::string& shown, const ReadOptions& opt);

// An output file's rows pushed in order (RowWriter, stream_write.cpp); finish() completes the file.
class RowSink {
public:
    virtual ~RowSink() = default;
    virtual void write(int n, const void* src) = 0;  // n rows, width × channels samples each
    virtual void finish() = 0;
    std::size_t working = 0;  // bytes it holds
};
// The file write_exr_scanline makes of the same rows, from rows as they come; null where it
// would decline (io_exr_scanline.cpp).
std::unique_ptr<RowSink> exr_row_sink(const std::string& file, const std::string& shown, const ImageSpec& s,
                                      DataType storage, const WriteOptions& opt);
std::optional<std::size_t> exr_sink_bytes(const std::string& file, const ImageSpec& s, DataType storage,
                                          const WriteOptions& opt);  // its working set; nullopt: declined
// The strips write_tiff makes of the same rows (io_tiff_strips.cpp); null where write_tiff
// declines or writes tiles.
std::unique_ptr<RowSink> tiff_row_sink(const std::string& file, const std::string& shown, const ImageSpec& s,
                                       DataType storage, const WriteOptions& opt);
std::optional<std::size_t> tiff_sink_bytes(const std::string& file, const ImageSpec& s, DataType storage,
                                           const WriteOptions& opt);

// Plain PNGs are read by io_png.cpp and written by io_png_write.cpp; PARVO_PNG_OIIO forces OIIO's
// reader and writer (tests compare the two); PARVO_TIFF_OIIO likewise for TIFF.
inline bool own_png() { return !std::getenv("PARVO_PNG_OIIO"); }
inline bool own_tiff() { return !std::getenv("PARVO_TIFF_OIIO"); }
// Plain scanline EXRs are written by io_exr_scanline.cpp; PARVO_EXR_OIIO forces OIIO's writer
// (EXR is always read by io_exr.cpp).
inline bool own_exr() { return !std::getenv("PARVO_EXR_OIIO"); }

// The format read_image takes a file for (its contents, agreeing with its name), as in io.cpp.
std::string identify(const std::string& path, const std::string& shown);

}  // namespace parvo::detail
