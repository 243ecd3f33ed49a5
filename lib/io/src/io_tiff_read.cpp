// TIFF read through libtiff without OpenImageIO: loading OIIO costs ~0.8 s a process and its
// reader decodes strips one after another (a 4096² 16-bit zip file took 0.7 s). Here every strip
// or tile is decoded on the TBB pool, each thread with its own libtiff handle (libtiff handles
// are not thread-safe) reading the shared descriptor with pread. libtiff decodes straight into
// the image's rows (contiguous strips) or into a per-thread buffer (tiles, separate planes);
// libtiff inflates whole strips and tiles with libdeflate already (perf, 4096² 16-bit zip: 70%
// of the decoding in libdeflate, 21% in libtiff's predictor), so raw chunks and our own inflate
// would save little; decoding in parallel is what pays.
//
// Only what OIIO 2.4's tiffinput.cpp reads plainly is taken: 8/16/32-bit unsigned and 16/32/64-bit
// float samples, MINISBLACK or RGB, contiguous or separate planes, no compression, LZW, deflate or
// PackBits with any predictor libtiff applies, top-left orientation, and only tags whose meaning
// here is known (anything else, an ICC profile or XMP say, may become metadata in OIIO).
// Everything else, and any directory libtiff will not open, is declined (nullopt): OIIO reads it
// as before, so its errors and metadata stay the reference. tests/unit/tiff_read_test.cpp
// compares the two on every variant.
#include "io_internal.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>
#include <tbb/parallel_for.h>
#include <tiffio.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <fcntl.h>
#include <memory>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

namespace parvo::detail {

namespace {

using Bytes = std::vector<unsigned char, NoFill<unsigned char>>;

// One libtiff handle over the file's descriptor, with its own position (pread, so handles on
// other threads never disturb it) and its last libtiff message (libtiff never prints).
struct Handle {
    int fd = -1;
    uint64_t size = 0, pos = 0;
    std::string name, message;  // the file as shown; libtiff's last message
    TIFF* tif = nullptr;
    Bytes scratch;  // a tile, or one plane of a strip
    Handle() = default;
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() {
        if (tif) TIFFClose(tif);  // the descriptor is the caller's (on_close leaves it)
    }
};

tmsize_t on_read(thandle_t user, void* buf, tmsize_t n) {
    auto* h = static_cast<Handle*>(user);
    std::size_t got = 0;
    while (n > 0 && got < std::size_t(n)) {
        const ssize_t r = ::pread(h->fd, static_cast<char*>(buf) + got, std::size_t(n) - got, off_t(h->pos + got));
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) break;
        got += std::size_t(r);
    }
    h->pos += got;
    return tmsize_t(got);
}
tmsize_t on_write(thandle_t, void*, tmsize_t) { return -1; }
toff_t on_seek(thandle_t user, toff_t off, int whence) {
    auto* h = static_cast<Handle*>(user);
    const uint64_t base = whence == SEEK_CUR ? h->pos : whence == SEEK_END ? h->size : 0;
    return h->pos = base + off;  // unsigned: a negative relative offset arrives wrapped
}
int on_close(thandle_t) { return 0; }
toff_t on_size(thandle_t user) { return static_cast<Handle*>(user)->size; }
int on_map(thandle_t, void**, toff_t*) { return 0; }
void on_unmap(thandle_t, void*, toff_t) {}

int on_error(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
    char buf[400];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    auto* h = static_cast<Handle*>(user);
    const bool named = module && *module && h->name != module;  // some codecs pass the file's name
    h->message = printable(named ? fmt::format("{}: {}", module, buf) : buf, 300);
    return 1;  // handled: libtiff's global handler (stderr) is not called
}
int on_warning(TIFF*, void*, const char*, const char*, va_list) { return 1; }

// A handle on directory `dir`, or null when libtiff cannot open it. No single libtiff
// allocation may exceed `cap` bytes.
std::unique_ptr<Handle> open_handle(int fd, uint64_t size, const std::string& shown, tdir_t dir, std::size_t cap) {
    auto h = std::make_unique<Handle>();
    h->fd = fd, h->size = size, h->name = shown;
    const std::unique_ptr<TIFFOpenOptions, void (*)(TIFFOpenOptions*)> o(TIFFOpenOptionsAlloc(), TIFFOpenOptionsFree);
    if (!o) return nullptr;
    TIFFOpenOptionsSetErrorHandlerExtR(o.get(), on_error, h.get());
    TIFFOpenOptionsSetWarningHandlerExtR(o.get(), on_warning, h.get());
    TIFFOpenOptionsSetMaxSingleMemAlloc(o.get(), tmsize_t(std::min<std::size_t>(cap, std::size_t(PTRDIFF_MAX))));
    h->tif = TIFFClientOpenExt(shown.c_str(), "rm", h.get(), on_read, on_write, on_seek, on_close, on_size, on_map,
                               on_unmap, o.get());
    if (!h->tif || (dir > 0 && !TIFFSetDirectory(h->tif, dir))) return nullptr;
    return h;
}

// One IFD entry as stored: libtiff keeps no list of the tags it skipped or took as unknown.
struct Entry {
    uint16_t tag = 0, type = 0;
    uint64_t count = 0;
    unsigned char value[8] = {};
};

uint16_t get16(const unsigned char* p, bool swap) {
    uint16_t v;
    std::memcpy(&v, p, 2);
    return swap ? uint16_t(v >> 8 | v << 8) : v;
}

// The entries of the IFD at `at`, or nullopt if it cannot be read (libtiff then fails too).
std::optional<std::vector<Entry>> raw_entries(const Handle& h, uint64_t at) {
    const bool big = TIFFIsBigTIFF(h.tif), swap = TIFFIsByteSwapped(h.tif);
    const std::size_t head = big ? 8 : 2, size = big ? 20 : 12;
    unsigned char c[8] = {};
    if (at > h.size || ::pread(h.fd, c, head, off_t(at)) != ssize_t(head)) return std::nullopt;
    uint64_t n = get16(c, swap);
    if (big) {
        std::memcpy(&n, c, 8);
        if (swap) n = __builtin_bswap64(n);
    }
    if (n == 0 || n > 4096) return std::nullopt;
    std::vector<unsigned char> raw(std::size_t(n) * size);
    if (::pread(h.fd, raw.data(), raw.size(), off_t(at + head)) != ssize_t(raw.size())) return std::nullopt;
    std::vector<Entry> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        const unsigned char* e = &raw[i * size];
        out[i].tag = get16(e, swap), out[i].type = get16(e + 2, swap);
        std::memcpy(out[i].value, e + (big ? 12 : 8), big ? 8 : 4);
    }
    return out;
}

// Tags whose effect on OIIO's spec is known and reproduced here (tiffinput.cpp readspec).
bool known_tag(uint16_t t) {
    static constexpr uint16_t tags[] = {254, 256, 257, 258, 259, 262, 266, 269, 270, 271, 272, 273, 274, 277, 278,
                                        279, 282, 283, 284, 285, 286, 287, 296, 297, 305, 306, 315, 316, 317, 322,
                                        323, 324, 325, 338, 339, 33300, 33301, 33302, 33303, 33304, 33305, 33306,
                                        33432, 34665};
    return std::binary_search(std::begin(tags), std::end(tags), t);
}

// What decoding and the spec need from one directory.
struct Layout {
    int width = 0, height = 0, nc = 0;
    DataType type = DataType::uint8;
    uint16_t compression = 0, planar = 0, photometric = 0;
    bool tiled = false, separate = false, texture = false;
    uint32_t rows = 0, tw = 0, th = 0;  // rows per strip (at most the height); tile size
    std::vector<uint16_t> extra;        // ExtraSamples
    bool same_kind(const Layout& o) const {
        return nc == o.nc && type == o.type && compression == o.compression && planar == o.planar &&
               photometric == o.photometric && tiled == o.tiled && extra == o.extra;
    }
};

std::optional<DataType> sample_type(uint16_t format, uint16_t bits) {
    if (format == SAMPLEFORMAT_UINT && bits == 8) return DataType::uint8;
    if (format == SAMPLEFORMAT_UINT && bits == 16) return DataType::uint16;
    if (format == SAMPLEFORMAT_UINT && bits == 32) return DataType::uint32;
    if (format == SAMPLEFORMAT_IEEEFP && bits == 16) return DataType::half;
    if (format == SAMPLEFORMAT_IEEEFP && bits == 32) return DataType::float32;
    if (format == SAMPLEFORMAT_IEEEFP && bits == 64) return DataType::float64;
    return std::nullopt;  // signed (OIIO widens it), 1/4/12/24-bit, void
}

// Strips or tiles: sizes libtiff computes must be the plain products this reader assumes.
bool chunk_geometry(TIFF* t, Layout& L) {
    const uint64_t es = type_size(L.type), spp = L.separate ? 1 : uint64_t(L.nc);
    L.tiled = TIFFIsTiled(t);
    if (L.tiled) {
        if (!TIFFGetField(t, TIFFTAG_TILEWIDTH, &L.tw) || !TIFFGetField(t, TIFFTAG_TILELENGTH, &L.th)) return false;
        return L.tw > 0 && L.th > 0 && L.tw <= 65536 && L.th <= 65536 &&
               uint64_t(TIFFTileSize64(t)) == uint64_t(L.tw) * L.th * spp * es;
    }
    uint32_t rps = 0;
    TIFFGetFieldDefaulted(t, TIFFTAG_ROWSPERSTRIP, &rps);
    L.rows = std::min<uint32_t>(rps ? rps : 1, uint32_t(L.height));
    return uint64_t(TIFFVStripSize64(t, L.rows)) == uint64_t(L.rows) * L.width * spp * es;
}

// The directory `h` is on, if it is a kind this reader takes.
std::optional<Layout> layout_of(const Handle& h) {
    TIFF* t = h.tif;
    const auto entries = raw_entries(h, TIFFCurrentDirOffset(t));
    if (!entries) return std::nullopt;
    for (const Entry& e : *entries)
        if (!known_tag(e.tag)) return std::nullopt;
    uint32_t w = 0, ht = 0;
    uint16_t spp = 1, bits = 0, format = 1, comp = 1, planar = 1, orient = 1, fill = 1, pred = 1, photo = 0;
    if (!TIFFGetField(t, TIFFTAG_IMAGEWIDTH, &w) || !TIFFGetField(t, TIFFTAG_IMAGELENGTH, &ht) ||
        !TIFFGetField(t, TIFFTAG_BITSPERSAMPLE, &bits) || !TIFFGetField(t, TIFFTAG_PHOTOMETRIC, &photo))
        return std::nullopt;
    TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLEFORMAT, &format);
    TIFFGetFieldDefaulted(t, TIFFTAG_COMPRESSION, &comp);
    TIFFGetFieldDefaulted(t, TIFFTAG_PLANARCONFIG, &planar);
    TIFFGetFieldDefaulted(t, TIFFTAG_ORIENTATION, &orient);
    TIFFGetFieldDefaulted(t, TIFFTAG_FILLORDER, &fill);
    if (!TIFFGetField(t, TIFFTAG_PREDICTOR, &pred)) pred = PREDICTOR_NONE;  // codecs without one
    const auto type = sample_type(format, bits);
    if (!type || w == 0 || ht == 0 || w > INT32_MAX || ht > INT32_MAX || spp == 0) return std::nullopt;
    if (photo != PHOTOMETRIC_MINISBLACK && !(photo == PHOTOMETRIC_RGB && spp >= 3)) return std::nullopt;
    if (comp != COMPRESSION_NONE && comp != COMPRESSION_LZW && comp != COMPRESSION_ADOBE_DEFLATE &&
        comp != COMPRESSION_DEFLATE && comp != COMPRESSION_PACKBITS)
        return std::nullopt;
    if (pred != PREDICTOR_NONE && pred != PREDICTOR_HORIZONTAL &&
        !(pred == PREDICTOR_FLOATINGPOINT && format == SAMPLEFORMAT_IEEEFP))
        return std::nullopt;
    if (orient != ORIENTATION_TOPLEFT || fill != FILLORDER_MSB2LSB || (planar != 1 && planar != 2)) return std::nullopt;
    // OIIO 2.4 reads one-row 64-bit float TIFFs as zeros; parvo refuses them on its path (oiio_read.cpp).
    if (*type == DataType::float64 && ht == 1) return std::nullopt;
    Layout L;
    L.width = int(w), L.height = int(ht), L.nc = spp, L.type = *type;
    L.compression = comp, L.planar = planar, L.photometric = photo;
    L.separate = planar == PLANARCONFIG_SEPARATE && spp > 1;
    uint16_t n = 0;
    const uint16_t* info = nullptr;
    if (TIFFGetField(t, TIFFTAG_EXTRASAMPLES, &n, &info) && info) L.extra.assign(info, info + n);
    const char* tf = nullptr;
    L.texture = TIFFGetField(t, TIFFTAG_PIXAR_TEXTUREFORMAT, &tf) && tf;
    if (L.texture && std::strcmp(tf, "Shadow") == 0) return std::nullopt;  // OIIO renames every channel "z"
    if (!chunk_geometry(t, L)) return std::nullopt;
    return L;
}

// OIIO's channel names and alpha: R, G, B, A, channel4, ... (one channel: Y) and then the
// ExtraSamples tag (readspec); "oiio:UnassociatedAlpha" keeps the alpha as stored.
void name_channels(const Layout& L, ImageSpec& s) {
    static const char* rgba[] = {"R", "G", "B", "A"};
    s.channel_names.clear();
    for (int c = 0; c < L.nc; ++c) s.channel_names.push_back(L.nc == 1 ? "Y" : c < 4 ? rgba[c] : fmt::format("channel{}", c));
    int alpha = L.nc >= 4 ? 3 : -1;
    bool unassociated = false;
    const int colour = L.photometric == PHOTOMETRIC_MINISBLACK ? 1 : 3;
    for (int i = 0, c = colour; i < int(L.extra.size()) && c < L.nc; ++i, ++c) {
        if (L.extra[i] == EXTRASAMPLE_ASSOCALPHA || L.extra[i] == EXTRASAMPLE_UNASSALPHA) {
            alpha = c;
            unassociated = unassociated || L.extra[i] == EXTRASAMPLE_UNASSALPHA;
        } else if (alpha == c) {
            s.channel_names[c] = fmt::format("channel{}", c);
            alpha = -1;
        }
    }
    if (!L.extra.empty() && alpha >= 0) {
        s.channel_names[alpha].assign(1, 'A');  // assign(): GCC 12 warns falsely on = "A"
        if (L.nc == 2 && alpha == 1) s.channel_names[0].assign(1, 'Y');
    }
    s.alpha_channel = alpha;
    s.alpha_premultiplied = !unassociated;
}

// The Exif IFD's meaning for OIIO: "oiio:ColorSpace" sRGB unless its ColorSpace is 0xffff.
// Only an IFD holding ColorSpace alone (what OIIO and parvo write) is taken: other Exif entries
// become metadata in OIIO.
std::optional<bool> exif_srgb(const Handle& h) {
    uint64_t at = 0;
    if (!TIFFGetField(h.tif, TIFFTAG_EXIFIFD, &at)) return false;
    const auto e = raw_entries(h, at);
    if (!e || e->size() != 1 || (*e)[0].tag != EXIFTAG_COLORSPACE || (*e)[0].type != TIFF_SHORT) return std::nullopt;
    return get16((*e)[0].value, TIFFIsByteSwapped(h.tif)) != 0xffff;
}

// The spec OIIO gives for the directory `h` is on, read as its first level or subimage.
bool describe(const Handle& h, const Layout& L, ImageSpec& s) {
    TIFF* t = h.tif;
    s.width = L.width, s.height = L.height, s.channels = L.nc;
    s.original_type = L.type;
    name_channels(L, s);
    if (!tiff_windows(t, s)) return false;
    static const std::pair<ttag_t, const char*> strings[] = {
        {TIFFTAG_IMAGEDESCRIPTION, "ImageDescription"}, {TIFFTAG_MAKE, "Make"}, {TIFFTAG_MODEL, "Model"},
        {TIFFTAG_SOFTWARE, "Software"}, {TIFFTAG_ARTIST, "Artist"}, {TIFFTAG_COPYRIGHT, "Copyright"},
        {TIFFTAG_DATETIME, "DateTime"}, {TIFFTAG_DOCUMENTNAME, "DocumentName"}, {TIFFTAG_PAGENAME, "tiff:PageName"},
        {TIFFTAG_HOSTCOMPUTER, "HostComputer"}, {TIFFTAG_PIXAR_TEXTUREFORMAT, "textureformat"},
        {TIFFTAG_PIXAR_WRAPMODES, "wrapmodes"}};
    auto& md = s.metadata;
    for (const auto& [tag, name] : strings) {
        const char* v = nullptr;
        if (TIFFGetField(t, tag, &v) && v && *v) md[name] = std::string(v, strnlen(v, 64 * 1024));
    }
    md["planarconfig"] = L.planar == PLANARCONFIG_SEPARATE ? "separate" : "contig";
    md["compression"] = L.compression == COMPRESSION_NONE ? "none" : L.compression == COMPRESSION_LZW ? "lzw"
                        : L.compression == COMPRESSION_PACKBITS ? "packbits" : "zip";
    uint16_t unit = 0;
    if (TIFFGetField(t, TIFFTAG_RESOLUTIONUNIT, &unit) && unit >= RESUNIT_NONE && unit <= RESUNIT_CENTIMETER)
        md["ResolutionUnit"] = unit == RESUNIT_NONE ? "none" : unit == RESUNIT_INCH ? "in" : "cm";
    const auto srgb = exif_srgb(h);
    if (!srgb) return false;
    if (*srgb) md["oiio:ColorSpace"] = "sRGB";
    description_hints(md, L.tiled);
    const auto cs = md.find("oiio:ColorSpace");
    s.colorspace = colorspace_from_name(cs == md.end() ? "" : cs->second, L.type, "tiff");
    return true;
}

// The directory a read names and its spec as OIIO gives it. A "textureformat" file's
// directories are MIP levels of subimage 0 (a level keeps level 0's names and metadata, its own
// size and windows); otherwise they are subimages.
struct Selected {
    Layout L;
    ImageSpec spec;
    tdir_t dir = 0;
    int dirs = 1;
};

std::optional<Selected> select(Handle& h, const ReadOptions& opt) {
    const auto L0 = layout_of(h);
    Selected s;
    if (!L0 || !describe(h, *L0, s.spec)) return std::nullopt;
    s.L = *L0;
    s.dirs = TIFFNumberOfDirectories(h.tif);
    const int want = L0->texture ? opt.miplevel : opt.subimage;
    if ((L0->texture ? opt.subimage : opt.miplevel) != 0 || want < 0 || want >= s.dirs || want >= 64)
        return std::nullopt;
    if (want == 0) return s;
    s.dir = tdir_t(want);
    if (!TIFFSetDirectory(h.tif, s.dir)) return std::nullopt;
    const auto L = layout_of(h);
    if (!L || (L0->texture ? !L->same_kind(*L0) : L->texture)) return std::nullopt;
    s.L = *L;
    if (!L0->texture) {
        s.spec = ImageSpec{};
        return describe(h, *L, s.spec) ? std::optional<Selected>(s) : std::nullopt;
    }
    s.spec.width = L->width, s.spec.height = L->height;
    return tiff_windows(h.tif, s.spec) ? std::optional<Selected>(s) : std::nullopt;
}

// An open file: its descriptor and size, and a libtiff handle on its first directory.
struct Source {
    int fd = -1;
    uint64_t size = 0;
    std::unique_ptr<Handle> first;
    Source(const std::string& path, const std::string& shown, std::size_t cap) {
        fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        struct stat st{};
        if (fd < 0 || ::fstat(fd, &st) != 0) return;
        size = uint64_t(st.st_size);
        first = open_handle(fd, size, shown, 0, cap);
    }
    ~Source() {
        first.reset();
        if (fd >= 0) ::close(fd);
    }
    Source(const Source&) = delete;
    Source& operator=(const Source&) = delete;
};

// OIIO's own check (open_oiio), with its message: the pixels in the type they are kept in.
void require_pixels(const std::string& shown, const ImageSpec& s, DataType st, std::size_t cap) {
    require_memory(shown, double(s.width) * s.height * s.channels * type_size(st), cap,
                   fmt::format("{}x{} with {} channels", s.width, s.height, s.channels));
}

// Every strip or tile lies inside the file: a truncated file fails here, before decoding and
// with a reason. False for a chunk with no bytes (sparse files are OIIO's to read).
bool chunks_in_file(TIFF* t, const Layout& L, uint64_t size, const std::string& shown) {
    const uint32_t n = L.tiled ? TIFFNumberOfTiles(t) : TIFFNumberOfStrips(t);
    for (uint32_t i = 0; i < n; ++i) {
        int err = 0;
        const uint64_t at = TIFFGetStrileOffsetWithErr(t, i, &err), bytes = TIFFGetStrileByteCountWithErr(t, i, &err);
        if (err || bytes == 0) return false;
        if (at > size || bytes > size - at)
            throw Error(shown, fmt::format("truncated or damaged TIFF: {} {} claims {} bytes at byte {}, past the end "
                                           "of the file ({} bytes)", L.tiled ? "tile" : "strip", i, bytes, at, size));
    }
    return true;
}

[[noreturn]] void undecodable(const Handle& h, const Layout& L, uint32_t chunk, const std::string& shown) {
    throw Error(shown, fmt::format("cannot decode {} {}: {}", L.tiled ? "tile" : "strip", chunk,
                                   h.message.empty() ? "libtiff failed" : h.message));
}

// Samples of one plane (n pixels, ES bytes each) into channel `c` of interleaved pixels.
template <std::size_t ES> void scatter(const unsigned char* in, std::size_t n, int c, int nc, unsigned char* out) {
    for (std::size_t i = 0; i < n; ++i) std::memcpy(out + (i * nc + c) * ES, in + i * ES, ES);
}

void scatter(std::size_t es, const unsigned char* in, std::size_t n, int c, int nc, unsigned char* out) {
    switch (es) {
        case 1: return scatter<1>(in, n, c, nc, out);
        case 2: return scatter<2>(in, n, c, nc, out);
        case 4: return scatter<4>(in, n, c, nc, out);
        default: return scatter<8>(in, n, c, nc, out);
    }
}

// Rows of the image being decoded: `base` holds rows from `ybase` on (a band when streaming).
struct Rows {
    unsigned char* base;
    std::size_t bytes;  // per row
    int ybase = 0;
    unsigned char* row(int y) const { return base + std::size_t(y - ybase) * bytes; }
};

// Strip `i` (each plane's, for separate planes) into its rows.
void decode_strip(Handle& h, const Layout& L, uint32_t i, const Rows& img, const std::string& shown) {
    const int y0 = int(i * L.rows), rows = std::min<int>(int(L.rows), L.height - y0);
    unsigned char* dst = img.row(y0);
    if (!L.separate) {
        const tmsize_t n = tmsize_t(img.bytes * rows);
        if (TIFFReadEncodedStrip(h.tif, i, dst, n) != n) undecodable(h, L, i, shown);
        return;
    }
    const std::size_t es = type_size(L.type), pixels = std::size_t(L.width) * rows;
    const uint32_t per_plane = (uint32_t(L.height) + L.rows - 1) / L.rows;
    h.scratch.resize(pixels * es);
    for (int c = 0; c < L.nc; ++c) {
        const uint32_t s = uint32_t(c) * per_plane + i;
        if (TIFFReadEncodedStrip(h.tif, s, h.scratch.data(), tmsize_t(pixels * es)) != tmsize_t(pixels * es))
            undecodable(h, L, s, shown);
        scatter(es, h.scratch.data(), pixels, c, L.nc, dst);
    }
}

// Tile `i` (each plane's, for separate planes) into its part of `img`; edge tiles are cropped.
void decode_tile(Handle& h, const Layout& L, uint32_t i, const Rows& img, const std::string& shown) {
    const uint32_t across = (uint32_t(L.width) + L.tw - 1) / L.tw;
    const uint32_t per_plane = across * ((uint32_t(L.height) + L.th - 1) / L.th);
    const int x0 = int(i % across * L.tw), y0 = int(i / across * L.th);
    const int w = std::min<int>(int(L.tw), L.width - x0), rows = std::min<int>(int(L.th), L.height - y0);
    const std::size_t es = type_size(L.type), px = es * L.nc;
    const std::size_t in_px = L.separate ? es : px, tile = std::size_t(L.tw) * L.th * in_px;
    h.scratch.resize(tile);
    for (int c = 0; c < (L.separate ? L.nc : 1); ++c) {
        const uint32_t t = uint32_t(c) * per_plane + i;
        if (TIFFReadEncodedTile(h.tif, t, h.scratch.data(), tmsize_t(tile)) != tmsize_t(tile)) undecodable(h, L, t, shown);
        for (int y = 0; y < rows; ++y) {
            const unsigned char* in = h.scratch.data() + std::size_t(y) * L.tw * in_px;
            unsigned char* out = img.row(y0 + y) + std::size_t(x0) * px;
            if (L.separate) scatter(es, in, std::size_t(w), c, L.nc, out);
            else std::memcpy(out, in, std::size_t(w) * px);
        }
    }
}

using Handles = tbb::enumerable_thread_specific<std::unique_ptr<Handle>>;

// Chunks [first, last) in parallel: one libtiff handle per worker thread, kept in `handles`.
void decode_chunks(const Source& src, const Selected& sel, Handles& handles, uint32_t first, uint32_t last,
                   const Rows& img, const std::string& shown, std::size_t cap) {
    const Layout& L = sel.L;
    const auto decode = [&](Handle& h, uint32_t i) {
        if (L.tiled) decode_tile(h, L, i, img, shown);
        else decode_strip(h, L, i, img, shown);
    };
    tbb::parallel_for(tbb::blocked_range<uint32_t>(first, last), [&](const tbb::blocked_range<uint32_t>& r) {
        std::unique_ptr<Handle>& h = handles.local();
        if (!h) h = open_handle(src.fd, src.size, shown, sel.dir, cap);
        if (!h) throw Error(shown, "libtiff could not open it a second time");
        for (uint32_t i = r.begin(); i != r.end(); ++i) decode(*h, i);
    });
}

uint32_t tiles_across(const Layout& L) { return uint32_t((uint64_t(L.width) + L.tw - 1) / L.tw); }

// Every chunk, in parallel (the caller's handle, `src.first`, serves one thread).
void decode_all(Source& src, const Selected& sel, Image& img, const std::string& shown, std::size_t cap) {
    const Layout& L = sel.L;
    const uint32_t n = L.tiled ? tiles_across(L) * uint32_t((uint64_t(L.height) + L.th - 1) / L.th)
                               : (uint32_t(L.height) + L.rows - 1) / L.rows;
    Handles handles;
    handles.local() = std::move(src.first);
    decode_chunks(src, sel, handles, 0, n, Rows{static_cast<unsigned char*>(img.raw()), img.row_bytes()}, shown, cap);
}

// The file a band at a time (RowReader): several strips a band, so they decode in parallel, or
// one row of tiles.
class TiffBands : public BandSource {
public:
    TiffBands(std::unique_ptr<Source> src, Selected sel, std::string shown, std::size_t cap)
        : src_(std::move(src)), sel_(std::move(sel)), shown_(std::move(shown)), cap_(cap) {
        const Layout& L = sel_.L;
        spec = sel_.spec;
        type = L.type;
        const int threads = tbb::this_task_arena::max_concurrency();
        band_rows = std::min<int>(L.height, L.tiled ? int(L.th) : int(L.rows) * std::max(1, 2 * threads));
        const double scratch = L.tiled ? double(L.tw) * L.th * (L.separate ? 1 : L.nc)
                               : L.separate ? double(L.rows) * L.width : 0;
        codec_bytes = std::size_t(threads * (scratch * type_size(L.type) + double(L.rows) * L.width * L.nc * 4));
        handles_.local() = std::move(src_->first);
    }
    void decode(int y0, int rows, unsigned char* dst) override {
        const Layout& L = sel_.L;
        const Rows band{dst, std::size_t(L.width) * L.nc * type_size(L.type), y0};
        const uint32_t first = L.tiled ? uint32_t(y0) / L.th * tiles_across(L) : uint32_t(y0) / L.rows;
        const uint32_t last = L.tiled ? first + tiles_across(L) : (uint32_t(y0 + rows) + L.rows - 1) / L.rows;
        decode_chunks(*src_, sel_, handles_, first, last, band, shown_, cap_);
    }

private:
    std::unique_ptr<Source> src_;
    Selected sel_;
    std::string shown_;
    std::size_t cap_;
    Handles handles_;
};

}  // namespace

std::optional<ImageInfo> probe_tiff(const std::string& path, const std::string& shown, const ReadOptions& opt) {
    Source src(path, shown, opt.max_memory);
    if (!src.first) return std::nullopt;
    const auto sel = select(*src.first, opt);
    if (!sel) return std::nullopt;
    require_pixels(shown, sel->spec, opt.keep_storage ? sel->L.type : DataType::float32, opt.max_memory);
    ImageInfo info;
    info.spec = sel->spec;
    if (opt.colorspace) info.spec.colorspace = *opt.colorspace;
    info.format = "tiff";
    info.tiled = sel->L.tiled;
    if (!sel->L.texture) {
        if (sel->dirs != 1) return std::nullopt;  // OIIO counts the subimages it can open
        info.levels.emplace_back(sel->spec.width, sel->spec.height);
        return info;
    }
    // A level OIIO could not open would end its list: take the file only if every level is ours.
    Handle& h = *src.first;
    const auto base = sel->dirs <= 64 && TIFFSetDirectory(h.tif, 0) ? layout_of(h) : std::nullopt;
    for (int m = 0; base && m < sel->dirs; ++m) {
        const auto L = TIFFSetDirectory(h.tif, tdir_t(m)) ? layout_of(h) : std::nullopt;
        if (!L || !L->same_kind(*base)) return std::nullopt;
        info.levels.emplace_back(L->width, L->height);
    }
    if (!base) return std::nullopt;
    return info;
}

std::optional<Image> read_tiff(const std::string& path, const std::string& shown, const ReadOptions& opt) {
    Source src(path, shown, opt.max_memory);
    if (!src.first) return std::nullopt;
    auto sel = select(*src.first, opt);
    if (!sel) return std::nullopt;
    if (opt.colorspace) sel->spec.colorspace = *opt.colorspace;
    const DataType st = opt.keep_storage ? sel->L.type : DataType::float32;
    require_pixels(shown, sel->spec, st, opt.max_memory);
    // OIIO scales uint32 to float in float arithmetic, Image::converted in double (exact).
    if (st != sel->L.type && sel->L.type == DataType::uint32) return std::nullopt;
    // Beyond OIIO's check: a float copy and the threads' tile buffers; OIIO's reader needs neither.
    const double pixels = double(sel->L.width) * sel->L.height * sel->L.nc;
    const double scratch = sel->L.tiled ? double(sel->L.tw) * sel->L.th * (sel->L.separate ? 1 : sel->L.nc)
                           : sel->L.separate ? double(sel->L.rows) * sel->L.width : 0;
    const double buffers = double(tbb::this_task_arena::max_concurrency()) * scratch * type_size(sel->L.type);
    if (pixels * type_size(sel->L.type) + (st != sel->L.type ? pixels * 4 : 0) + buffers > double(opt.max_memory))
        return std::nullopt;
    if (!chunks_in_file(src.first->tif, sel->L, src.size, shown)) return std::nullopt;
    Image img(sel->spec, sel->L.type, Uninitialized{});
    decode_all(src, *sel, img, shown, opt.max_memory);
    if (st != sel->L.type) return img.converted(st);
    return img;
}

std::unique_ptr<BandSource> tiff_bands(const std::string& path, const std::string& shown, const ReadOptions& opt) {
    // libtiff's own allocations (a strip, a tile, directory tables) stay capped, but not below
    // 16 MiB: a small cap is for the streaming set, checked below with its own message.
    const std::size_t cap = std::max<std::size_t>(opt.max_memory, std::size_t(16) << 20);
    auto src = std::make_unique<Source>(path, shown, cap);
    if (!src->first) return nullptr;
    auto sel = select(*src->first, opt);
    if (!sel) return nullptr;
    if (opt.colorspace) sel->spec.colorspace = *opt.colorspace;
    // read_tiff's declines: OIIO's uint32 to float scaling, sparse or unlisted chunks.
    if (!opt.keep_storage && sel->L.type == DataType::uint32) return nullptr;
    if (!chunks_in_file(src->first->tif, sel->L, src->size, shown)) return nullptr;
    auto bands = std::make_unique<TiffBands>(std::move(src), std::move(*sel), shown, cap);
    const double band = double(bands->band_rows) * bands->spec.width * bands->spec.channels * type_size(bands->type);
    require_memory(shown, double(bands->codec_bytes) + band * (opt.keep_storage ? 1 : 5), opt.max_memory, "streaming");
    return bands;
}

}  // namespace parvo::detail
