// parvo/io.h — reading and writing images, atomically, within a memory budget. (layer: io)
//
// Every format OpenImageIO reads or writes (EXR, TIFF, PNG, JPEG, HDR, ...) goes through here;
// nothing else in the library touches files. OpenEXR, plain PNG and common TIFF (8/16/32-bit
// unsigned or float samples, grey or RGB, uncompressed, LZW, deflate or PackBits) are read
// without OIIO, with the same pixels, spec and metadata; the rest through OIIO.
//
//   parvo::Image img = parvo::read_image("in.png");          // 8-bit PNG -> ColorSpace::srgb
//   parvo::ReadOptions ro;  ro.colorspace = parvo::ColorSpace::raw;   // heights, normals
//   parvo::write_image("out.exr", img);                       // temp file + rename
//
// Pitfalls:
// - "-" means standard input/output. Output to "-" needs WriteOptions::format ("exr", "tif",
//   "png", ...). Standard input and named pipes are copied to a temporary file first, refused
//   beyond `max_memory` bytes.
// - The contents decide the format (EXR, PNG, JPEG, TIFF, HDR, GIF, BMP, DDS, PSD, WebP, PNM are
//   recognised by their first bytes); a known extension that names another format is an error
//   ("the contents are png but the name ends in .exr"). Unrecognised contents need an extension.
// - Pixels are kept in the file's type (uint8/uint16/uint32/half/float/double); signed integer
//   files are widened to float. A file whose pixels would exceed
//   `max_memory` is refused before anything is allocated, saying how many MiB it needs.
// - Plain .exr outputs in zip (the default), zips, none or (half and uint32 samples) pxr24 are
//   written by parvo through OpenEXR's C core, chunks compressed in parallel: the file OIIO's
//   writer makes (types, windows, channels, header attributes, with its capDate of now when
//   there is no DateTime) but for attribute order. Other compressions, tiles and metadata
//   OIIO alone maps go to OIIO; PARVO_EXR_OIIO=1 sends every write there. A failed write is
//   "FILE: <errno text>".
// - Plain .tif/.tiff/.tx outputs (zip, lzw, none; strips or tiles) and .png are parvo's too
//   (io_tiff_write.cpp, io_png_write.cpp; PARVO_TIFF_OIIO / PARVO_PNG_OIIO send them to OIIO).
//   Standard output gets no compression unless asked (output_compression).
// - OpenEXR goes through OpenEXR's C core, which validates headers and chunk tables against
//   the file; parvo adds what it cannot know: the file must be large enough for its offset table
//   and, at its codec's best ratio, for the pixels the header claims. probe_image reads headers
//   only, so damage confined to pixel data shows up in read_image alone.
// - A reader that "succeeds" with a complaint (libjpeg padding a truncated file with grey) is an
//   error; so is a PNG without its IEND chunk. Codec libraries never print to stderr.
// - Errors are parvo::Error with what() = "FILE: reason", one line; nothing else escapes.
// - Only string-valued attributes are kept in ImageSpec::metadata; write_image drops the input's
//   "compression" (outputs get the format default unless WriteOptions says otherwise).
#pragma once
#include <parvo/image.h>

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace parvo {

std::size_t default_memory_cap();  // half the machine's physical memory
std::size_t parse_memory_size(const std::string& text);  // "512M", "4G", "1000000" (bytes)
// Throws Error(file, "WHAT needs N MiB, over the memory cap of M MiB", Remedy::memory_cap) when
// `bytes` exceed `cap`: for sizes a header or an option claims, before allocating them.
void require_memory(const std::string& file, double bytes, std::size_t cap, const std::string& what);

struct ReadOptions {
    std::optional<ColorSpace> colorspace;  // override what the file says
    std::size_t max_memory = default_memory_cap();
    int subimage = 0, miplevel = 0;
    bool keep_storage = true;  // false: always float32
};

// What a file holds, without reading pixels.
struct ImageInfo {
    ImageSpec spec;
    std::string format;                      // OIIO format name: "openexr", "tiff", "png", ...
    int subimages = 1;
    std::vector<std::pair<int, int>> levels;  // MIP level sizes of subimage 0 (1 entry if none)
    bool tiled = false;
};

ImageInfo probe_image(const std::string& path, const ReadOptions& opt = {});
Image read_image(const std::string& path, const ReadOptions& opt = {});

struct WriteOptions {
    std::optional<DataType> type;  // default: spec().original_type, narrowed to what the format takes
    std::string compression;       // "" = format default (zip for EXR, TIFF, PNG; none to "-")
    int tile_width = 0, tile_height = 0;  // 0 = scanline
    std::string format;            // file extension to use when the path is "-"
};
void write_image(const std::string& path, const Image& img, const WriteOptions& opt = {});

// The compression an output gets: `asked`, or for standard output ("-", a pipe between tools)
// "none" where the format `ext` has it (EXR, TIFF, PNG): deflating on one end of a pipe and
// inflating on the other buys nothing. "" stays "" (the format's default) for files.
std::string output_compression(const std::string& dest, const std::string& ext, const std::string& asked);

// Pixels that live elsewhere, row by row (a summed-area table inside its zero border): plain
// EXR is written from them without a copy; other writers get them copied into an Image.
struct ImageRows {
    ImageSpec spec;     // width, height, channels, names, windows, metadata, original_type
    DataType storage = DataType::float32;
    std::function<const void*(int y)> row;  // row y: width × channels samples of `storage`
};
void write_image(const std::string& path, const ImageRows& rows, const WriteOptions& opt = {});

// A temporary file beside `dest` that becomes `dest` on commit(): given the old file's
// permissions (a new file gets 0666 less the umask) and renamed over `dest`; with PARVO_FSYNC=1
// in the environment the file is fsynced before and its directory after the rename.
// Destroyed without commit() (an exception), it removes the temporary and leaves `dest` as it
// was. SIGINT, SIGTERM, SIGHUP, SIGQUIT and SIGPIPE remove live temporaries before the process
// dies (handlers are installed only where the signal still has its default action); after
// kill -9 a hidden ".NAME.parvo-tmp-XXXX.ext" may remain, but never a partial `dest`.
// Temporary names are random and created with O_EXCL: parallel writers into one folder never
// collide. A `dest` that is a symbolic link is replaced by the new file, not written through.
// For dest "-", the temporary lives in $TMPDIR and commit() copies it to standard output.
class AtomicOutput {
public:
    explicit AtomicOutput(std::string dest, std::string ext_for_stdout = "exr");
    ~AtomicOutput();
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;
    const std::string& path() const { return temp_; }  // write here
    const std::string& dest() const { return dest_; }
    void commit();

private:
    std::string dest_, temp_;
    bool done_ = false;
    int slot_ = -1;  // signal-cleanup registration
};

// Throws UsageError when `out` names the same file as any input (also through links).
void refuse_overwriting_input(const std::vector<std::string>& inputs, const std::string& out);

// The extension of a path, lower case, without the dot ("" for none; "exr" for "-" unless given).
std::string file_extension(const std::string& path);

}  // namespace parvo
