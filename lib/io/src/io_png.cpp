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
#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <fcntl.h>
#include <sys/stat.h>
#include <memory>
#include <strings.h>
#include <unistd.h>
#include <utility>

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
    // Counted in double before any size_t product can wrap: the image with its rows as stored,
    // and its float copy when one is asked for.
    const double pixels = double(width) * height * nc;
    require_memory(shown, (double(rowbytes) + 1) * height + (st != spec.original_type ? pixels * 4 : 0), opt.max_memory,
                   fmt::format("{}x{} with {} channels", width, height, nc));
    const int64_t spare = (int64_t(height) + int64_t(rowbytes) - 1) / int64_t(rowbytes);
    if (height + spare > std::numeric_limits<int>::max()) return std::nullopt;
    // The rows as stored (a filter byte each) are inflated into the image itself, into spare rows
    // below it, and unfiltered in place: one buffer of the image's size rather than two (an 8192²
    // RGB read held 402 MB at its peak, 201 MB of them page faults that bought nothing).
    const std::size_t filtered = (rowbytes + 1) * std::size_t(height);
    ImageSpec tall = spec;
    tall.height = height + int(spare);
    Image img(tall, spec.original_type, Uninitialized{});
    auto* px = static_cast<unsigned char*>(img.raw());
    {
        std::unique_ptr<libdeflate_decompressor, void (*)(libdeflate_decompressor*)> z(libdeflate_alloc_decompressor(),
                                                                                      libdeflate_free_decompressor);
        // Exactly the rows' bytes, or OIIO decides what is wrong with the stream.
        if (!z || libdeflate_zlib_decompress(z.get(), file.data(), packed, px, filtered, nullptr) != LIBDEFLATE_SUCCESS)
            return std::nullopt;
    }
    Bytes().swap(file);
    const Unfilter f = unfilter_for(bpp);
    const std::vector<unsigned char> zeros(rowbytes, 0);
    for (int y = 0; y < height; ++y) {  // row y moves y + 1 bytes up, below the rows not yet moved
        const unsigned char* in = px + std::size_t(y) * (rowbytes + 1);
        const unsigned char filter = in[0];
        if (filter > 4) return std::nullopt;  // libpng: "bad adaptive filter value"
        unsigned char* row = px + std::size_t(y) * rowbytes;
        std::memmove(row, in + 1, rowbytes);
        f(filter, row, y ? row - rowbytes : zeros.data(), rowbytes);
    }
    img.keep_rows(height);  // then its spec is `spec` again
    if (bps == 2) {  // big-endian samples
        auto* p = static_cast<uint16_t*>(img.raw());
        const std::size_t n = std::size_t(width) * height * nc;
        for (std::size_t i = 0; i < n; ++i) p[i] = uint16_t(p[i] >> 8 | p[i] << 8);
    }
    if (st != spec.original_type) return img.converted(st);
    return img;
}

namespace {

// A plain PNG's rows through one zlib inflate stream fed from its IDAT chunks (libdeflate only
// inflates whole buffers), unfiltered row by row against the row above. The chunk list is
// walked at open (what read_png would send to OIIO is declined); CRCs of the IDAT chunks are
// checked as their bytes stream in.
class PngBands : public BandSource {
public:
    PngBands(int fd, std::vector<std::pair<uint64_t, uint32_t>> idat, std::string shown)
        : fd_(fd), idat_(std::move(idat)), shown_(std::move(shown)) {}
    ~PngBands() override {
        if (live_) inflateEnd(&z_);
        ::close(fd_);
    }
    PngBands(const PngBands&) = delete;
    PngBands& operator=(const PngBands&) = delete;

    void start() {
        bps_ = int(type_size(spec.original_type));
        rowbytes_ = std::size_t(spec.width) * spec.channels * bps_;
        type = spec.original_type;
        band_rows = std::min(spec.height, int(std::max<std::size_t>(1, (std::size_t(1) << 16) / rowbytes_)));
        prev_.assign(rowbytes_ + 1, 0);
        cur_.resize(rowbytes_ + 1);
        in_.resize(std::size_t(1) << 17);
        codec_bytes = 2 * (rowbytes_ + 1) + in_.size() + (std::size_t(48) << 10);  // + zlib's window and tables
        z_ = z_stream{};
        if (inflateInit(&z_) != Z_OK) throw Error(shown_, "corrupt PNG data (zlib would not start)");
        live_ = true;
    }

    void decode(int y0, int rows, unsigned char* dst) override {
        const Unfilter f = unfilter_for(int(spec.channels) * bps_);
        for (int y = y0; y < y0 + rows; ++y) {
            inflate_row();
            if (cur_[0] > 4) fail(fmt::format("bad filter type {} on row {}", int(cur_[0]), y));
            f(cur_[0], cur_.data() + 1, prev_.data() + 1, rowbytes_);
            unsigned char* out = dst + std::size_t(y - y0) * rowbytes_;
            std::memcpy(out, cur_.data() + 1, rowbytes_);
            if (bps_ == 2)
                for (std::size_t i = 0; i < rowbytes_; i += 2) std::swap(out[i], out[i + 1]);
            std::swap(prev_, cur_);
        }
        if (y0 + rows == spec.height) finish();
    }

private:
    [[noreturn]] void fail(const std::string& why) const { throw Error(shown_, "corrupt PNG data (" + why + ")"); }

    // Past every IDAT chunk read to its end, its CRC checked; false when none is left.
    bool advance() {
        while (chunk_ < idat_.size() && at_ == idat_[chunk_].second) {
            unsigned char c[4];
            if (::pread(fd_, c, 4, off_t(idat_[chunk_].first + at_)) != 4 || be32(c) != crc_)
                fail(fmt::format("CRC error in the IDAT chunk at byte {}", idat_[chunk_].first - 8));
            ++chunk_, at_ = 0, crc_ = libdeflate_crc32(0, "IDAT", 4);
        }
        return chunk_ < idat_.size();
    }

    // More IDAT bytes into in_.
    void refill() {
        if (!advance()) fail("the zlib stream ends early");
        const std::size_t n = std::min<std::size_t>(in_.size(), idat_[chunk_].second - at_);
        if (::pread(fd_, in_.data(), n, off_t(idat_[chunk_].first + at_)) != ssize_t(n)) fail("cannot read the file");
        crc_ = libdeflate_crc32(crc_, in_.data(), n);
        at_ += uint32_t(n);
        z_.next_in = in_.data();
        z_.avail_in = uInt(n);
    }

    void inflate_row() {
        z_.next_out = cur_.data();
        z_.avail_out = uInt(cur_.size());
        while (z_.avail_out > 0) {
            if (z_.avail_in == 0) refill();
            const int r = ::inflate(&z_, Z_NO_FLUSH);
            if (r == Z_STREAM_END && z_.avail_out > 0) fail("the zlib stream ends early");
            if (r != Z_OK && r != Z_STREAM_END && r != Z_BUF_ERROR) fail(z_.msg ? z_.msg : "bad zlib stream");
        }
    }

    // After the last row the stream must end there (read_png inflates exactly the rows' bytes).
    void finish() {
        unsigned char extra;
        for (;;) {
            z_.next_out = &extra;
            z_.avail_out = 1;
            const int r = ::inflate(&z_, Z_NO_FLUSH);
            if (z_.avail_out == 0) fail("more data than the rows need");
            if (r == Z_STREAM_END) break;
            if (r != Z_OK && r != Z_BUF_ERROR) fail(z_.msg ? z_.msg : "bad zlib stream");
            if (z_.avail_in == 0) refill();
        }
        advance();
    }

    int fd_;
    std::vector<std::pair<uint64_t, uint32_t>> idat_;  // each IDAT's data: where, how long
    std::string shown_;
    int bps_ = 1;
    std::size_t rowbytes_ = 0, chunk_ = 0;
    uint32_t at_ = 0, crc_ = libdeflate_crc32(0, "IDAT", 4);
    Bytes in_;
    std::vector<unsigned char> prev_, cur_;
    z_stream z_{};
    bool live_ = false;
};

// The chunks from the first IDAT to IEND: consecutive IDATs, then only what read_png takes
// after them (text and time, their CRCs checked), then IEND. False: read_png would decline.
bool idat_chunks(int fd, std::vector<std::pair<uint64_t, uint32_t>>& idat) {
    struct stat st{};
    if (::fstat(fd, &st) != 0) return false;
    const uint64_t size = uint64_t(st.st_size);
    bool after = false;
    for (uint64_t at = 8;;) {
        unsigned char h[8];
        if (at + 12 > size || ::pread(fd, h, 8, off_t(at)) != 8) return false;
        const uint32_t len = be32(h);
        if (len > size - at - 12) return false;
        if (is(h + 4, "IDAT")) {
            if (after) return false;
            idat.emplace_back(at + 8, len);
        } else if (!idat.empty()) {
            if (is(h + 4, "IEND")) return true;
            if (!is(h + 4, "tEXt") && !is(h + 4, "zTXt") && !is(h + 4, "iTXt") && !is(h + 4, "tIME")) return false;
            after = true;
            std::vector<unsigned char> c(std::size_t(len) + 8);
            if (::pread(fd, c.data(), c.size(), off_t(at + 4)) != ssize_t(c.size()) ||
                libdeflate_crc32(0, c.data(), len + 4) != be32(c.data() + len + 4))
                return false;
        }
        at += 12 + uint64_t(len);
    }
}

}  // namespace

std::unique_ptr<BandSource> png_bands(const std::string& path, const std::string& shown, const ReadOptions& opt) {
    if (opt.subimage > 0 || opt.miplevel > 0) return nullptr;
    Bytes head;
    ImageSpec s;
    if (!slurp(path, head, true) || !parse(head, s, nullptr)) return nullptr;
    if (opt.colorspace) s.colorspace = *opt.colorspace;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return nullptr;
    std::vector<std::pair<uint64_t, uint32_t>> idat;
    if (!idat_chunks(fd, idat)) {
        ::close(fd);
        return nullptr;
    }
    auto bands = std::make_unique<PngBands>(fd, std::move(idat), shown);
    bands->spec = s;
    bands->start();
    const double band = double(bands->band_rows) * s.width * s.channels * type_size(s.original_type);
    require_memory(shown, double(bands->codec_bytes) + band * (opt.keep_storage ? 1 : 5), opt.max_memory, "streaming");
    return bands;
}

}  // namespace parvo::detail
