// Tiled MIP and RIP OpenEXR through OpenEXR itself: OIIO writes no RIP maps and compresses
// MIP tiles serially.
#include <parvo/tiled.h>

#include "io_internal.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfTiledInputFile.h>
#include <OpenEXR/ImfTiledOutputFile.h>
#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <tbb/global_control.h>

namespace parvo {

namespace {

// The codec and, after a colon, its level: zip/zips 1 ... 9, dwaa/dwab their quality (OpenEXR's
// default 45), none for the rest.
void set_exr_compression(Imf::Header& h, const std::string& spelled) {
    const auto colon = spelled.find(':');
    const std::string name = spelled.substr(0, colon), level = colon == std::string::npos ? "" : spelled.substr(colon + 1);
    static const std::pair<const char*, Imf::Compression> codecs[] = {
        {"", Imf::ZIP_COMPRESSION},     {"zip", Imf::ZIP_COMPRESSION},   {"none", Imf::NO_COMPRESSION},
        {"zips", Imf::ZIPS_COMPRESSION}, {"piz", Imf::PIZ_COMPRESSION},  {"rle", Imf::RLE_COMPRESSION},
        {"pxr24", Imf::PXR24_COMPRESSION}, {"b44", Imf::B44_COMPRESSION}, {"b44a", Imf::B44A_COMPRESSION},
        {"dwaa", Imf::DWAA_COMPRESSION},
        {"dwab", Imf::DWAB_COMPRESSION}};
    for (const auto& [n, c] : codecs) {
        if (name != n) continue;
        h.compression() = c;
        if (level.empty()) return;
        char* end = nullptr;
        const double v = std::strtod(level.c_str(), &end);
        const bool zip = c == Imf::ZIP_COMPRESSION || c == Imf::ZIPS_COMPRESSION;
        const bool dwa = c == Imf::DWAA_COMPRESSION || c == Imf::DWAB_COMPRESSION;
        if (*end || !(zip ? v >= 1 && v <= 9 && v == int(v) : dwa && v > 0 && v <= 1000))
            throw UsageError("EXR compression '" + spelled + "': " +
                             (zip ? "the zip level is 1 ... 9" : dwa ? "the dwa level is in (0, 1000]" : name + " has no level"));
        if (zip) h.zipCompressionLevel() = int(v);
        else h.dwaCompressionLevel() = float(v);
        return;
    }
    throw UsageError("EXR compression '" + spelled + "' is not one of: none, zip, zips, piz, rle, pxr24, b44, b44a, dwaa, dwab");
}

// OpenEXR's C++ writer codes a tiled DWAA chunk's AC coefficients with zlib at level 9
// (ImfCompressor.cpp, newTileCompressor) and a DWAB one's with its static Huffman coder: the same
// quantized coefficients, 1/3 of the CPU time for a 4096² half pyramid (18 s to 6 s) and a file
// 8% smaller. Every chunk records its AC coding and both OpenEXR decoders (C++ and C core) go by
// it, so a DWAA file is written with DWAB's tile coder, then its header says DWAA again: the
// pixels OpenEXR's DWAA writer gives (exr_write_test.cpp compares them).
void relabel_compression(const std::string& file, const std::string& shown, Imf::Compression c) {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(file.c_str(), "r+b"), std::fclose);
    if (!f) throw Error(shown, std::strerror(errno));
    auto text = [&](std::string& s) {  // a NUL-terminated header string, at most 255 bytes
        s.clear();
        for (int ch; (ch = std::fgetc(f.get())) > 0 && s.size() < 256;) s += char(ch);
    };
    unsigned char head[8], size[4];
    if (std::fread(head, 1, 8, f.get()) != 8) throw Error(shown, "cannot read back the header");
    for (std::string name, type; text(name), !name.empty();) {
        text(type);
        if (std::fread(size, 1, 4, f.get()) != 4) break;
        const long n = long(size[0]) | long(size[1]) << 8 | long(size[2]) << 16 | long(size[3]) << 24;
        if (name == "compression" && type == "compression" && n == 1) {
            if (std::fputc(int(c), f.get()) == EOF || std::fflush(f.get()) != 0) throw Error(shown, std::strerror(errno));
            if (std::fclose(f.release()) != 0) throw Error(shown, std::strerror(errno));
            return;
        }
        if (std::fseek(f.get(), n, SEEK_CUR) != 0) break;
    }
    throw Error(shown, "no compression attribute in the header written");
}

}  // namespace

using namespace detail;

// OpenEXR compresses tiles on its own thread pool, which OIIO's writer leaves serial.
void write_tiled_exr(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                     int nx, int ny, bool rip, Rounding rounding, const Attributes& attrs, const TiledOptions& o) {
    const Image& l0 = *levels.at(0);
    const ImageSpec& s = l0.spec();
    DataType type = o.type ? *o.type : s.original_type;
    if (type == DataType::uint8 || type == DataType::uint16) type = DataType::half;  // EXR has no 8/16-bit ints
    if (type == DataType::float64) type = DataType::float32;
    const std::map<std::string, std::string> meta = metadata_attributes(attrs);
    if (!rip && core_encodes(o.compression)) {  // OpenEXR 3.1's C core misplaces RIP-level chunks
        write_exr_tiled_core(file, shown, levels, nx, ny, rip, rounding, meta, o, type);
        return;
    }
    const Imf::PixelType pt = type == DataType::half ? Imf::HALF : type == DataType::uint32 ? Imf::UINT : Imf::FLOAT;
    bool dwaa = false;
    try {
        // Twice the cores: the calling thread waits on the in-order writes, and one task per core
        // left a core idle (4096² RGBA DWAA: 4.49 -> 3.99 s; 8 threads 3.82 s, the same bytes).
        Imf::setGlobalThreadCount(2 * int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
        const Window dw = s.data_window.width > 0 ? s.data_window : Window{0, 0, l0.width(), l0.height()};
        const Window disp = s.display_window.width > 0 ? s.display_window : dw;
        Imf::Header h(Imath::Box2i({disp.x, disp.y}, {disp.x + disp.width - 1, disp.y + disp.height - 1}),
                      Imath::Box2i({dw.x, dw.y}, {dw.x + l0.width() - 1, dw.y + l0.height() - 1}));
        h.setTileDescription(Imf::TileDescription(o.tile, o.height(), rip ? Imf::RIPMAP_LEVELS : Imf::MIPMAP_LEVELS,
                                                  rounding == Rounding::down ? Imf::ROUND_DOWN : Imf::ROUND_UP));
        set_exr_compression(h, o.compression);
        if ((dwaa = h.compression() == Imf::DWAA_COMPRESSION)) h.compression() = Imf::DWAB_COMPRESSION;
        for (const auto& n : s.channel_names) h.channels().insert(n, Imf::Channel(pt));
        // metadata_attributes keeps input metadata from overriding the header's typed attributes
        // (a bit-flipped TIFF brought a string "compression", which OpenEXR refused to write).
        for (const auto& [k, v] : meta) h.insert(k, Imf::StringAttribute(v));
        Imf::TiledOutputFile out(file.c_str(), h);
        const int fx = out.numXLevels(), fy = out.numYLevels();
        if (rip ? (fx != nx || fy != ny) : (out.numLevels() != nx))
            throw Error(shown, fmt::format("{} levels do not match OpenEXR's count for this size", levels.size()));
        const int nc = l0.channels();
        const DataType want = pt == Imf::HALF ? DataType::half : pt == Imf::UINT ? DataType::uint32 : DataType::float32;
        for (int ly = 0; ly < ny; ++ly)
            for (int lx = 0; lx < nx; ++lx) {
                if (!rip && lx != ly) continue;
                const Image& lv = *levels[rip ? std::size_t(ly) * nx + lx : std::size_t(lx)];
                Image conv;
                if (lv.storage() != want) conv = lv.converted(want);
                const Image& src = lv.storage() == want ? lv : conv;
                const std::size_t es = type_size(want), xs = es * nc, ys = xs * src.width();
                // Slices are addressed in data-window coordinates: level origin is dw.min.
                const std::ptrdiff_t origin = std::ptrdiff_t(dw.x) * std::ptrdiff_t(xs) + std::ptrdiff_t(dw.y) * std::ptrdiff_t(ys);
                Imf::FrameBuffer fb;
                for (int c = 0; c < nc; ++c)
                    fb.insert(s.channel_names[c],
                              Imf::Slice(pt, (char*)src.raw() + c * es - origin, xs, ys));
                out.setFrameBuffer(fb);
                out.writeTiles(0, out.numXTiles(lx) - 1, 0, out.numYTiles(ly) - 1, lx, ly);
            }
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(shown, e.what());
    }
    if (dwaa) relabel_compression(file, shown, Imf::DWAA_COMPRESSION);
}

RipLevels read_rip_levels(const std::string& path, const ReadOptions& ro) {
    probe_image(path, ro);  // the guarded checks (existence, malformed EXR, memory cap)
    RipLevels r;
    try {
        Imf::TiledInputFile file(path.c_str());
        if (file.header().tileDescription().mode != Imf::RIPMAP_LEVELS) throw Error(path, "not a RIP-mapped OpenEXR file");
        r.rounding = file.header().tileDescription().roundingMode == Imf::ROUND_UP ? Rounding::up : Rounding::down;
        for (auto it = file.header().begin(); it != file.header().end(); ++it)
            if (auto* a = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) r.attrs[it.name()] = a->value();
        r.nx = file.numXLevels();
        r.ny = file.numYLevels();
        std::vector<std::string> stored, names;
        for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it)
            stored.push_back(it.name());
        for (int i : detail::standard_channel_order(stored)) names.push_back(stored[i]);
        const int nc = int(names.size());
        for (int ly = 0; ly < r.ny; ++ly)
            for (int lx = 0; lx < r.nx; ++lx) {
                Image lv(file.levelWidth(lx), file.levelHeight(ly), nc, DataType::float32);
                lv.spec().channel_names = names;
                lv.spec().alpha_channel = -1;
                for (int c = 0; c < nc; ++c)
                    if (names[c] == "A") lv.spec().alpha_channel = c;
                lv.spec().alpha_premultiplied = true;
                const std::size_t xs = sizeof(float) * nc, ys = xs * lv.width();
                Imf::FrameBuffer fb;
                for (int c = 0; c < nc; ++c) fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(lv.row<float>(0) + c), xs, ys));
                file.setFrameBuffer(fb);
                file.readTiles(0, file.numXTiles(lx) - 1, 0, file.numYTiles(ly) - 1, lx, ly);
                r.levels.push_back(std::move(lv));
            }
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(path, e.what());
    }
    return r;
}

}  // namespace parvo
