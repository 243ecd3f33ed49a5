// Structural check of OpenEXR files before OpenEXR/OIIO parse them: our own code (sanitized and
// fuzzed with the project), reading only the headers, the chunk offset table and each chunk's few
// header bytes — never pixel data. Fuzzed files crash, hang or balloon inside OpenEXR mostly
// because a header lies (a 64x64 image with 3604866-wide tiles, a 355-byte file claiming
// 100663297 uncompressed pixels); every such lie is visible here without decoding.
#include "io_internal.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstring>
#include <fcntl.h>
#include <set>
#include <sys/stat.h>
#include <unistd.h>

namespace parvo::detail {

namespace {

enum Compression { NONE, RLE, ZIPS, ZIP, PIZ, PXR24, B44, B44A, DWAA, DWAB, NUM_COMPRESSIONS };
constexpr int lines_per_chunk[NUM_COMPRESSIONS] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
// Uncompressed/compressed ceilings per codec, a margin above what the codec can reach at best:
// deflate 1032:1 (zip, and pxr24 after 32->24-bit floats: 1376:1), RLE 128 bytes in 2, PIZ's
// Huffman run codes 256 values in >= 10 bits (410:1), B44A a flat 4x4 block in 3 bytes, DWA's RLE
// then deflate 64*1032:1 (a constant float tile measured 46000:1). A chunk claiming more than its
// codec's ceiling is a lie (the fuzzed files that make OpenEXR allocate gigabytes and spin).
constexpr double max_ratio[NUM_COMPRESSIONS] = {1, 70, 1100, 1100, 600, 1450, 11, 11, 140000, 140000};
constexpr int type_bytes[3] = {4, 2, 4};  // UINT, HALF, FLOAT

struct Channel {
    std::string name;
    int type = 0, xs = 1, ys = 1;
};

struct Box {
    int64_t x0 = 0, y0 = 0, x1 = -1, y1 = -1;
    int64_t width() const { return x1 - x0 + 1; }
    int64_t height() const { return y1 - y0 + 1; }
};

struct Part {
    std::vector<Channel> channels;
    int compression = -1, line_order = -1;
    Box data, display;
    bool has_data = false, has_display = false, has_tiles = false;
    int64_t tile_w = 0, tile_h = 0;
    int level_mode = 0, rounding = 0;  // ONE/MIPMAP/RIPMAP, DOWN/UP
    std::string type;
    int64_t chunk_count = -1;  // from the attribute, -1 if absent
    bool tiled = false, deep = false;
};

// Reads the file on demand; every access is bounds-checked against the file size.
class File {
public:
    File(const std::string& path, const std::string& shown) : shown_(shown) {
        fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd_ < 0) throw Error(shown, std::strerror(errno));
        struct stat st{};
        if (::fstat(fd_, &st) != 0) {
            ::close(fd_);
            throw Error(shown, std::strerror(errno));
        }
        size_ = uint64_t(st.st_size);
    }
    ~File() { ::close(fd_); }
    File(const File&) = delete;
    File& operator=(const File&) = delete;
    uint64_t size() const { return size_; }

    [[noreturn]] void fail(const std::string& why) const { throw Error(shown_, "malformed OpenEXR file: " + why); }

    // The header prefix [0, end) in memory, read in growing blocks.
    const unsigned char* prefix(uint64_t end, const char* what) {
        if (end > size_) fail(fmt::format("{} runs past the end of the file ({} bytes)", what, size_));
        if (end > buf_.size()) {
            const uint64_t want = std::min<uint64_t>(size_, std::max<uint64_t>(end, 2 * buf_.size() + 65536));
            const uint64_t have = buf_.size();
            buf_.resize(want);
            read_at(have, buf_.data() + have, want - have);
        }
        return buf_.data();
    }

    void read_at(uint64_t off, unsigned char* out, uint64_t n) const {
        while (n > 0) {
            const ssize_t r = ::pread(fd_, out, n, off_t(off));
            if (r < 0 && errno == EINTR) continue;
            if (r < 0) throw Error(shown_, std::strerror(errno));
            if (r == 0) fail("file shrank while being read");
            out += r, off += uint64_t(r), n -= uint64_t(r);
        }
    }

private:
    std::string shown_;
    int fd_ = -1;
    uint64_t size_ = 0;
    std::vector<unsigned char> buf_;
};

int32_t le32(const unsigned char* p) {
    return int32_t(uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24);
}
uint64_t le64(const unsigned char* p) { return uint64_t(uint32_t(le32(p))) | uint64_t(uint32_t(le32(p + 4))) << 32; }

// Cursor over the header prefix.
struct Reader {
    File& f;
    uint64_t pos;
    unsigned max_name;

    std::string cstring(const char* what, unsigned max_len) {
        std::string s;
        for (;;) {
            const unsigned char c = f.prefix(pos + 1, what)[pos];
            ++pos;
            if (c == 0) return s;
            if (s.size() >= max_len) f.fail(fmt::format("{} is longer than {} characters", what, max_len));
            s += char(c);
        }
    }
    int32_t i32(const char* what) {
        const int32_t v = le32(f.prefix(pos + 4, what) + pos);
        pos += 4;
        return v;
    }
    unsigned char u8(const char* what) {
        const unsigned char c = f.prefix(pos + 1, what)[pos];
        ++pos;
        return c;
    }
};

void expect(File& f, const std::string& name, const std::string& type, int32_t size, const char* want_type,
            int32_t want_size) {
    if (type != want_type)
        f.fail(fmt::format("attribute '{}' has type '{}', not '{}'", name, printable(type), want_type));
    if (want_size >= 0 && size != want_size)
        f.fail(fmt::format("attribute '{}' has {} bytes, not {}", name, size, want_size));
}

void read_chlist(Reader& r, Part& p, uint64_t end) {
    while (true) {
        if (r.pos >= end) r.f.fail("channel list is not terminated");
        std::string name = r.cstring("channel name", 255);
        if (name.empty()) break;
        Channel c;
        c.name = std::move(name);
        c.type = r.i32("channel list");
        r.pos += 4;  // pLinear + reserved
        c.xs = r.i32("channel list");
        c.ys = r.i32("channel list");
        if (r.pos > end) r.f.fail("channel list overruns its attribute");
        if (c.type < 0 || c.type > 2) r.f.fail(fmt::format("channel '{}' has unknown pixel type {}", printable(c.name), c.type));
        if (c.xs < 1 || c.ys < 1)
            r.f.fail(fmt::format("channel '{}' has sampling {}x{} (must be >= 1)", printable(c.name), c.xs, c.ys));
        if (!p.channels.empty() && !(p.channels.back().name < c.name))
            r.f.fail(fmt::format("channel '{}' is duplicated or out of order", printable(c.name)));
        p.channels.push_back(std::move(c));
        if (p.channels.size() > (1u << 20)) r.f.fail("more than 1048576 channels");
    }
    if (r.pos != end) r.f.fail("channel list size does not match its attribute size");
}

Box read_box(Reader& r) {
    Box b;
    b.x0 = r.i32("box");
    b.y0 = r.i32("box");
    b.x1 = r.i32("box");
    b.y1 = r.i32("box");
    return b;
}

// One header: attributes until an empty name.
Part read_header(Reader& r, bool multipart, bool single_tiled, bool single_deep) {
    Part p;
    std::set<std::string> seen;
    for (;;) {
        std::string name = r.cstring("attribute name", r.max_name);
        if (name.empty()) break;
        const std::string type = r.cstring("attribute type", r.max_name);
        const int32_t size = r.i32("attribute size");
        if (size < 0) r.f.fail(fmt::format("attribute '{}' has negative size {}", printable(name), size));
        const uint64_t end = r.pos + uint64_t(size);
        r.f.prefix(end, "attribute value");
        if (!seen.insert(name).second) r.f.fail(fmt::format("attribute '{}' appears twice", printable(name)));
        Reader v{r.f, r.pos, r.max_name};
        if (name == "channels") {
            expect(r.f, name, type, size, "chlist", -1);
            read_chlist(v, p, end);
        } else if (name == "compression") {
            expect(r.f, name, type, size, "compression", 1);
            p.compression = v.u8("compression");
            if (p.compression >= NUM_COMPRESSIONS) r.f.fail(fmt::format("unknown compression {}", p.compression));
        } else if (name == "dataWindow") {
            expect(r.f, name, type, size, "box2i", 16);
            p.data = read_box(v);
            p.has_data = true;
        } else if (name == "displayWindow") {
            expect(r.f, name, type, size, "box2i", 16);
            p.display = read_box(v);
            p.has_display = true;
        } else if (name == "lineOrder") {
            expect(r.f, name, type, size, "lineOrder", 1);
            p.line_order = v.u8("lineOrder");
            if (p.line_order > 2) r.f.fail(fmt::format("unknown line order {}", p.line_order));
        } else if (name == "tiles") {
            expect(r.f, name, type, size, "tiledesc", 9);
            p.tile_w = uint32_t(v.i32("tiles"));
            p.tile_h = uint32_t(v.i32("tiles"));
            const unsigned mode = v.u8("tiles");
            p.level_mode = int(mode & 0xf);
            p.rounding = int(mode >> 4);
            p.has_tiles = true;
        } else if (name == "type") {
            expect(r.f, name, type, size, "string", -1);
            p.type.assign(reinterpret_cast<const char*>(r.f.prefix(end, "type") + r.pos), std::size_t(size));
        } else if (name == "chunkCount") {
            expect(r.f, name, type, size, "int", 4);
            p.chunk_count = v.i32("chunkCount");
        }
        r.pos = end;
    }
    if (multipart) {
        if (p.type.empty()) r.f.fail("a part of a multi-part file has no 'type'");
        if (p.chunk_count < 0) r.f.fail("a part of a multi-part file has no valid 'chunkCount'");
        if (!seen.count("name")) r.f.fail("a part of a multi-part file has no 'name'");
        p.deep = p.type == "deepscanline" || p.type == "deeptile";
        p.tiled = p.type == "tiledimage" || p.type == "deeptile";
        if (!p.deep && !p.tiled && p.type != "scanlineimage") r.f.fail(fmt::format("unknown part type '{}'", printable(p.type)));
    } else {
        p.deep = single_deep || p.type == "deepscanline" || p.type == "deeptile";
        p.tiled = single_tiled;
    }
    return p;
}

int64_t floor_log2(int64_t x) {
    int64_t y = 0;
    while (x > 1) y++, x >>= 1;
    return y;
}
int64_t ceil_log2(int64_t x) {
    int64_t y = 0, r = 0;
    while (x > 1) {
        if (x & 1) r = 1;
        y++, x >>= 1;
    }
    return y + r;
}

// OpenEXR's level geometry (ImfTiledMisc).
struct Levels {
    int64_t nx = 1, ny = 1;
    int64_t size(int64_t full, int64_t l, int rounding) const {
        int64_t s = full >> l;
        if (rounding == 1 && (s << l) < full) s += 1;
        return std::max<int64_t>(s, 1);
    }
};

Levels levels_of(const Part& p) {
    Levels lv;
    const int64_t w = p.data.width(), h = p.data.height();
    auto rl = [&](int64_t x) { return p.rounding == 0 ? floor_log2(x) : ceil_log2(x); };
    if (p.level_mode == 1) lv.nx = lv.ny = rl(std::max(w, h)) + 1;
    if (p.level_mode == 2) lv.nx = rl(w) + 1, lv.ny = rl(h) + 1;
    return lv;
}

int64_t div_up(int64_t a, int64_t b) { return (a + b - 1) / b; }

int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// Bytes the channels hold in lines [y0, y1) of the data window (scanline parts); a subsampled
// channel has samples on the lines that are multiples of its y sampling. In double: a lying
// header must not overflow the arithmetic that exposes it.
double line_bytes(const Part& p, int64_t y0, int64_t y1) {
    double total = 0;
    for (const auto& c : p.channels) {
        const int64_t lines = floor_div(y1 - 1, c.ys) - floor_div(y0 - 1, c.ys);
        total += double(lines) * double(p.data.width() / c.xs) * type_bytes[c.type];
    }
    return total;
}

double pixel_bytes(const Part& p) {
    double b = 0;
    for (const auto& c : p.channels) b += type_bytes[c.type];
    return b;
}

void check_part_geometry(File& f, const Part& p, int index) {
    const std::string where = index > 0 ? fmt::format(" in part {}", index) : "";
    if (p.channels.empty()) f.fail("no channels" + where);
    if (p.compression < 0) f.fail("no compression attribute" + where);
    if (!p.has_data) f.fail("no data window" + where);
    if (!p.has_display) f.fail("no display window" + where);
    if (p.line_order < 0) f.fail("no line order" + where);
    // OpenEXR keeps window corners within +-INT_MAX/2 so widths fit an int.
    auto bad = [](const Box& b) {
        const int64_t lim = INT_MAX / 2;
        return b.x0 > b.x1 || b.y0 > b.y1 || b.x0 <= -lim || b.y0 <= -lim || b.x1 >= lim || b.y1 >= lim;
    };
    if (bad(p.display))
        f.fail(fmt::format("invalid display window ({},{})-({},{}){}", p.display.x0, p.display.y0, p.display.x1,
                           p.display.y1, where));
    if (bad(p.data))
        f.fail(fmt::format("invalid data window ({},{})-({},{}){}", p.data.x0, p.data.y0, p.data.x1, p.data.y1, where));
    for (const auto& c : p.channels) {
        if (p.tiled && (c.xs != 1 || c.ys != 1))
            f.fail(fmt::format("channel '{}' is subsampled in a tiled image{}", printable(c.name), where));
        if (p.data.x0 % c.xs || p.data.y0 % c.ys || p.data.width() % c.xs || p.data.height() % c.ys)
            f.fail(fmt::format("channel '{}' sampling {}x{} does not divide the data window{}", printable(c.name), c.xs, c.ys,
                               where));
    }
    if (p.tiled) {
        if (!p.has_tiles) f.fail("tiled image without tile description" + where);
        if (p.tile_w < 1 || p.tile_h < 1 || p.tile_w > INT_MAX || p.tile_h > INT_MAX)
            f.fail(fmt::format("invalid tile size {}x{}{}", p.tile_w, p.tile_h, where));
        if (p.level_mode > 2 || p.rounding > 1)
            f.fail(fmt::format("unknown level mode {} / rounding {}{}", p.level_mode, p.rounding, where));
    }
}

int64_t chunk_count_of(const Part& p) {
    if (!p.tiled) return div_up(p.data.height(), lines_per_chunk[p.compression]);
    const Levels lv = levels_of(p);
    int64_t n = 0;
    for (int64_t ly = 0; ly < lv.ny; ++ly)
        for (int64_t lx = 0; lx < lv.nx; ++lx) {
            if (p.level_mode == 1 && lx != ly) continue;
            n += div_up(lv.size(p.data.width(), lx, p.rounding), p.tile_w) *
                 div_up(lv.size(p.data.height(), ly, p.rounding), p.tile_h);
        }
    return n;
}

// Memory OIIO + OpenEXR need to deliver `level` of part `p` as one image of `value_bytes`-sized
// samples: the pixels, plus two decode buffers of one chunk each (OpenEXR keeps a line or tile
// buffer per thread; its size comes from the header, so a lying header inflates it too).
double memory_need(const Part& p, int level, int value_bytes, int64_t* w_out, int64_t* h_out) {
    int64_t w = p.data.width(), h = p.data.height();
    if (p.tiled && level > 0) {
        const Levels lv = levels_of(p);
        if (level < std::min(lv.nx, lv.ny)) w = lv.size(w, level, p.rounding), h = lv.size(h, level, p.rounding);
    }
    *w_out = w, *h_out = h;
    const double pixels = double(w) * double(h) * double(p.channels.size()) * value_bytes;
    const double chunk = p.tiled ? double(p.tile_w) * double(p.tile_h) * double(pixel_bytes(p))
                                 : double(lines_per_chunk[p.compression]) * line_bytes(p, 0, 1);
    return pixels + 2 * chunk + 256.0 * double(p.channels.size());
}

// Walks one part's offset table and the header of every chunk it points to.
void check_chunks(File& f, const Part& p, int index, bool multipart, uint64_t table_at, uint64_t data_start) {
    const int64_t n = chunk_count_of(p);
    const std::string part = multipart ? fmt::format(" of part {}", index) : "";
    const Levels lv = levels_of(p);
    const int head = (multipart ? 4 : 0) + (p.tiled ? 20 : 8);
    const int64_t block = 4096;
    std::vector<unsigned char> table(std::size_t(std::min<int64_t>(n, block)) * 8);
    unsigned char h[24];
    for (int64_t i0 = 0; i0 < n; i0 += block) {
        const int64_t m = std::min(block, n - i0);
        f.read_at(table_at + uint64_t(i0) * 8, table.data(), uint64_t(m) * 8);
        for (int64_t k = 0; k < m; ++k) {
            const int64_t i = i0 + k;
            const uint64_t off = le64(&table[std::size_t(k) * 8]);
            if (off == 0)
                f.fail(fmt::format("chunk {}{} is missing from the offset table (incomplete file?)", i, part));
            if (off < data_start || off > f.size() || f.size() - off < uint64_t(head))
                f.fail(fmt::format("chunk {}{} has offset {} outside the pixel data (file size {})", i, part, off,
                                   f.size()));
            f.read_at(off, h, uint64_t(head));
            const unsigned char* q = h;
            if (multipart) {
                if (le32(q) != index)
                    f.fail(fmt::format("chunk {}{} is labelled as part {}", i, part, le32(q)));
                q += 4;
            }
            double unpacked = 0;
            if (p.tiled) {
                const int64_t tx = le32(q), ty = le32(q + 4), lx = le32(q + 8), ly = le32(q + 12);
                if (lx < 0 || ly < 0 || lx >= lv.nx || ly >= lv.ny || (p.level_mode == 1 && lx != ly))
                    f.fail(fmt::format("chunk {}{} names level ({},{}) which does not exist", i, part, lx, ly));
                const int64_t lw = lv.size(p.data.width(), lx, p.rounding), lh = lv.size(p.data.height(), ly, p.rounding);
                if (tx < 0 || ty < 0 || tx >= div_up(lw, p.tile_w) || ty >= div_up(lh, p.tile_h))
                    f.fail(fmt::format("chunk {}{} names tile ({},{}) outside level ({},{})", i, part, tx, ty, lx, ly));
                unpacked = double(std::min(p.tile_w, lw - tx * p.tile_w)) *
                           double(std::min(p.tile_h, lh - ty * p.tile_h)) * pixel_bytes(p);
                q += 16;
            } else {
                const int64_t y = le32(q), lpc = lines_per_chunk[p.compression];
                if (y < p.data.y0 || y > p.data.y1 || (y - p.data.y0) % lpc != 0)
                    f.fail(fmt::format("chunk {}{} starts at line {}, not a chunk boundary of the data window", i, part, y));
                unpacked = line_bytes(p, y, std::min(y + lpc, p.data.y1 + 1));
                q += 4;
            }
            const int64_t packed = le32(q);
            if (packed < 0 || uint64_t(packed) > f.size() - off - uint64_t(head))
                f.fail(fmt::format("chunk {}{} claims {} bytes, past the end of the file", i, part, packed));
            // Writers store a chunk uncompressed when compression does not help, so packed <= unpacked.
            if (double(packed) > unpacked || (p.compression == NONE && double(packed) != unpacked))
                f.fail(fmt::format("chunk {}{} holds {} bytes for {:.0f} bytes of pixels", i, part, packed, unpacked));
            if (packed > 0 && unpacked / double(packed) > max_ratio[p.compression])
                f.fail(fmt::format("chunk {}{} claims {:.0f} bytes of pixels from {} compressed bytes, beyond what "
                                   "this compression can reach",
                                   i, part, unpacked, packed));
            if (packed == 0 && unpacked > 0) f.fail(fmt::format("chunk {}{} is empty", i, part));
        }
    }
}

}  // namespace

void check_exr(const std::string& path, const std::string& shown, const ReadOptions& opt) {
    File f(path, shown);
    const unsigned char* head = f.prefix(8, "file header");
    if (le32(head) != 20000630) f.fail("bad magic number");
    const uint32_t version = uint32_t(le32(head + 4));
    if ((version & 0xff) != 2) f.fail(fmt::format("unsupported file version {}", version & 0xff));
    if (version & ~uint32_t(0x1eff)) f.fail(fmt::format("unknown version flags 0x{:x}", version & ~0xffu));
    const bool single_tiled = version & 0x200, long_names = version & 0x400, single_deep = version & 0x800,
               multipart = version & 0x1000;
    if (multipart && single_tiled) f.fail("both the multi-part and single-part tiled flags are set");

    Reader r{f, 8, long_names ? 255u : 31u};
    std::vector<Part> parts;
    do {
        parts.push_back(read_header(r, multipart, single_tiled, single_deep));
        if (parts.size() > 100000) f.fail("more than 100000 parts");
    } while (multipart && f.prefix(r.pos + 1, "part list")[r.pos] != 0);
    if (multipart) r.pos += 1;  // the empty header closing the part list

    for (std::size_t i = 0; i < parts.size(); ++i)
        if (parts[i].deep) throw Error(shown, "deep images are not supported");
    for (std::size_t i = 0; i < parts.size(); ++i) check_part_geometry(f, parts[i], int(i));

    const int part = std::clamp(opt.subimage, 0, int(parts.size()) - 1);
    const Part& p = parts[std::size_t(part)];
    int value_bytes = 2;
    for (const auto& c : p.channels) value_bytes = std::max(value_bytes, type_bytes[c.type]);
    if (!opt.keep_storage) value_bytes = 4;
    int64_t w = 0, h = 0;
    const double need = memory_need(p, opt.miplevel, value_bytes, &w, &h);
    if (need > double(opt.max_memory))
        throw Error(shown, fmt::format("{}x{} with {} channels needs {:.0f} MiB, over the memory cap of {} MiB "
                                       "(--max-memory)",
                                       w, h, p.channels.size(), need / 1048576.0, opt.max_memory >> 20));

    uint64_t table_at = r.pos, total = 0;
    for (std::size_t i = 0; i < parts.size(); ++i) {
        const int64_t n = chunk_count_of(parts[i]);
        if (parts[i].chunk_count >= 0 && parts[i].chunk_count != n)
            f.fail(fmt::format("chunkCount {} does not match the {} chunks the header describes",
                               parts[i].chunk_count, n));
        total += uint64_t(n);
        if (total > f.size() / 8) f.fail(fmt::format("the offset tables need {}+ chunks, more than the file holds", total));
    }
    const uint64_t data_start = table_at + total * 8;
    if (data_start > f.size()) f.fail("the chunk offset table runs past the end of the file");
    for (std::size_t i = 0; i < parts.size(); ++i) {
        check_chunks(f, parts[i], int(i), multipart, table_at, data_start);
        table_at += uint64_t(chunk_count_of(parts[i])) * 8;
    }
}

}  // namespace parvo::detail
