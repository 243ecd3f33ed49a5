// Plain PNGs read without OpenImageIO: 8- and 16-bit grey, grey+alpha, RGB and RGBA, not
// interlaced, with no chunks beyond IHDR, IDAT, IEND, sRGB, cHRM, gAMA (with a tEXt colour-space
// name), pHYs, oFFs and plain tEXt. That is what OIIO, parvo's tools and most texture pipelines
// write. The whole IDAT stream is inflated by
// libdeflate in one call (3x zlib, which libpng uses; a 8192² RGBA read took 3.9 s through OIIO,
// a quarter of a pyramid build) and rows are unfiltered here. Anything else, and any file that
// fails a check (CRC, zlib stream, length), goes to OIIO as before, so OIIO's errors and
// metadata stay the reference: tests/unit/png_read_test.cpp compares the two on every variant.
#include "io_internal.h"

#include <fmt/format.h>
#include <libdeflate.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <memory>
#include <strings.h>
#include <unistd.h>

namespace parvo::detail {

namespace {

using Bytes = std::vector<unsigned char, NoFill<unsigned char>>;

uint32_t be32(const unsigned char* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

// The file's bytes (or, for a probe, up to the first IDAT).
bool slurp(const std::string& path, Bytes& out, bool header_only) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    const off_t size = ::lseek(fd, 0, SEEK_END);
    bool ok = size > 0;
    if (ok) out.resize(header_only ? std::min<std::size_t>(std::size_t(size), 1 << 16) : std::size_t(size));
    for (std::size_t at = 0; ok && at < out.size();) {
        const ssize_t n = ::pread(fd, out.data() + at, out.size() - at, off_t(at));
        if (n <= 0) ok = false;
        else at += std::size_t(n);
    }
    ::close(fd);
    return ok;
}

bool is(const unsigned char* type, const char* t) { return std::memcmp(type, t, 4) == 0; }

// IHDR: size, channels and depth; false for what only OIIO reads (palette, interlacing, ...).
bool read_header(const unsigned char* type, const unsigned char* d, uint32_t len, ImageSpec& s) {
    if (!is(type, "IHDR") || len != 13) return false;
    const uint32_t w = be32(d), ht = be32(d + 4);
    const int depth = d[8], colour = d[9];
    if (w == 0 || ht == 0 || w > 0x7fffffffu || ht > 0x7fffffffu) return false;
    if ((depth != 8 && depth != 16) || d[10] != 0 || d[11] != 0 || d[12] != 0) return false;
    const int nc = colour == 0 ? 1 : colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 0;
    if (nc == 0) return false;  // palette (3) and reserved types
    s.width = int(w), s.height = int(ht), s.channels = nc;
    s.channel_names = nc == 1   ? std::vector<std::string>{"Y"}
                      : nc == 2 ? std::vector<std::string>{"Y", "A"}
                      : nc == 3 ? std::vector<std::string>{"R", "G", "B"}
                                : std::vector<std::string>{"R", "G", "B", "A"};
    s.alpha_channel = nc == 2 ? 1 : nc == 4 ? 3 : -1;
    s.alpha_premultiplied = false;    // PNG's alpha is always unassociated
    s.original_type = depth == 16 ? DataType::uint16 : DataType::uint8;
    s.data_window = Window{0, 0, s.width, s.height};
    s.display_window = s.data_window;
    s.metadata["oiio:ColorSpace"] = "sRGB";
    return true;
}

// A tEXt chunk into the metadata; false for the keys OIIO renames or decodes.
bool read_text(const unsigned char* d, uint32_t len, ImageSpec& s, bool& named) {
    const auto* z = static_cast<const unsigned char*>(std::memchr(d, 0, len));
    if (!z || z == d || z - d > 79) return false;
    const std::string key(reinterpret_cast<const char*>(d), std::size_t(z - d));
    const std::string text(reinterpret_cast<const char*>(z + 1), std::size_t(d + len - z - 1));
    // OIIO renames these three and decodes XMP and EXIF profiles.
    for (const char* special : {"Description", "Author", "Title"})
        if (::strcasecmp(key.c_str(), special) == 0) return false;
    if (key.rfind("XML:", 0) == 0 || key.rfind("Raw profile", 0) == 0 || text.find('\0') != std::string::npos)
        return false;
    s.metadata[key] = text;
    named = named || key == "oiio:ColorSpace";
    return true;
}

// What the chunk walk carries from chunk to chunk.
struct Walk {
    std::size_t stream = 0;  // IDAT bytes moved to the front of the file so far
    bool seen_idat = false, after_idat = false, gamma = false, named = false;
};

// A chunk after IHDR (CRC checked): IDAT payloads moved together at the front of `file`, the
// rest checked or kept in `s`. False for a chunk only OIIO handles; `end` set at IEND.
bool take_chunk(Bytes& file, const unsigned char* type, const unsigned char* d, uint32_t len, ImageSpec& s, Walk& k,
                bool& end) {
    if (is(type, "IDAT")) {
        if (k.after_idat) return false;  // IDATs must be consecutive
        k.seen_idat = true;
        std::memmove(file.data() + k.stream, d, len);
        k.stream += len;
    } else if (is(type, "IEND")) {
        end = true;
    } else if (k.seen_idat) {
        // After the pixels OIIO reads chunks without keeping them (png_read_end(sp, NULL)).
        k.after_idat = true;
        if (!is(type, "tEXt") && !is(type, "zTXt") && !is(type, "iTXt") && !is(type, "tIME")) return false;
    } else if (is(type, "sRGB")) {
        if (len != 1) return false;
    } else if (is(type, "cHRM")) {
        // OIIO ignores chromaticities.
    } else if (is(type, "gAMA")) {
        k.gamma = true;  // OIIO's name for it ("Gamma2.2", libpng's view with sRGB) is kept only
                         // when a tEXt oiio:ColorSpace, which OIIO's writer adds, overrides it
    } else if (is(type, "pHYs")) {
        if (len != 9 || d[8] != 1) return false;
        s.metadata["ResolutionUnit"] = "inch";  // OIIO converts metres; XResolution is a float
    } else if (is(type, "oFFs")) {
        if (len != 9 || d[8] != 0) return false;  // offsets in pixels only
        s.data_window.x = int32_t(be32(d)), s.data_window.y = int32_t(be32(d + 4));
    } else if (is(type, "tEXt")) {
        return read_text(d, len, s, k.named);
    } else {
        return false;  // iCCP, tRNS, bKGD, zTXt, tIME, ...: OIIO's reader knows them
    }
    return true;
}

// Walks the chunks. Returns false for anything only OIIO handles. Without `idat` (a probe) it
// stops at the first IDAT; with it, the IDAT payloads are moved together to the front of `file`
// (the zlib stream) and their total size stored.
bool parse(Bytes& file, ImageSpec& s, std::size_t* idat) {
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
    if (file.size() < 8 + 25 || std::memcmp(file.data(), sig, 8) != 0) return false;
    std::size_t at = 8;
    Walk k;
    for (int index = 0;; ++index) {
        if (at + 12 > file.size()) return false;
        const uint32_t len = be32(&file[at]);
        const unsigned char* type = &file[at + 4];
        const unsigned char* d = type + 4;
        if (is(type, "IDAT") && !idat) {  // a probe: the header is complete
            if (index == 0) return false;
            k.seen_idat = true;
            break;
        }
        if (len > file.size() - at - 12 || libdeflate_crc32(0, type, len + 4) != be32(d + len)) return false;
        bool end = false;
        if (!(index == 0 ? read_header(type, d, len, s) : take_chunk(file, type, d, len, s, k, end))) return false;
        if (end) break;
        at += 12 + std::size_t(len);
    }
    if (!k.seen_idat || (k.gamma && !k.named)) return false;
    s.colorspace = colorspace_from_name(s.metadata["oiio:ColorSpace"], s.original_type, "png");
    if (idat) *idat = k.stream;
    return true;
}

// PNG's five row filters, undone in place; `prev` is the row above (zeros for the first).
template <int BPP>
void unfilter(int type, unsigned char* row, const unsigned char* prev, std::size_t n) {
    switch (type) {
        case 0: return;
        case 1:
            for (std::size_t i = BPP; i < n; ++i) row[i] = (unsigned char)(row[i] + row[i - BPP]);
            return;
        case 2:
            for (std::size_t i = 0; i < n; ++i) row[i] = (unsigned char)(row[i] + prev[i]);
            return;
        case 3:
            for (std::size_t i = 0; i < BPP; ++i) row[i] = (unsigned char)(row[i] + (prev[i] >> 1));
            for (std::size_t i = BPP; i < n; ++i) row[i] = (unsigned char)(row[i] + ((row[i - BPP] + prev[i]) >> 1));
            return;
        default:
            for (std::size_t i = 0; i < BPP; ++i) row[i] = (unsigned char)(row[i] + prev[i]);
            for (std::size_t i = BPP; i < n; ++i) {
                const int a = row[i - BPP], b = prev[i], c = prev[i - BPP];
                const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
                row[i] = (unsigned char)(row[i] + (pa <= pb && pa <= pc ? a : pb <= pc ? b : c));
            }
    }
}

using Unfilter = void (*)(int, unsigned char*, const unsigned char*, std::size_t);

Unfilter unfilter_for(int bpp) {
    switch (bpp) {
        case 1: return unfilter<1>;
        case 2: return unfilter<2>;
        case 3: return unfilter<3>;
        case 4: return unfilter<4>;
        case 6: return unfilter<6>;
        default: return unfilter<8>;
    }
}

}  // namespace

std::optional<ImageInfo> probe_png(const std::string& path, const std::string& shown, const ReadOptions& opt) {
    if (opt.subimage > 0 || opt.miplevel > 0) return std::nullopt;
    Bytes file;
    ImageSpec s;
    if (!slurp(path, file, true) || !parse(file, s, nullptr)) return std::nullopt;
    // As a probe through OIIO: a file too big to read is refused already.
    const DataType st = opt.keep_storage ? s.original_type : DataType::float32;
    require_memory(shown, double(s.width) * s.height * s.channels * type_size(st), opt.max_memory,
                   fmt::format("{}x{} with {} channels", s.width, s.height, s.channels));
    ImageInfo info;
    info.spec = s;
    if (opt.colorspace) info.spec.colorspace = *opt.colorspace;
    info.format = "png";
    info.levels.emplace_back(s.width, s.height);
    return info;
}

std::optional<Image> read_png(const std::string& path, const std::string& shown, const ReadOptions& opt) {
    if (opt.subimage > 0 || opt.miplevel > 0) return std::nullopt;
    Bytes file;
    ImageSpec spec;
    std::size_t packed = 0;
    if (!slurp(path, file, false) || !parse(file, spec, &packed)) return std::nullopt;
    if (opt.colorspace) spec.colorspace = *opt.colorspace;
    const int width = spec.width, height = spec.height, nc = spec.channels;
    const int bps = int(type_size(spec.original_type)), bpp = nc * bps;
    const std::size_t rowbytes = std::size_t(width) * bpp;
    const DataType st = opt.keep_storage ? spec.original_type : DataType::float32;
    // Counted in double before any size_t product can wrap: the rows as stored, the image, and
    // its float copy when one is asked for.
    const double pixels = double(width) * height * nc;
    require_memory(shown, (double(rowbytes) + 1) * height + pixels * bps + (st != spec.original_type ? pixels * 4 : 0),
                   opt.max_memory, fmt::format("{}x{} with {} channels", width, height, nc));
    const std::size_t filtered = (rowbytes + 1) * std::size_t(height);
    Bytes raw(filtered);
    {
        std::unique_ptr<libdeflate_decompressor, void (*)(libdeflate_decompressor*)> z(libdeflate_alloc_decompressor(),
                                                                                      libdeflate_free_decompressor);
        // Exactly the rows' bytes, or OIIO decides what is wrong with the stream.
        if (!z || libdeflate_zlib_decompress(z.get(), file.data(), packed, raw.data(), filtered, nullptr) !=
                      LIBDEFLATE_SUCCESS)
            return std::nullopt;
    }
    Bytes().swap(file);
    Image img(spec, spec.original_type, Uninitialized{});
    auto* px = static_cast<unsigned char*>(img.raw());
    const Unfilter f = unfilter_for(bpp);
    const std::vector<unsigned char> zeros(rowbytes, 0);
    for (int y = 0; y < height; ++y) {
        const unsigned char* in = raw.data() + std::size_t(y) * (rowbytes + 1);
        if (in[0] > 4) return std::nullopt;  // libpng: "bad adaptive filter value"
        unsigned char* row = px + std::size_t(y) * rowbytes;
        std::memcpy(row, in + 1, rowbytes);
        f(in[0], row, y ? row - rowbytes : zeros.data(), rowbytes);
    }
    Bytes().swap(raw);
    if (bps == 2) {  // big-endian samples
        auto* p = static_cast<uint16_t*>(img.raw());
        const std::size_t n = std::size_t(width) * height * nc;
        for (std::size_t i = 0; i < n; ++i) p[i] = uint16_t(p[i] >> 8 | p[i] << 8);
    }
    if (st != spec.original_type) return img.converted(st);
    return img;
}

}  // namespace parvo::detail
