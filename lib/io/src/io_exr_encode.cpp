// Tiled MIP/RIP OpenEXR written through OpenEXR's C core with our own chunk encoding for the
// lossless ZIP family: tiles are packed and deflated in parallel (libdeflate, 2–3× zlib's speed
// at the same level) and written in chunk order. OpenEXR's C++ writer compresses with zlib and
// is what maketx uses; 80% of a pyramid build's CPU time went into it.
#include "band_pipeline.h"
#include "io_internal.h"

#include <OpenEXR/openexr.h>
#include <Imath/half.h>
#include <fmt/format.h>
#include <libdeflate.h>
#include <emmintrin.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <numeric>
#include <set>

namespace parvo::detail {

namespace {

struct CoreWriter {
    exr_context_t ctx = nullptr;
    std::string shown, message;
    ~CoreWriter() {
        if (ctx) exr_finish(&ctx);
    }
    void check(exr_result_t r, const char* what) {
        if (r == EXR_ERR_SUCCESS) return;
        throw Error(shown, fmt::format("{}: {}", what, message.empty() ? exr_get_default_error_message(r) : message));
    }
};

void on_error(exr_const_context_t ctx, exr_result_t code, const char* msg) {
    void* self = nullptr;
    if (exr_get_user_data(ctx, &self) == EXR_ERR_SUCCESS && self)
        static_cast<CoreWriter*>(self)->message = msg ? msg : exr_get_default_error_message(code);
}

// Even bytes to the first half of s, odd to the second, then each byte minus the one before
// plus 128 (mod 256), 32 bytes at a time with SSE2 (the byte loops took as long as packing).
void split_and_delta(const unsigned char* data, std::size_t n, unsigned char* s) {
    const std::size_t half = (n + 1) / 2;
    std::size_t k = 0;
    const __m128i low = _mm_set1_epi16(0x00ff);
    for (; k + 16 <= n / 2; k += 16) {
        const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(data + 2 * k));
        const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(data + 2 * k + 16));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(s + k), _mm_packus_epi16(_mm_and_si128(a, low), _mm_and_si128(b, low)));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(s + half + k), _mm_packus_epi16(_mm_srli_epi16(a, 8), _mm_srli_epi16(b, 8)));
    }
    for (std::size_t j = 2 * k; j < n; j += 2) {
        s[j / 2] = data[j];
        if (j + 1 < n) s[half + j / 2] = data[j + 1];
    }
    // Backwards, so each byte still sees its unchanged predecessor.
    std::size_t i = n;
    const __m128i bias = _mm_set1_epi8(char(-128));
    for (; i >= 17; i -= 16) {  // bytes i-16 .. i-1, predecessors i-17 .. i-2
        const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i - 16));
        const __m128i p = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i - 17));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(s + i - 16), _mm_add_epi8(_mm_sub_epi8(x, p), bias));
    }
    for (; i-- > 1;) s[i] = (unsigned char)(int(s[i]) - int(s[i - 1]) + 384);
}

// OpenEXR's ZIP filter: bytes split into even and odd halves, then delta-coded, then zlib. A chunk
// that does not shrink is stored raw (readers take size == unpacked size as uncompressed).
// Appends the chunk to `dst`.
void zip_chunk(Deflater& d, const unsigned char* data, std::size_t n, Bytes& dst) {
    unsigned char* s = d.grow(n);
    split_and_delta(data, n, s);
    const std::size_t at = dst.size(), m = d.zlib_append(s, n, dst);
    if (m == 0 || m >= n) {
        dst.resize(at);
        dst.insert(dst.end(), data, data + n);
    }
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
int write_header(CoreWriter& w, const Image& l0, bool rip, Rounding rounding,
                 const std::map<std::string, std::string>& attrs, const TiledOptions& o, exr_pixel_type_t pt, bool zip) {
    const ImageSpec& s = l0.spec();
    int part = 0;
    w.check(exr_add_part(w.ctx, nullptr, EXR_STORAGE_TILED, &part), "cannot add the image part");
    const Window dw = s.data_window.width > 0 ? s.data_window : Window{0, 0, l0.width(), l0.height()};
    const Window disp = s.display_window.width > 0 ? s.display_window : dw;
    const exr_attr_box2i_t edw{{dw.x, dw.y}, {dw.x + l0.width() - 1, dw.y + l0.height() - 1}};
    const exr_attr_box2i_t edisp{{disp.x, disp.y}, {disp.x + disp.width - 1, disp.y + disp.height - 1}};
    const exr_attr_v2f_t centre{0.f, 0.f};
    w.check(exr_initialize_required_attr(w.ctx, part, &edisp, &edw, 1.f, &centre, 1.f, EXR_LINEORDER_INCREASING_Y,
                                         !zip                       ? EXR_COMPRESSION_NONE
                                         : o.compression == "zips" ? EXR_COMPRESSION_ZIPS
                                                                   : EXR_COMPRESSION_ZIP),
            "cannot set the header");
    w.check(exr_set_tile_descriptor(w.ctx, part, o.tile, o.tile, rip ? EXR_TILE_RIPMAP_LEVELS : EXR_TILE_MIPMAP_LEVELS,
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
    int part, nc, T;
    exr_pixel_type_t pt;
    bool zip;
    std::size_t es;
    std::vector<int> order;  // file channel k is our channel order[k]
    tbb::enumerable_thread_specific<Deflater> deflaters;
    tbb::enumerable_thread_specific<Bytes> raws;  // a band's packed tiles, per thread
    std::vector<Band> slots;

    TileWriter(CoreWriter& w, int part, const Image& l0, const TiledOptions& o, exr_pixel_type_t pt, bool zip)
        : w(w), part(part), nc(l0.channels()), T(o.tile), pt(pt), zip(zip), es(pt == EXR_PIXEL_HALF ? 2 : 4),
          order(std::size_t(nc)), deflaters(4), slots(band_slots()) {  // 4: OpenEXR's default ZIP level
        // File channel order is alphabetical; ours is the image's.
        const ImageSpec& s = l0.spec();
        std::iota(order.begin(), order.end(), 0);
        std::sort(order.begin(), order.end(), [&](int a, int b) { return s.channel_names[a] < s.channel_names[b]; });
    }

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
        const int y0 = ty * T, th = std::min(T, lv.height() - y0);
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
        const int ntx = (lv.width() + T - 1) / T, nty = (lv.height() + T - 1) / T;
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

bool core_encodes(const std::string& compression) {
    return compression.empty() || compression == "zip" || compression == "zips" || compression == "none";
}

void write_exr_tiled_core(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                          int nx, int ny, bool rip, Rounding rounding, const std::map<std::string, std::string>& attrs,
                          const TiledOptions& o, DataType type) {
    const Image& l0 = *levels.at(0);
    const exr_pixel_type_t pt =
        type == DataType::half ? EXR_PIXEL_HALF : type == DataType::uint32 ? EXR_PIXEL_UINT : EXR_PIXEL_FLOAT;
    const bool zip = o.compression != "none";
    CoreWriter w;
    w.shown = shown;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = on_error;
    init.user_data = &w;
    w.check(exr_start_write(&w.ctx, file.c_str(), EXR_WRITE_FILE_DIRECTLY, &init), "cannot create the file");
    const int part = write_header(w, l0, rip, rounding, attrs, o, pt, zip);
    int fx = 0, fy = 0;
    w.check(exr_get_tile_levels(w.ctx, part, &fx, &fy), "no tile levels");
    if (rip ? (fx != nx || fy != ny) : (fx != nx))
        throw Error(shown, fmt::format("{} levels do not match OpenEXR's count for this size", levels.size()));
    TileWriter tiles(w, part, l0, o, pt, zip);
    for (int ly = 0; ly < ny; ++ly)
        for (int lx = 0; lx < nx; ++lx)
            if (rip || lx == ly) tiles.write_level(*levels[rip ? std::size_t(ly) * nx + lx : std::size_t(lx)], lx, ly);
    const exr_result_t r = exr_finish(&w.ctx);
    w.ctx = nullptr;
    w.check(r, "cannot finish the file");
}

}  // namespace parvo::detail
