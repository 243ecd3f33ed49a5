// TIFF through libtiff: tiled MIP files and plain (strip) images. OIIO's TIFF writer deflates
// serially (4096² 16-bit RGB: 11.7 s) and loading OIIO costs ~0.45 s a process; here tiles and
// strips are packed, predicted and deflated in parallel and written in order as raw chunks.
// The tags follow OIIO 2.4's tiffoutput.cpp so OIIO reads the file as one it wrote: one
// directory per level and no SubfileType (OIIO reads the directories of a "textureformat"
// TIFF as MIP levels), TIFF tags for the string attributes it maps, an Exif ColorSpace 1 for
// sRGB; attributes without a TIFF tag are dropped, as OIIO drops them.
#include "band_pipeline.h"
#include "io_internal.h"
#include "io_tiff_stream.h"
#include "io_tiff_writer.h"

#include <fmt/format.h>
#include <libdeflate.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tiffio.h>

#include <fcntl.h>
#include <strings.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstring>
#include <memory>
#include <optional>
#include <type_traits>

namespace parvo::detail {

namespace {

// libdeflate's level 1, not OIIO's 6 (zlib), as the scanline EXR writer: 3-5x the speed of
// level 6; 16-bit normals +0.9 % against OIIO's file, 16-bit marble +9 %, 8-bit normals +27 %,
// an 8192² RGB pyramid 3 % smaller (docs/pipelines.md has the table). zip:6 for archives.
static_assert(Codec{}.zip_level == 1);

}  // namespace

// "" is zip, as maketx's .tx: 157 MB instead of 269 MB for an 8192² RGB pyramid, in parallel.
Codec tiff_codec(const std::string& name) {
    if (name == "none") return {};
    if (name == "lzw") return {COMPRESSION_LZW};
    if (name.empty() || name == "zip" || name == "deflate") return {COMPRESSION_ADOBE_DEFLATE};
    if (name.size() == 5 && name.rfind("zip:", 0) == 0 && name[4] >= '1' && name[4] <= '9')
        return {COMPRESSION_ADOBE_DEFLATE, name[4] - '0'};
    throw UsageError("TIFF compression '" + name + "' is not one of: none, zip, zip:1 ... zip:9, deflate, lzw");
}

TiffFile::~TiffFile() {
    if (tif) TIFFCleanup(tif);
    if (fd >= 0) ::close(fd);
}

void TiffFile::fail(const char* what) const {
    const std::string why = err ? std::strerror(err) : !message.empty() ? message : "libtiff failed";
    throw Error(shown, fmt::format("{}: {}", what, why));
}

namespace {


int on_message(TIFF*, void* user, const char*, const char* fmt, va_list ap) {
    auto* f = static_cast<TiffFile*>(user);
    const int e = errno;  // before vsnprintf may touch it
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    f->message = buf;
    f->err = e;
    return 1;  // handled: libtiff's global handler (stderr) is not called
}

int on_warning(TIFF*, void*, const char*, const char*, va_list) { return 1; }

bool iequals(const std::string& a, const char* b) { return strcasecmp(a.c_str(), b) == 0; }

// The TIFF tag OIIO writes a string attribute into, or 0 (OIIO matches names case-blind).
ttag_t string_tag(const std::string& k) {
    static const std::pair<const char*, ttag_t> tags[] = {
        {"Artist", TIFFTAG_ARTIST},          {"Copyright", TIFFTAG_COPYRIGHT},
        {"DateTime", TIFFTAG_DATETIME},      {"DocumentName", TIFFTAG_DOCUMENTNAME},
        {"name", TIFFTAG_DOCUMENTNAME},      {"HostComputer", TIFFTAG_HOSTCOMPUTER},
        {"host", TIFFTAG_HOSTCOMPUTER},      {"ImageDescription", TIFFTAG_IMAGEDESCRIPTION},
        {"description", TIFFTAG_IMAGEDESCRIPTION}, {"Make", TIFFTAG_MAKE},
        {"Model", TIFFTAG_MODEL},            {"Software", TIFFTAG_SOFTWARE},
        {"textureformat", TIFFTAG_PIXAR_TEXTUREFORMAT}, {"wrapmodes", TIFFTAG_PIXAR_WRAPMODES}};
    for (const auto& [name, tag] : tags)
        if (iequals(k, name)) return tag;
    return 0;
}

bool floating(DataType t) { return t == DataType::half || t == DataType::float32 || t == DataType::float64; }

}  // namespace

// Half asked for (-d half) is stored as half: 16-bit IEEE floats, what OIIO writes when asked
// with "tiff:half", half the bytes of float. A type only inherited from the source widens to
// float, as OIIO's writer and maketx do by default.
DataType tiff_file_type(const ImageSpec& s, const TiledOptions& o) {
    if (o.type) return *o.type;
    const DataType t = s.original_type;
    return t == DataType::half ? DataType::float32 : t;
}

void set_tags(TiffFile& f, const ImageSpec& s, DataType type, const Codec& codec, const TiledOptions& o,
              const std::map<std::string, std::string>& attrs, bool windows, bool separate) {
    TIFF* t = f.tif;
    const int w = s.width, h = s.height, nc = s.channels;
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, uint32_t(w));
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, uint32_t(h));
    if (windows) {  // level 0: TIFF has no full-window origin, so the full size grows to cover it
        const int fw = s.display_window.width > 0 ? s.display_window.width : w;
        const int fh = s.display_window.height > 0 ? s.display_window.height : h;
        const int fx = s.display_window.x, fy = s.display_window.y;
        if (fw != w || fh != h || fx != 0 || fy != 0) {
            TIFFSetField(t, TIFFTAG_PIXAR_IMAGEFULLWIDTH, uint32_t(fw + fx));
            TIFFSetField(t, TIFFTAG_PIXAR_IMAGEFULLLENGTH, uint32_t(fh + fy));
        }
        if (s.data_window.x || s.data_window.y) {  // no negative positions in TIFF: clamped as OIIO does
            TIFFSetField(t, TIFFTAG_XPOSITION, std::max(0.f, float(s.data_window.x)));
            TIFFSetField(t, TIFFTAG_YPOSITION, std::max(0.f, float(s.data_window.y)));
        }
    }
    if (o.tile > 0) {
        TIFFSetField(t, TIFFTAG_TILEWIDTH, uint32_t(o.tile));
        TIFFSetField(t, TIFFTAG_TILELENGTH, uint32_t(o.height()));
    } else {
        TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, uint32_t(kStripRows));
    }
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, uint16_t(nc));
    TIFFSetField(t, TIFFTAG_ORIENTATION, uint16_t(ORIENTATION_TOPLEFT));
    const bool fp = floating(type);
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, uint16_t(8 * type_size(type)));
    TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, uint16_t(fp ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT));
    TIFFSetField(t, TIFFTAG_COMPRESSION, codec.compression);
    if (codec.compression != COMPRESSION_NONE && (fp || type_size(type) <= 2))
        TIFFSetField(t, TIFFTAG_PREDICTOR, uint16_t(fp ? PREDICTOR_FLOATINGPOINT : PREDICTOR_HORIZONTAL));
    TIFFSetField(t, TIFFTAG_PHOTOMETRIC, uint16_t(nc >= 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK));
    if (s.alpha_channel >= 0 || nc > 3) {
        const int base = nc >= 3 ? 3 : 1;
        std::vector<uint16_t> extra(std::size_t(std::max(0, nc - base)), EXTRASAMPLE_UNSPECIFIED);
        for (int c = base; c < nc; ++c)
            if (c == s.alpha_channel)
                extra[c - base] = s.alpha_premultiplied ? EXTRASAMPLE_ASSOCALPHA : EXTRASAMPLE_UNASSALPHA;
        TIFFSetField(t, TIFFTAG_EXTRASAMPLES, uint16_t(extra.size()), extra.data());
    }
    TIFFSetField(t, TIFFTAG_PLANARCONFIG, uint16_t(separate ? PLANARCONFIG_SEPARATE : PLANARCONFIG_CONTIG));
    set_attribute_tags(f, attrs);
}

void set_attribute_tags(TiffFile& f, const std::map<std::string, std::string>& attrs) {
    TIFF* t = f.tif;
    for (const auto& [k, v] : attrs) {
        if (const ttag_t tag = string_tag(k)) {
            TIFFSetField(t, tag, v.c_str());
        } else if (iequals(k, "ResolutionUnit")) {
            const bool in = iequals(v, "in") || iequals(v, "inch");
            if (in || iequals(v, "none") || iequals(v, "cm"))
                TIFFSetField(t, TIFFTAG_RESOLUTIONUNIT,
                             uint16_t(in ? RESUNIT_INCH : iequals(v, "cm") ? RESUNIT_CENTIMETER : RESUNIT_NONE));
        }
    }
    // The canonical names win over their aliases ("description", "name", "host").
    for (const char* k : {"ImageDescription", "DocumentName", "HostComputer"})
        if (auto it = attrs.find(k); it != attrs.end()) TIFFSetField(t, string_tag(k), it->second.c_str());
}

// Exif entries OIIO writes: ColorSpace 1 for sRGB and the "Exif:" strings libtiff knows as ASCII.
// They go in one Exif IFD that directory 0 points to (OIIO links the last of one per level).
void write_exif(TiffFile& f, const std::map<std::string, std::string>& attrs) {
    auto cs = attrs.find("oiio:ColorSpace");
    const bool srgb = cs != attrs.end() && iequals(cs->second, "sRGB");
    const bool any = std::any_of(attrs.begin(), attrs.end(), [](const auto& a) { return a.first.rfind("Exif:", 0) == 0; });
    if (!srgb && !any) return;
    f.run("cannot create the Exif directory", [&] { return TIFFCreateEXIFDirectory(f.tif) == 0; });
    std::vector<std::pair<ttag_t, std::string>> ascii;
    for (const auto& [k, v] : attrs)
        if (k.rfind("Exif:", 0) == 0 && k != "Exif:ColorSpace")
            if (const TIFFField* fi = TIFFFieldWithName(f.tif, k.c_str() + 5); fi && TIFFFieldDataType(fi) == TIFF_ASCII)
                ascii.emplace_back(TIFFFieldTag(fi), v);
    if (!srgb && ascii.empty()) return;  // OIIO writes no empty Exif IFD
    if (srgb) TIFFSetField(f.tif, EXIFTAG_COLORSPACE, uint16_t(1));
    for (const auto& [tag, v] : ascii) TIFFSetField(f.tif, tag, v.c_str());
    uint64_t at = 0;
    f.run("cannot write the Exif directory", [&] { return TIFFWriteCustomDirectory(f.tif, &at); });
    f.run("cannot reopen the first directory", [&] { return TIFFSetDirectory(f.tif, 0); });
    TIFFSetField(f.tif, TIFFTAG_EXIFIFD, at);
    f.run("cannot rewrite the first directory", [&] { return TIFFRewriteDirectory(f.tif); });
}

namespace {

// TIFF predictors, one tile row of `n` samples `nc` apart: horizontal differences of the
// samples (8/16-bit) or, for floats, of the bytes once split into planes, most significant
// first (libtiff's fpDiff).
template <class T> void horizontal_diff(unsigned char* row, std::size_t n, int nc) {
    T* s = reinterpret_cast<T*>(row);
    for (std::size_t i = n; i-- > std::size_t(nc);) s[i] = T(s[i] - s[i - nc]);
}

// TIFF's floating-point predictor (Adobe TN3): bytes split into planes, most significant
// first, then each byte less the one nc before it. The planes go to `tmp` and the difference
// back into `row` in one forward pass, es a constant: loops the compiler vectorizes.
template <std::size_t ES>
void float_diff(unsigned char* row, std::size_t n, int nc, unsigned char* tmp) {
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t b = 0; b < ES; ++b) tmp[(ES - b - 1) * n + i] = row[ES * i + b];
    const std::size_t k = std::size_t(nc);
    std::memcpy(row, tmp, k);
    for (std::size_t i = k; i < n * ES; ++i) row[i] = (unsigned char)(tmp[i] - tmp[i - k]);
}

void float_diff(unsigned char* row, std::size_t n, int nc, std::size_t es, unsigned char* tmp) {
    if (es == 2) float_diff<2>(row, n, nc, tmp);
    else if (es == 4) float_diff<4>(row, n, nc, tmp);
    else float_diff<8>(row, n, nc, tmp);
}

// Channel `plane` of `w` interleaved pixels (nc samples of es bytes each) into dst, packed.
void gather_plane(unsigned char* dst, const unsigned char* src, int w, int nc, std::size_t es) {
    const std::size_t step = es * nc;
    auto copy = [&](auto size) {
        for (int x = 0; x < w; ++x) std::memcpy(dst + x * size, src + x * step, size);
    };
    if (es == 1) copy(std::integral_constant<std::size_t, 1>());
    else if (es == 2) copy(std::integral_constant<std::size_t, 2>());
    else if (es == 4) copy(std::integral_constant<std::size_t, 4>());
    else copy(es);
}

}  // namespace

// Rows y0 .. y0 + th - 1 of `src` in the file type, `stride` bytes apart: the level's own
// rows, or those rows converted into `band` (half widened to float directly; other types as
// Image::converted converts them, a band at a time instead of a whole copy).
const unsigned char* band_rows(const TileCoder& k, const Image& src, int y0, int th, Bytes& band, std::size_t& stride) {
    stride = std::size_t(src.width()) * k.nc * k.es;
    if (k.from == k.type) return src.row<unsigned char>(y0);
    band.resize(stride * th);
    if (k.from == DataType::half && k.type == DataType::float32) {
        for (int y = 0; y < th; ++y) src.get_row(y0 + y, reinterpret_cast<float*>(band.data() + y * stride));
        return band.data();
    }
    Image part(src.width(), th, k.nc, k.from);
    std::memcpy(part.raw(), src.row<unsigned char>(y0), part.bytes());
    const Image conv = part.converted(k.type);
    std::memcpy(band.data(), conv.raw(), conv.bytes());
    return band.data();
}

namespace {

// Tile (tx, ty) of the band `rows` (from band_rows), channel `plane` alone if separate, padded
// with zeros to T×TH, predicted and deflated when zipping, appended to `out`.
void encode_tile(const TileCoder& k, const Image& src, const unsigned char* rows, std::size_t stride, int tx, int ty,
                 int plane, Deflater* d, Bytes& tile, Bytes& tmp, Bytes& out) {
    const int spp = k.spp();
    const std::size_t px = k.es * spp, row = px * k.T, n = std::size_t(k.T) * spp;
    const int x0 = tx * k.T, y0 = ty * k.TH, tw = std::min(k.T, src.width() - x0), th = std::min(k.TH, src.height() - y0);
    const std::size_t at = out.size();
    if (!d) out.resize(at + row * k.TH);  // uncompressed: packed straight into `out`
    else tile.resize(row * k.TH);
    unsigned char* base = d ? tile.data() : out.data() + at;
    if (k.predict() && floating(k.type)) tmp.resize(row);
    for (int y = 0; y < k.TH; ++y) {
        unsigned char* dst = base + y * row;
        const std::size_t have = y < th ? px * tw : 0;
        const unsigned char* from = rows + y * stride + k.es * k.nc * x0;
        if (have && k.separate) gather_plane(dst, from + k.es * plane, tw, k.nc, k.es);
        else if (have) std::memcpy(dst, from, have);
        std::memset(dst + have, 0, row - have);
        if (!k.predict()) continue;
        if (k.type == DataType::uint8) horizontal_diff<uint8_t>(dst, n, spp);
        else if (k.type == DataType::uint16) horizontal_diff<uint16_t>(dst, n, spp);
        else if (k.type != DataType::uint32) float_diff(dst, n, spp, k.es, tmp.data());
    }
    if (d) d->zlib_append(tile.data(), tile.size(), out);
}

// Buffers kept across levels: fresh ones per level cost page faults that outweighed the copying.
struct Buffers {
    struct Scratch {
        Bytes tile, tmp, band;
    };
    std::vector<Band> slots;  // bands in flight
    tbb::enumerable_thread_specific<Scratch> scratch;
    tbb::enumerable_thread_specific<Deflater> deflaters;
    explicit Buffers(int zip_level)
        : slots(band_slots()), deflaters(zip_level) {}
};

// One level's tiles: a band (a row of tiles, each tile's planes in turn) per pipeline item,
// encoded in parallel and written in that order (TIFF numbers tiles row-major, plane by plane).
void write_tiles(TiffFile& f, const TileCoder& k, const Image& src, Buffers& bufs) {
    const int ntx = (src.width() + k.T - 1) / k.T, nty = (src.height() + k.TH - 1) / k.TH, np = k.planes();
    const bool zip = k.codec.compression == COMPRESSION_ADOBE_DEFLATE;
    const std::size_t tile_bytes = std::size_t(k.T) * k.TH * k.nc * k.es;  // all planes of a tile
    auto number = [&](int ty, int i) { return uint32_t(i % np) * ntx * nty + uint32_t(ty) * ntx + uint32_t(i / np); };
    auto encode = [&](int ty, Band& b) {
        Buffers::Scratch& s = bufs.scratch.local();
        b.data.reserve(std::size_t(ntx) * (tile_bytes + tile_bytes / 64 + 64));  // room for a deflate bound
        std::size_t stride = 0;
        const unsigned char* rows = band_rows(k, src, ty * k.TH, std::min(k.TH, src.height() - ty * k.TH), s.band, stride);
        for (int i = 0; i < ntx * np; ++i) {
            encode_tile(k, src, rows, stride, i / np, ty, i % np, zip ? &bufs.deflaters.local() : nullptr, s.tile, s.tmp,
                        b.data);
            b.ends.push_back(b.data.size());
        }
    };
    auto put = [&](uint32_t tile, unsigned char* t, std::size_t n) {
        // LZW stays libtiff's (serial): it applies the predictor and codes the plain tile.
        f.run("cannot write a tile", [&] {
            return (k.codec.compression == COMPRESSION_LZW ? TIFFWriteEncodedTile(f.tif, tile, t, tmsize_t(n))
                                                           : TIFFWriteRawTile(f.tif, tile, t, tmsize_t(n))) >= 0;
        });
    };
    auto write = [&](int ty, Band& b) {  // libtiff may transform an LZW tile in place
        for (int i = 0; i < ntx * np; ++i) {
            const std::size_t from = i ? b.ends[i - 1] : 0;
            put(number(ty, i), b.data.data() + from, b.ends[i] - from);
        }
    };
    if (!zip) {  // packing is a copy: tile by tile in cache beats a pipeline's spinning threads
        Buffers::Scratch& s = bufs.scratch.local();
        Bytes& out = bufs.slots[0].data;
        for (int ty = 0; ty < nty; ++ty) {
            std::size_t stride = 0;
            const unsigned char* rows = band_rows(k, src, ty * k.TH, std::min(k.TH, src.height() - ty * k.TH), s.band, stride);
            for (int i = 0; i < ntx * np; ++i) {
                out.clear();
                encode_tile(k, src, rows, stride, i / np, ty, i % np, nullptr, s.tile, s.tmp, out);
                put(number(ty, i), out.data(), out.size());
            }
        }
        return;
    }
    run_bands(nty, bufs.slots, encode, write);
}

}  // namespace

// Predicts the `th` rows at `rows` (a strip's, packed) in place, as libtiff would per row.
void predict_rows(const TileCoder& k, unsigned char* rows, int w, int th, Bytes& tmp) {
    const std::size_t n = std::size_t(w) * k.nc, row = n * k.es;
    if (floating(k.type)) tmp.resize(row);
    for (int y = 0; y < th; ++y) {
        unsigned char* r = rows + y * row;
        if (k.type == DataType::uint8) horizontal_diff<uint8_t>(r, n, k.nc);
        else if (k.type == DataType::uint16) horizontal_diff<uint16_t>(r, n, k.nc);
        else if (k.type != DataType::uint32) float_diff(r, n, k.nc, k.es, tmp.data());
    }
}

void open_tiff(TiffFile& f, const std::string& file, bool big) {
    f.run("cannot open for writing", [&] {
        f.fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        f.err = errno;
        return f.fd >= 0;
    });
    const std::unique_ptr<TIFFOpenOptions, void (*)(TIFFOpenOptions*)> opts(TIFFOpenOptionsAlloc(), TIFFOpenOptionsFree);
    TIFFOpenOptionsSetErrorHandlerExtR(opts.get(), on_message, &f);
    TIFFOpenOptionsSetWarningHandlerExtR(opts.get(), on_warning, &f);
    f.run("cannot start the TIFF file",
          [&] { return (f.tif = TIFFFdOpenExt(f.fd, file.c_str(), big ? "w8" : "w", opts.get())) != nullptr; });
}

void close_tiff(TiffFile& f) {
    f.run("cannot finish the file", [&] { return TIFFFlush(f.tif); });
    TIFFCleanup(f.tif);  // frees; the descriptor is ours to close, so a failing close is seen
    f.tif = nullptr;
    f.run("cannot close the file", [&] {
        const int r = ::close(f.fd);
        f.fd = -1;
        f.err = errno;
        return r == 0;
    });
}

// A directory goes before its pixels, as OIIO's writer puts it: a file cut short then loses
// pixels, which every reader notices, not the tail of a tag it may shrug off. But a MIP file's
// first directory goes after its tiles (libtiff's default): the streamed writer learns the hints
// in its ImageDescription only there, and libtiff 4.5 rewrites a checkpointed directory in place,
// over the tiles, when its values grew. A file cut before that directory has none (rejected).
bool after_tiles(std::size_t level, bool tiled) { return tiled && level == 0; }

void write_tiff_levels(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                       const Attributes& attrs, const TiledOptions& o, bool first_is_level0, bool tiled) {
    const Codec codec = tiff_codec(o.compression);
    if (o.tile < 16 || o.tile % 16 != 0 || o.height() % 16 != 0)  // strips: io_tiff_strips.cpp
        throw UsageError(fmt::format("{}: TIFF tiles are multiples of 16 pixels a side, not {}x{}", shown, o.tile, o.height()));
    // Classic TIFF offsets are 32-bit: BigTIFF when the uncompressed pixels come near 4 GiB
    // (OIIO decides by level 0 alone, and a long chain past 4 GiB then fails).
    std::size_t total = 0;
    for (const Image* lv : levels) total += std::size_t(lv->width()) * lv->height() * lv->channels() * type_size(tiff_file_type(lv->spec(), o));
    TiffFile f;
    f.shown = shown;
    open_tiff(f, file, tiff_big(total));
    Buffers bufs(codec.zip_level);
    const auto planar = attrs.find("planarconfig");  // "separate": PRMan's (mkmip --prman)
    const bool separate = tiled && planar != attrs.end() && iequals(planar->second, "separate");
    for (std::size_t i = 0; i < levels.size(); ++i) {
        const Image& lv = *levels[i];
        const DataType type = tiff_file_type(lv.spec(), o);
        set_tags(f, lv.spec(), type, codec, o, attrs, i == 0 && first_is_level0, separate);
        if (!after_tiles(i, tiled)) f.run("cannot write a directory", [&] { return TIFFCheckpointDirectory(f.tif); });
        const TileCoder k{o.tile, lv.channels(), type_size(type), type, codec, lv.storage(), o.height(), separate};
        write_tiles(f, k, lv, bufs);
        f.run("cannot write a level's directory", [&] { return TIFFWriteDirectory(f.tif); });
    }
    write_exif(f, attrs);
    close_tiff(f);
}


// TiffLevels: the steps of write_tiff_levels, one call each, for the streamed MIP writer.
struct TiffLevels::Impl {
    TiffFile f;
    Codec codec;
    TiledOptions o;
    std::optional<TileCoder> k;
    Buffers bufs;
    std::size_t level = 0;  // begun so far
    Impl(const TiledOptions& opt) : codec(tiff_codec(opt.compression)), o(opt), bufs(codec.zip_level) {}
};

TiffLevels::TiffLevels(const std::string& file, const std::string& shown, const TiledOptions& o, bool big)
    : impl_(std::make_unique<Impl>(o)) {
    if (o.tile < 16 || o.tile % 16 != 0 || o.height() % 16 != 0)
        throw UsageError(fmt::format("{}: TIFF tiles are multiples of 16 pixels a side, not {}x{}", shown, o.tile, o.height()));
    if (impl_->codec.compression == COMPRESSION_LZW) throw UsageError(shown + ": LZW tiles are coded by libtiff in order");
    impl_->f.shown = shown;
    open_tiff(impl_->f, file, big);
}
TiffLevels::~TiffLevels() = default;

DataType TiffLevels::type_of(const ImageSpec& s, const TiledOptions& o) { return tiff_file_type(s, o); }

void TiffLevels::begin(const ImageSpec& s, DataType storage, const Attributes& attrs, bool windows) {
    Impl& m = *impl_;
    const DataType type = tiff_file_type(s, m.o);
    set_tags(m.f, s, type, m.codec, m.o, attrs, windows, false);  // separate planes are not streamed (mip_file_stream_blocker)
    if (!after_tiles(m.level++, true)) m.f.run("cannot write a directory", [&] { return TIFFCheckpointDirectory(m.f.tif); });
    m.k = TileCoder{m.o.tile, s.channels, type_size(type), type, m.codec, storage, m.o.height()};
}

void TiffLevels::encode_row(const Image& band, Band& out) {
    Impl& m = *impl_;
    const int ntx = (band.width() + m.k->T - 1) / m.k->T;
    const bool zip = m.codec.compression == COMPRESSION_ADOBE_DEFLATE;
    std::vector<Bytes> tiles(static_cast<std::size_t>(ntx));
    Bytes converted;
    std::size_t stride = 0;
    const unsigned char* rows = band_rows(*m.k, band, 0, band.height(), converted, stride);
    tbb::parallel_for(0, ntx, [&](int tx) {
        Buffers::Scratch& s = m.bufs.scratch.local();
        encode_tile(*m.k, band, rows, stride, tx, 0, 0, zip ? &m.bufs.deflaters.local() : nullptr, s.tile, s.tmp,
                    tiles[std::size_t(tx)]);
    });
    for (const Bytes& t : tiles) {
        out.data.insert(out.data.end(), t.begin(), t.end());
        out.ends.push_back(out.data.size());
    }
}

void TiffLevels::write_tile(uint32_t index, unsigned char* data, std::size_t n) {
    impl_->f.run("cannot write a tile", [&] { return TIFFWriteRawTile(impl_->f.tif, index, data, tmsize_t(n)) >= 0; });
}

void TiffLevels::end_level(const Attributes* late) {
    if (late) set_attribute_tags(impl_->f, *late);
    impl_->f.run("cannot write a level's directory", [&] { return TIFFWriteDirectory(impl_->f.tif); });
}

void TiffLevels::finish(const Attributes& attrs) {
    write_exif(impl_->f, attrs);
    close_tiff(impl_->f);
}

bool tiff_big(std::size_t file_bytes) { return file_bytes > (4000ull << 20); }
}  // namespace parvo::detail

namespace parvo {

void write_tiled_tiff(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                      const Attributes& attrs, const TiledOptions& o, bool first_is_level0) {
    detail::write_tiff_levels(file, shown, levels, attrs, o, first_is_level0, true);
}

}  // namespace parvo
