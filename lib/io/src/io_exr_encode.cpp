// Tiled MIP/RIP OpenEXR written through OpenEXR's C core with our own chunk encoding for the
// lossless ZIP family: tiles are packed and deflated in parallel (libdeflate, 2–3× zlib's speed
// at the same level) and written in chunk order. OpenEXR's C++ writer compresses with zlib and
// is what maketx uses; 80% of a pyramid build's CPU time went into it.
#include "exr_bytes.h"
#include "io_exr_chunks.h"
#include "io_internal.h"
#include "io_tiff_stream.h"

#include <Imath/half.h>
#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <numeric>
#include <optional>
#include <tbb/parallel_for.h>
#include <set>
#include <unistd.h>

namespace parvo::detail {

namespace {

void on_error(exr_const_context_t ctx, exr_result_t code, const char* msg) {
    void* self = nullptr;
    if (exr_get_user_data(ctx, &self) == EXR_ERR_SUCCESS && self)
        static_cast<CoreWriter*>(self)->message = msg ? msg : exr_get_default_error_message(code);
}

// The core's stream: every byte written or the errno kept (a full disk must not pass as done).
int64_t write_fd(exr_const_context_t, void* self, const void* buf, uint64_t size, uint64_t offset,
                 exr_stream_error_func_ptr_t) {
    auto& w = *static_cast<CoreWriter*>(self);
    const char* p = static_cast<const char*>(buf);
    for (uint64_t done = 0; done < size;) {
        const ssize_t n = ::pwrite(w.fd, p + done, std::size_t(size - done), off_t(offset + done));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            if (w.write_errno == 0) w.write_errno = n < 0 ? errno : EIO;
            return -1;
        }
        done += uint64_t(n);
    }
    return int64_t(size);
}

// Even bytes to the first half of s, odd to the second, then each byte minus the one before
// plus 128 (mod 256); exr_bytes.h does most of it 16 bytes at a time.
void split_and_delta(const unsigned char* data, std::size_t n, unsigned char* s) {
    const std::size_t half = (n + 1) / 2;
    for (std::size_t j = 2 * exr_bytes::split(data, half, n, s); j < n; j += 2) {
        s[j / 2] = data[j];
        if (j + 1 < n) s[half + j / 2] = data[j + 1];
    }
    // Backwards, so each byte still sees its unchanged predecessor.
    for (std::size_t i = exr_bytes::delta(s, n); i-- > 1;) s[i] = (unsigned char)(int(s[i]) - int(s[i - 1]) + 384);
}

// Little-endian pixels of one channel span, converted to the file's type.
void put_span(unsigned char* dst, const Image& src, const std::vector<float>& row, int y, int x0, int w, int c,
              exr_pixel_type_t pt) {
    const int nc = src.channels();
    if (pt == EXR_PIXEL_HALF && src.storage() == DataType::half) {
        const uint16_t* s = src.row<uint16_t>(y) + std::size_t(x0) * nc + c;
        for (int x = 0; x < w; ++x) std::memcpy(dst + 2 * x, s + std::size_t(x) * nc, 2);
    } else if (pt == EXR_PIXEL_UINT) {
        const uint32_t* s = src.row<uint32_t>(y) + std::size_t(x0) * nc + c;  // converted beforehand
        for (int x = 0; x < w; ++x) std::memcpy(dst + 4 * x, s + std::size_t(x) * nc, 4);
    } else if (pt == EXR_PIXEL_HALF) {
        const float* s = row.data() + std::size_t(x0) * nc + c;
        for (int x = 0; x < w; ++x) {
            const uint16_t b = imath_float_to_half(s[std::size_t(x) * nc]);
            std::memcpy(dst + 2 * x, &b, 2);
        }
    } else {
        const float* s = row.data() + std::size_t(x0) * nc + c;
        for (int x = 0; x < w; ++x) std::memcpy(dst + 4 * x, s + std::size_t(x) * nc, 4);
    }
}

// The part's header: windows, compression, tiling, channels (in the image's order; the core
// sorts them) and the string attributes. Returns the part.
int write_header(CoreWriter& w, const ImageSpec& s, bool rip, Rounding rounding,
                 const std::map<std::string, std::string>& attrs, const TiledOptions& o, exr_pixel_type_t pt, bool zip) {
    int part = 0;
    w.check(exr_add_part(w.ctx, nullptr, EXR_STORAGE_TILED, &part), "cannot add the image part");
    const Window dw = s.data_window.width > 0 ? s.data_window : Window{0, 0, s.width, s.height};
    const Window disp = s.display_window.width > 0 ? s.display_window : dw;
    const exr_attr_box2i_t edw{{dw.x, dw.y}, {dw.x + s.width - 1, dw.y + s.height - 1}};
    const exr_attr_box2i_t edisp{{disp.x, disp.y}, {disp.x + disp.width - 1, disp.y + disp.height - 1}};
    const exr_attr_v2f_t centre{0.f, 0.f};
    w.check(exr_initialize_required_attr(w.ctx, part, &edisp, &edw, 1.f, &centre, 1.f, EXR_LINEORDER_INCREASING_Y,
                                         !zip                       ? EXR_COMPRESSION_NONE
                                         : exr_zip(o.compression, kExrZipLevel).first == "zips" ? EXR_COMPRESSION_ZIPS
                                                                   : EXR_COMPRESSION_ZIP),
            "cannot set the header");
    w.check(exr_set_tile_descriptor(w.ctx, part, o.tile, o.height(), rip ? EXR_TILE_RIPMAP_LEVELS : EXR_TILE_MIPMAP_LEVELS,
                                    rounding == Rounding::down ? EXR_TILE_ROUND_DOWN : EXR_TILE_ROUND_UP),
            "cannot set the tiling");
    for (const auto& n : s.channel_names)
        w.check(exr_add_channel(w.ctx, part, n.c_str(), pt, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1), "cannot add a channel");
    for (const auto& [k, v] : attrs) w.check(exr_attr_set_string(w.ctx, part, k.c_str(), v.c_str()), "bad attribute");
    w.check(exr_write_header(w.ctx), "cannot write the header");
    return part;
}

// Every level's tiles: a band (a row of tiles) per pipeline item, packed and deflated in
// parallel, written in chunk order. Buffers are kept across levels.
struct TileWriter {
    CoreWriter& w;
    int part, nc, T, TH;  // tile width and height
    exr_pixel_type_t pt;
    bool zip;
    std::size_t es;
    std::vector<int> order;  // file channel k is our channel order[k]
    tbb::enumerable_thread_specific<Deflater> deflaters;
    tbb::enumerable_thread_specific<Bytes> raws;  // a band's packed tiles, per thread
    std::vector<Band> slots;

    TileWriter(CoreWriter& w, int part, const ImageSpec& l0, const TiledOptions& o, exr_pixel_type_t pt, bool zip)
        : w(w), part(part), nc(l0.channels), T(o.tile), TH(o.height()), pt(pt), zip(zip), es(pt == EXR_PIXEL_HALF ? 2 : 4),
          order(exr_channel_order(l0.channel_names)),
          deflaters(zip ? exr_zip(o.compression, kExrZipLevel).second : kExrZipLevel), slots(band_slots()) {}

    // Rows y0 .. y0 + th - 1 of `lv` into `raw` as the band's tiles side by side in the file's
    // type and channel order: tile tx starts at x0 * th * nc * es.
    void pack_band(const Image& lv, int y0, int th, unsigned char* raw) const {
        const int lw = lv.width(), ntx = (lw + T - 1) / T;
        const bool direct = pt == EXR_PIXEL_UINT || (pt == EXR_PIXEL_HALF && lv.storage() == DataType::half);
        std::vector<float> row(direct ? 0 : std::size_t(lw) * nc);
        for (int y = 0; y < th; ++y) {
            if (!direct) lv.get_row(y0 + y, row.data());
            for (int tx = 0; tx < ntx; ++tx) {
                const int x0 = tx * T, tw = std::min(T, lw - x0);
                unsigned char* dst = raw + (std::size_t(x0) * th + std::size_t(y) * tw) * nc * es;
                for (int k = 0; k < nc; ++k)
                    put_span(dst + std::size_t(k) * tw * es, lv, row, y0 + y, x0, tw, order[k], pt);
            }
        }
    }

    // Band ty of `lv` as its chunks, one per tile, appended to b.
    void encode_band(const Image& lv, int ty, Band& b) {
        const int lw = lv.width(), ntx = (lw + T - 1) / T;
        const int y0 = ty * TH, th = std::min(TH, lv.height() - y0);
        Bytes& raw_band = raws.local();
        raw_band.resize(std::size_t(lw) * th * nc * es);
        const unsigned char* raw = raw_band.data();
        pack_band(lv, y0, th, raw_band.data());
        for (int tx = 0; tx < ntx; ++tx) {
            const int x0 = tx * T, tw = std::min(T, lw - x0);
            const unsigned char* t = raw + std::size_t(x0) * th * nc * es;
            const std::size_t n = std::size_t(tw) * th * nc * es;
            if (zip) zip_chunk(deflaters.local(), t, n, b.data);
            else b.data.insert(b.data.end(), t, t + n);
            b.ends.push_back(b.data.size());
        }
    }

    // Level (lx, ly): `lv0` converted to uint32 first when the file's type is.
    void write_level(const Image& lv0, int lx, int ly) {
        Image conv;
        if (pt == EXR_PIXEL_UINT && lv0.storage() != DataType::uint32) conv = lv0.converted(DataType::uint32);
        const Image& lv = conv.empty() ? lv0 : conv;
        const int ntx = (lv.width() + T - 1) / T, nty = (lv.height() + TH - 1) / TH;
        run_bands(
            nty, slots, [&](int ty, Band& b) { encode_band(lv, ty, b); },
            [&](int ty, const Band& b) {
                for (int tx = 0; tx < ntx; ++tx) {
                    const std::size_t from = tx ? b.ends[tx - 1] : 0;
                    w.check(exr_write_tile_chunk(w.ctx, part, tx, ty, lx, ly, b.data.data() + from, b.ends[tx] - from),
                            "cannot write a tile");
                }
            });
    }
};

}  // namespace

CoreWriter::CoreWriter(const std::string& file, const std::string& shown_as) : shown(shown_as) {
    fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) throw Error(shown, std::strerror(errno));
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = on_error;
    init.write_fn = write_fd;
    init.user_data = this;
    check(exr_start_write(&ctx, file.c_str(), EXR_WRITE_FILE_DIRECTLY, &init), "cannot create the file");
}

CoreWriter::~CoreWriter() {
    if (ctx) exr_finish(&ctx);
    if (fd >= 0) ::close(fd);
}

void CoreWriter::check(exr_result_t r, const char* what) {
    if (r == EXR_ERR_SUCCESS) return;
    if (write_errno) throw Error(shown, std::strerror(write_errno));
    throw Error(shown, fmt::format("{}: {}", what, message.empty() ? exr_get_default_error_message(r) : message));
}

void CoreWriter::finish() {
    const exr_result_t r = exr_finish(&ctx);
    ctx = nullptr;
    check(r, "cannot finish the file");
    const int closed = ::close(fd);
    fd = -1;
    if (closed != 0) throw Error(shown, std::strerror(errno));
}

// OpenEXR's ZIP filter (see io_exr_chunks.h); readers take size == unpacked size as stored raw.
void zip_chunk(Deflater& d, const unsigned char* data, std::size_t n, Bytes& dst) {
    unsigned char* s = d.grow(n);
    split_and_delta(data, n, s);
    const std::size_t at = dst.size(), m = d.zlib_append(s, n, dst);
    if (m == 0 || m >= n) {
        dst.resize(at);
        dst.insert(dst.end(), data, data + n);
    }
}

namespace {

template <std::size_t ES>
void pxr24_planes(const unsigned char* data, std::size_t n, std::size_t width, unsigned char* s) {
    for (std::size_t at = 0; at + width * ES <= n; at += width * ES) {
        std::uint32_t prev = 0;
        for (std::size_t x = 0; x < width; ++x) {
            std::uint32_t v = 0;
            std::memcpy(&v, data + at + x * ES, ES);  // little-endian, as the file
            const std::uint32_t diff = v - prev;
            prev = v;
            for (std::size_t b = 0; b < ES; ++b) s[at + b * width + x] = (unsigned char)(diff >> (8 * (ES - 1 - b)));
        }
    }
}

}  // namespace

void pxr24_chunk(Deflater& d, const unsigned char* data, std::size_t n, std::size_t width, std::size_t es, Bytes& dst) {
    unsigned char* s = d.grow(n);
    if (es == 4) pxr24_planes<4>(data, n, width, s);
    else pxr24_planes<2>(data, n, width, s);
    const std::size_t at = dst.size(), m = d.zlib_append(s, n, dst);
    if (m == 0 || m >= n) {
        dst.resize(at);
        dst.insert(dst.end(), data, data + n);
    }
}

std::vector<int> exr_channel_order(const std::vector<std::string>& names) {
    std::vector<int> order(names.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return names[a] < names[b]; });
    return order;
}

std::map<std::string, std::string> metadata_attributes(const std::map<std::string, std::string>& attrs) {
    // The header's structural attributes are the writer's own; a source file's copies are not metadata.
    static const std::set<std::string> structural = {"type", "name", "tiles", "chunkCount", "version", "channels",
                                                     "compression", "dataWindow", "displayWindow", "lineOrder",
                                                     "pixelAspectRatio", "screenWindowCenter", "screenWindowWidth"};
    std::map<std::string, std::string> out;
    for (const auto& [k, v] : attrs)
        if (!k.empty() && !structural.count(k)) out.emplace(k, v);
    return out;
}

std::pair<std::string, int> exr_zip(const std::string& c, int level) {
    if (c.empty()) return {"zip", level};
    const auto colon = c.find(':');
    const std::string base = c.substr(0, colon);
    if (base != "zip" && base != "zips") return {"", 0};
    if (colon == std::string::npos) return {base, level};
    const std::string n = c.substr(colon + 1);
    if (n.size() != 1 || n[0] < '1' || n[0] > '9')
        throw UsageError("EXR compression '" + c + "': the zip level is 1 ... 9");
    return {base, n[0] - '0'};
}

bool core_encodes(const std::string& compression) {
    return compression == "none" || !exr_zip(compression, kExrZipLevel).first.empty();
}

void write_exr_tiled_core(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                          int nx, int ny, bool rip, Rounding rounding, const std::map<std::string, std::string>& attrs,
                          const TiledOptions& o, DataType type) {
    const Image& l0 = *levels.at(0);
    const exr_pixel_type_t pt =
        type == DataType::half ? EXR_PIXEL_HALF : type == DataType::uint32 ? EXR_PIXEL_UINT : EXR_PIXEL_FLOAT;
    const bool zip = o.compression != "none";
    CoreWriter w(file, shown);
    const int part = write_header(w, l0.spec(), rip, rounding, attrs, o, pt, zip);
    int fx = 0, fy = 0;
    w.check(exr_get_tile_levels(w.ctx, part, &fx, &fy), "no tile levels");
    if (rip ? (fx != nx || fy != ny) : (fx != nx))
        throw Error(shown, fmt::format("{} levels do not match OpenEXR's count for this size", levels.size()));
    TileWriter tiles(w, part, l0.spec(), o, pt, zip);
    for (int ly = 0; ly < ny; ++ly)
        for (int lx = 0; lx < nx; ++lx)
            if (rip || lx == ly) tiles.write_level(*levels[rip ? std::size_t(ly) * nx + lx : std::size_t(lx)], lx, ly);
    w.finish();
}

// ExrLevels: write_exr_tiled_core's steps for the streamed writer (a MIP, chunks in file order).
struct ExrLevels::Impl {
    CoreWriter w;
    int part = 0;
    exr_pixel_type_t pt;
    std::optional<TileWriter> tiles;
    Impl(const std::string& file, const std::string& shown, exr_pixel_type_t p) : w(file, shown), pt(p) {}
};

ExrLevels::ExrLevels(const std::string& file, const std::string& shown, const ImageSpec& l0, int levels,
                     Rounding rounding, const Attributes& attrs, const TiledOptions& o, DataType type)
    : impl_(std::make_unique<Impl>(file, shown, type == DataType::half     ? EXR_PIXEL_HALF
                                                : type == DataType::uint32 ? EXR_PIXEL_UINT
                                                                           : EXR_PIXEL_FLOAT)) {
    Impl& m = *impl_;
    const bool zip = o.compression != "none";
    m.part = write_header(m.w, l0, false, rounding, metadata_attributes(attrs), o, m.pt, zip);
    int fx = 0, fy = 0;
    m.w.check(exr_get_tile_levels(m.w.ctx, m.part, &fx, &fy), "no tile levels");
    if (fx != levels) throw Error(shown, fmt::format("{} levels do not match OpenEXR's count for this size", levels));
    m.tiles.emplace(m.w, m.part, l0, o, m.pt, zip);
}
ExrLevels::~ExrLevels() = default;

void ExrLevels::encode_row(const Image& band0, Band& out) {
    TileWriter& t = *impl_->tiles;
    Image conv;
    if (impl_->pt == EXR_PIXEL_UINT && band0.storage() != DataType::uint32) conv = band0.converted(DataType::uint32);
    const Image& band = conv.empty() ? band0 : conv;
    const int lw = band.width(), th = band.height(), ntx = (lw + t.T - 1) / t.T;
    Bytes raw(std::size_t(lw) * th * t.nc * t.es);
    t.pack_band(band, 0, th, raw.data());
    std::vector<Bytes> chunks(static_cast<std::size_t>(ntx));
    tbb::parallel_for(0, ntx, [&](int tx) {
        const int x0 = tx * t.T, tw = std::min(t.T, lw - x0);
        const unsigned char* p = raw.data() + std::size_t(x0) * th * t.nc * t.es;
        const std::size_t n = std::size_t(tw) * th * t.nc * t.es;
        Bytes& c = chunks[std::size_t(tx)];
        if (t.zip) zip_chunk(t.deflaters.local(), p, n, c);
        else c.assign(p, p + n);
    });
    for (const Bytes& c : chunks) {
        out.data.insert(out.data.end(), c.begin(), c.end());
        out.ends.push_back(out.data.size());
    }
}

void ExrLevels::write_tile(int tx, int ty, int level, const unsigned char* data, std::size_t n) {
    impl_->w.check(exr_write_tile_chunk(impl_->w.ctx, impl_->part, tx, ty, level, level, data, n), "cannot write a tile");
}

void ExrLevels::finish() { impl_->w.finish(); }

bool ExrLevels::encodes(const TiledOptions& o) { return core_encodes(o.compression.empty() ? "zip" : o.compression); }

}  // namespace parvo::detail
