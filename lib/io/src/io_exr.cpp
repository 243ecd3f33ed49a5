// OpenEXR reading through OpenEXR's C core (openexr.h): it validates headers and chunk tables
// against the file instead of trusting them (the fuzzer-hardened path, unlike the C++ API
// Debian's OIIO uses), and decodes chunks in parallel.
#include "exr_bytes.h"
#include "io_internal.h"

#include <openexr.h>
#include <libdeflate.h>

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <climits>
#include <cstdint>

#include <algorithm>
#include <cstring>
#include <memory>
#include <mutex>
#include <sys/stat.h>
#include <tuple>

namespace parvo::detail {

namespace {

thread_local std::string g_exr_message;

void on_error(exr_const_context_t, exr_result_t code, const char* msg) {
    g_exr_message = msg ? msg : exr_get_default_error_message(code);
}

// OpenEXR's ZIP predictor undone (s[i] += s[i-1] - 128, a running sum of bytes) and the two
// byte halves interleaved back; exr_bytes.h does most of it 16 bytes at a time.
void undo_zip_predictor(unsigned char* s, std::size_t n, unsigned char* out) {
    for (std::size_t i = exr_bytes::undo_predictor(s, n); i < n; ++i) s[i] = (unsigned char)(int(s[i - 1]) + int(s[i]) - 128);
    const std::size_t half = (n + 1) / 2;
    const std::size_t k = exr_bytes::interleave(s, half, n, out);
    for (std::size_t j = 2 * k; j < n; j += 2) {
        out[j] = s[j / 2];
        if (j + 1 < n) out[j + 1] = s[half + j / 2];
    }
}

// A chunk's zlib stream inflated with libdeflate (about 3x zlib's speed; zlib's inflate was a
// third of reading a zip EXR) into a per-thread buffer of the chunk's size; nullptr with *rv
// set on failure, or when the chunk is stored raw (then copied to the unpacked buffer).
unsigned char* inflate_chunk(exr_decode_pipeline_t* d, const char* codec, exr_result_t* rv) {
    thread_local std::unique_ptr<libdeflate_decompressor, void (*)(libdeflate_decompressor*)> inflater(
        libdeflate_alloc_decompressor(), libdeflate_free_decompressor);
    thread_local std::vector<unsigned char> scratch;
    const std::size_t packed = d->chunk.packed_size, n = d->chunk.unpacked_size;
    *rv = EXR_ERR_SUCCESS;
    auto* out = static_cast<unsigned char*>(d->unpacked_buffer);
    if (packed == 0) return nullptr;
    if (packed == n) {  // stored raw: the core points unpacked at packed
        if (out != d->packed_buffer) std::memcpy(out, d->packed_buffer, n);
        return nullptr;
    }
    if (!inflater || !out || !d->packed_buffer) return *rv = EXR_ERR_OUT_OF_MEMORY, nullptr;
    if (scratch.size() < n) scratch.resize(n);
    std::size_t got = 0;
    if (libdeflate_zlib_decompress(inflater.get(), d->packed_buffer, packed, scratch.data(), n, &got) !=
            LIBDEFLATE_SUCCESS || got != n) {
        g_exr_message = fmt::format("{} data is corrupt", codec);
        return *rv = EXR_ERR_CORRUPT_CHUNK, nullptr;
    }
    return scratch.data();
}

// ZIP chunks: inflated, then OpenEXR's delta predictor and byte split undone as the core does.
exr_result_t inflate_zip(exr_decode_pipeline_t* d) {
    exr_result_t rv;
    if (unsigned char* s = inflate_chunk(d, "zip", &rv))
        undo_zip_predictor(s, d->chunk.unpacked_size, static_cast<unsigned char*>(d->unpacked_buffer));
    return rv;
}

// Whether inflate_pxr24 decodes a chunk: half and uint32 channels (PXR24 keeps both exactly, in
// their own size), not subsampled; 24-bit floats keep the core's routine.
bool own_pxr24(const exr_decode_pipeline_t& d) {
    for (int c = 0; c < d.channel_count; ++c) {
        const exr_coding_channel_info_t& ch = d.channels[c];
        if (ch.data_type == EXR_PIXEL_FLOAT || ch.x_samples != 1 || ch.y_samples != 1) return false;
    }
    return true;
}

// PXR24 chunks (own_pxr24's): inflated, then each line's channel span summed back along x from
// its byte planes, most significant first (the core's undo, for the samples it keeps exactly).
exr_result_t inflate_pxr24(exr_decode_pipeline_t* d) {
    exr_result_t rv;
    const unsigned char* in = inflate_chunk(d, "pxr24", &rv);
    if (!in) return rv;
    auto* out = static_cast<unsigned char*>(d->unpacked_buffer);
    const unsigned char* end = in + d->chunk.unpacked_size;
    for (int y = 0; y < d->chunk.height; ++y)
        for (int c = 0; c < d->channel_count; ++c) {
            const std::size_t w = std::size_t(d->channels[c].width), es = d->channels[c].bytes_per_element;
            if (std::size_t(end - in) < w * es) return g_exr_message = "pxr24 chunk is short", EXR_ERR_CORRUPT_CHUNK;
            std::uint32_t v = 0;
            for (std::size_t x = 0; x < w; ++x, out += es) {
                std::uint32_t diff = 0;
                for (std::size_t b = 0; b < es; ++b) diff = diff << 8 | in[b * w + x];
                v += diff;
                std::memcpy(out, &v, es);  // little-endian, as the file
            }
            in += w * es;
        }
    return EXR_ERR_SUCCESS;
}

// A chunk whose coded bytes would not have been fewer than its texels is stored raw (OpenEXR's
// writers do so for every codec, and its C++ reader decodes by that size). OpenEXR 3.1's core
// sends such B44 chunks (a 2x1 or 1x1 tile) to the B44 decoder, which refuses them.
exr_result_t copy_stored(exr_decode_pipeline_t* d) {
    if (d->unpacked_buffer != d->packed_buffer && d->chunk.packed_size)
        std::memcpy(d->unpacked_buffer, d->packed_buffer, d->chunk.unpacked_size);
    return EXR_ERR_SUCCESS;
}

struct Context {
    exr_context_t ctx = nullptr;
    std::string path;
    Context(const std::string& p) : path(p) {
        exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
        init.error_handler_fn = on_error;
        g_exr_message.clear();
        check(exr_start_read(&ctx, path.c_str(), &init), "not a readable OpenEXR file");
    }
    ~Context() {
        if (ctx) exr_finish(&ctx);
    }
    void check(exr_result_t r, const char* what) const {
        if (r == EXR_ERR_SUCCESS) return;
        std::string m = g_exr_message.empty() ? exr_get_default_error_message(r) : g_exr_message;
        throw Error(path, fmt::format("{} ({})", what, m));
    }
};

// OIIO's order: R, G, B, A first (Y for luminance), the rest as stored (alphabetical).
int channel_rank(const std::string& n) {
    static const char* order[] = {"R", "G", "B", "A", "Y"};
    for (int i = 0; i < 5; ++i)
        if (n == order[i]) return n == "Y" ? -1 : i;
    return 10;
}

// What a codec can expand stored bytes to at best, with a margin (half pixels, the densest
// type): RLE 128 bytes from 2, deflate 1032:1 (PXR24's 24-bit floats: 1376:1), PIZ's Huffman run
// codes ~410:1, B44A a flat 4x4 block in 3 bytes, DWA's RLE then deflate (a constant float tile
// measured 46000:1). Unknown codecs get the DWA ceiling.
double max_expansion(exr_compression_t c) {
    switch (c) {
        case EXR_COMPRESSION_NONE: return 1;
        case EXR_COMPRESSION_RLE: return 70;
        case EXR_COMPRESSION_ZIPS: case EXR_COMPRESSION_ZIP: return 1100;
        case EXR_COMPRESSION_PIZ: return 600;
        case EXR_COMPRESSION_PXR24: return 1450;
        case EXR_COMPRESSION_B44: case EXR_COMPRESSION_B44A: return 11;
        default: return 140000;
    }
}

const char* compression_name(exr_compression_t c) {
    static const char* names[] = {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"};
    return int(c) >= 0 && int(c) < 10 ? names[int(c)] : "its compression";
}

struct Layout {
    int part = 0, levels = 1, lx = 0, ly = 0;
    exr_storage_t storage = EXR_STORAGE_SCANLINE;
    exr_attr_box2i_t dw{}, disp{};
    int width = 0, height = 0;  // of the level read
    std::vector<std::string> names;
    std::vector<int> order;  // our channel c is file channel order[c]
    DataType type = DataType::half;
    exr_tile_level_mode_t level_mode = EXR_TILE_ONE_LEVEL;
    exr_tile_round_mode_t round_mode = EXR_TILE_ROUND_DOWN;
    std::vector<std::pair<int, int>> level_sizes;
};

Layout describe(const Context& f, const ReadOptions& opt) {
    Layout L;
    int parts = 0;
    f.check(exr_get_count(f.ctx, &parts), "cannot count parts");
    if (opt.subimage >= parts) throw Error(f.path, fmt::format("has no subimage {}", opt.subimage));
    L.part = opt.subimage;
    f.check(exr_get_storage(f.ctx, L.part, &L.storage), "bad storage type");
    if (L.storage == EXR_STORAGE_DEEP_SCANLINE || L.storage == EXR_STORAGE_DEEP_TILED)
        throw Error(f.path, "deep images are not supported");
    f.check(exr_get_data_window(f.ctx, L.part, &L.dw), "bad data window");
    f.check(exr_get_display_window(f.ctx, L.part, &L.disp), "bad display window");
    const exr_attr_chlist_t* ch = nullptr;
    f.check(exr_get_channels(f.ctx, L.part, &ch), "bad channel list");
    if (!ch || ch->num_channels <= 0) throw Error(f.path, "no channels");
    bool any_float = false, any_uint = false, all_half = true;
    for (int c = 0; c < ch->num_channels; ++c) {
        const auto& e = ch->entries[c];
        if (e.x_sampling != 1 || e.y_sampling != 1) throw Error(f.path, "subsampled channels are not supported");
        L.names.emplace_back(e.name.str, std::size_t(e.name.length));
        any_float |= e.pixel_type == EXR_PIXEL_FLOAT;
        any_uint |= e.pixel_type == EXR_PIXEL_UINT;
        all_half &= e.pixel_type == EXR_PIXEL_HALF;
    }
    L.type = all_half ? DataType::half : (any_uint && !any_float ? DataType::uint32 : DataType::float32);
    L.order = standard_channel_order(L.names);
    const long long w0 = (long long)L.dw.max.x - L.dw.min.x + 1, h0 = (long long)L.dw.max.y - L.dw.min.y + 1;
    if (w0 <= 0 || h0 <= 0 || w0 > (1 << 30) || h0 > (1 << 30)) throw Error(f.path, "empty or invalid data window");
    L.width = int(w0);
    L.height = int(h0);
    L.level_sizes = {{L.width, L.height}};
    if (L.storage == EXR_STORAGE_TILED) {
        uint32_t tw = 0, th = 0;
        f.check(exr_get_tile_descriptor(f.ctx, L.part, &tw, &th, &L.level_mode, &L.round_mode), "bad tile description");
        int32_t nx = 1, ny = 1;
        f.check(exr_get_tile_levels(f.ctx, L.part, &nx, &ny), "bad tile levels");
        L.levels = L.level_mode == EXR_TILE_ONE_LEVEL ? 1 : std::min(nx, ny);
        L.level_sizes.clear();
        for (int k = 0; k < L.levels; ++k) {
            int32_t lw = 0, lh = 0;
            f.check(exr_get_level_sizes(f.ctx, L.part, k, k, &lw, &lh), "bad level size");
            L.level_sizes.emplace_back(lw, lh);
        }
    }
    if (opt.miplevel >= L.levels) throw Error(f.path, fmt::format("has no MIP level {}", opt.miplevel));
    L.lx = L.ly = opt.miplevel;
    std::tie(L.width, L.height) = L.level_sizes[opt.miplevel];
    // The cap against what the header claims, for probe_image too, before anything is allocated.
    const int nc = int(L.names.size());
    require_memory(f.path, double(L.width) * L.height * nc * type_size(opt.keep_storage ? L.type : DataType::float32),
                   opt.max_memory, fmt::format("{}x{} with {} channels", L.width, L.height, nc));
    return L;
}

ImageSpec spec_of(const Context& f, const Layout& L, const ReadOptions& opt) {
    ImageSpec s;
    s.width = L.width;
    s.height = L.height;
    s.channels = int(L.names.size());
    for (int i : L.order) s.channel_names.push_back(L.names[i]);
    for (int c = 0; c < s.channels; ++c)
        if (s.channel_names[c] == "A") s.alpha_channel = c;
    s.alpha_premultiplied = true;
    s.colorspace = opt.colorspace ? *opt.colorspace : ColorSpace::linear;
    s.original_type = L.type;
    if (opt.miplevel == 0) {
        s.data_window = Window{L.dw.min.x, L.dw.min.y, L.width, L.height};
        s.display_window = Window{L.disp.min.x, L.disp.min.y, L.disp.max.x - L.disp.min.x + 1, L.disp.max.y - L.disp.min.y + 1};
    } else {
        s.data_window = s.display_window = Window{0, 0, L.width, L.height};
    }
    int32_t n = 0;
    if (exr_get_attribute_count(f.ctx, L.part, &n) == EXR_ERR_SUCCESS)
        for (int32_t i = 0; i < n; ++i) {
            const exr_attribute_t* a = nullptr;
            if (exr_get_attribute_by_index(f.ctx, L.part, EXR_ATTR_LIST_FILE_ORDER, i, &a) != EXR_ERR_SUCCESS || !a) continue;
            // "type" is structure (OpenEXR's core writes it into single-part files too; OIIO skips it)
            if (a->type == EXR_ATTR_STRING && a->string && a->string->str && std::strcmp(a->name, "type") != 0)
                s.metadata[a->name] = std::string(a->string->str, std::size_t(std::max(0, a->string->length)));
        }
    return s;
}

// The header's claims against the file: a header can claim any size; the file has to hold it.
// Every chunk needs an 8-byte offset, and no codec expands data beyond its ceiling, so a
// 355-byte file can't be 3 GiB of pixels (fuzzed files claiming that made OpenEXR allocate
// gigabytes and spin). Returns the part's compression.
exr_compression_t check_file_holds(const Context& f, const Layout& L, const ImageSpec& spec, const std::string& path) {
    struct stat st_file{};
    const double file_size = ::stat(path.c_str(), &st_file) == 0 ? double(st_file.st_size) : 0.0;
    int32_t nchunks = 0;
    f.check(exr_get_chunk_count(f.ctx, L.part, &nchunks), "bad chunk table");
    if (double(nchunks) * 8.0 > file_size)
        throw Error(path, fmt::format("truncated or malformed: {} chunks need a {:.0f}-byte offset table, the file has {:.0f} bytes",
                                      nchunks, double(nchunks) * 8.0, file_size));
    exr_compression_t comp = EXR_COMPRESSION_NONE;
    f.check(exr_get_compression(f.ctx, L.part, &comp), "bad compression");
    const double raw_level0 = double(L.level_sizes[0].first) * L.level_sizes[0].second * spec.channels * 2.0;
    const double ceiling = max_expansion(comp);
    if (raw_level0 > file_size * ceiling)
        throw Error(path, fmt::format("malformed: {:.0f} MiB of pixels can't come from a {:.0f}-byte file ({} expands at most {:.0f}:1)",
                                      raw_level0 / 1048576.0, file_size, compression_name(comp), ceiling));
    return comp;
}

// The chunks of the level: scanline blocks (a: first line) or tiles (a, b: tile column, row).
struct Chunk { int a, b; };
struct Chunks {
    std::vector<Chunk> list;
    int32_t tw = 0, th = 0, lines = 0;
};

Chunks level_chunks(const Context& f, const Layout& L, const std::string& path) {
    std::vector<Chunk> chunks;
    int32_t tw = 0, th = 0, lines = 0;
    if (L.storage == EXR_STORAGE_TILED) {
        f.check(exr_get_tile_sizes(f.ctx, L.part, L.lx, L.ly, &tw, &th), "bad tile size");
        if (tw <= 0 || th <= 0) throw Error(path, "bad tile size");
        for (int ty = 0; ty < (L.height + th - 1) / th; ++ty)
            for (int tx = 0; tx < (L.width + tw - 1) / tw; ++tx) chunks.push_back({tx, ty});
    } else {
        f.check(exr_get_scanlines_per_chunk(f.ctx, L.part, &lines), "bad chunk size");
        if (lines <= 0) throw Error(path, "bad chunk size");
        for (long long y = L.dw.min.y; y <= L.dw.max.y; y += lines) chunks.push_back({int(y), 0});
    }
    return {std::move(chunks), tw, th, lines};
}

// Decodes the level's chunks straight into the image's rows, each file channel at its place
// in our channel order. A failure leaves its reason in g_exr_message.
struct ChunkDecoder {
    const Context& f;
    const Layout& L;
    const Chunks& chunks;
    exr_compression_t comp;
    unsigned char* base;
    std::size_t row_bytes;
    int nc, esize;
    uint16_t user_type;
    std::vector<int> file_to_ours;

    int ybase = 0;  // level row that `base` holds (a band's first row when streaming)

    ChunkDecoder(const Context& f, const Layout& L, const Chunks& chunks, exr_compression_t comp, unsigned char* base,
                 int nc, DataType st)
        : f(f), L(L), chunks(chunks), comp(comp), base(base),
          row_bytes(std::size_t(L.width) * nc * type_size(st)), nc(nc), esize(int(type_size(st))),
          user_type(st == DataType::half     ? EXR_PIXEL_HALF
                    : st == DataType::uint32 ? EXR_PIXEL_UINT
                                             : EXR_PIXEL_FLOAT),
          file_to_ours(L.names.size()) {
        for (int c = 0; c < nc; ++c) file_to_ours[L.order[c]] = c;
    }

    // Chunk i's header; `dec` set up for it (initialized once per thread, then updated).
    exr_result_t start(std::size_t i, exr_chunk_info_t& ci, exr_decode_pipeline_t& dec, bool& init) const {
        exr_result_t rv = L.storage == EXR_STORAGE_TILED
                              ? exr_read_tile_chunk_info(f.ctx, L.part, chunks.list[i].a, chunks.list[i].b, L.lx, L.ly, &ci)
                              : exr_read_scanline_chunk_info(f.ctx, L.part, chunks.list[i].a, &ci);
        // The core copies an uncompressed chunk's bytes as stored: a short one would leave
        // pixels zero without a word (a lying byte count in the chunk header).
        if (rv == EXR_ERR_SUCCESS && comp == EXR_COMPRESSION_NONE && ci.packed_size != ci.unpacked_size) {
            rv = EXR_ERR_BAD_CHUNK_LEADER;
            g_exr_message = fmt::format("uncompressed chunk holds {} bytes, its pixels need {}", ci.packed_size,
                                        ci.unpacked_size);
        }
        if (rv == EXR_ERR_SUCCESS) rv = init ? exr_decoding_update(f.ctx, L.part, &ci, &dec)
                                             : exr_decoding_initialize(f.ctx, L.part, &ci, &dec);
        if (rv == EXR_ERR_SUCCESS) init = true;
        return rv;
    }

    // Each channel decoded into the block at (x0, y0) of the level.
    void point_channels(exr_decode_pipeline_t& dec, long long x0, long long y0) const {
        for (int c = 0; c < dec.channel_count; ++c) {
            exr_coding_channel_info_t& oc = dec.channels[c];
            int ours = -1;
            for (std::size_t k = 0; k < L.names.size(); ++k)
                if (L.names[k] == oc.channel_name) ours = file_to_ours[k];
            if (ours < 0) {
                oc.decode_to_ptr = nullptr;
                continue;
            }
            oc.decode_to_ptr = base + std::size_t(y0 - ybase) * row_bytes + (std::size_t(x0) * nc + ours) * esize;
            oc.user_pixel_stride = nc * esize;
            oc.user_line_stride = int32_t(row_bytes);
            oc.user_bytes_per_element = int16_t(esize);
            oc.user_data_type = user_type;
        }
    }

    // Chunk i decoded into its block, which it must fill exactly: the image is not zero-filled.
    exr_result_t decode(std::size_t i, exr_decode_pipeline_t& dec, bool& init) const {
        exr_chunk_info_t ci{};
        exr_result_t rv = start(i, ci, dec, init);
        if (rv != EXR_ERR_SUCCESS) return rv;
        const int32_t tw = chunks.tw, th = chunks.th, lines = chunks.lines;
        // Chunk origin within the level: tiles count from 0, scanlines from the data window.
        const long long x0 = L.storage == EXR_STORAGE_TILED ? (long long)chunks.list[i].a * tw : ci.start_x - L.dw.min.x;
        const long long y0 = L.storage == EXR_STORAGE_TILED ? (long long)chunks.list[i].b * th : ci.start_y - L.dw.min.y;
        const long long want_w = L.storage == EXR_STORAGE_TILED ? std::min<long long>(tw, L.width - x0) : L.width;
        const long long want_h = std::min<long long>(L.storage == EXR_STORAGE_TILED ? th : lines, L.height - y0);
        const bool placed = L.storage == EXR_STORAGE_TILED || ci.start_y == chunks.list[i].a;
        if (x0 < 0 || y0 < 0 || !placed || ci.width != want_w || ci.height != want_h) {
            g_exr_message = "chunk outside the data window";
            return EXR_ERR_BAD_CHUNK_LEADER;
        }
        point_channels(dec, x0, y0);
        rv = exr_decoding_choose_default_routines(f.ctx, L.part, &dec);
        if (dec.decompress_fn && (comp == EXR_COMPRESSION_ZIP || comp == EXR_COMPRESSION_ZIPS))
            dec.decompress_fn = inflate_zip;
        else if (dec.decompress_fn && comp == EXR_COMPRESSION_PXR24 && own_pxr24(dec))
            dec.decompress_fn = inflate_pxr24;
        else if (dec.decompress_fn && ci.packed_size == ci.unpacked_size) dec.decompress_fn = copy_stored;
        if (rv == EXR_ERR_SUCCESS) rv = exr_decoding_run(f.ctx, L.part, &dec);
        return rv;
    }

    // Every chunk, in parallel; the first failure's reason, or "".
    std::string run() const {
        std::string failure;
        std::mutex failure_mutex;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks.list.size(), 4), [&](const tbb::blocked_range<std::size_t>& r) {
            exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
            bool init = false;
            for (std::size_t i = r.begin(); i < r.end(); ++i) {
                const exr_result_t rv = decode(i, dec, init);
                if (rv != EXR_ERR_SUCCESS) {
                    std::lock_guard<std::mutex> lock(failure_mutex);
                    if (failure.empty())
                        failure = g_exr_message.empty() ? exr_get_default_error_message(rv) : g_exr_message;
                    break;
                }
            }
            if (init) exr_decoding_destroy(f.ctx, &dec);
        });
        return failure;
    }
};

}  // namespace

std::vector<int> standard_channel_order(const std::vector<std::string>& names) {
    std::vector<int> order(names.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = int(i);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return channel_rank(names[a]) < channel_rank(names[b]); });
    return order;
}

ImageInfo probe_exr(const std::string& path, const ReadOptions& opt) {
    Context f(path);
    const Layout L = describe(f, opt);
    ImageInfo info;
    info.format = "openexr";
    info.spec = spec_of(f, L, opt);
    exr_get_count(f.ctx, &info.subimages);
    info.levels = L.level_sizes;
    info.tiled = L.storage == EXR_STORAGE_TILED;
    return info;
}

bool exr_core_decodes(const std::string& path, const ReadOptions& opt) {
    // OpenEXR 3.1's core has no DWA decoder (internal_dwa.c: "not yet implemented"): OIIO's
    // plugin reads those parts through OpenEXR's C++ library. Unreadable headers stay ours.
    int major = 0, minor = 0, patch = 0;
    exr_get_library_version(&major, &minor, &patch, nullptr);
    if (major > 3 || (major == 3 && minor >= 2)) return true;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = on_error;
    exr_context_t ctx = nullptr;
    exr_compression_t c = EXR_COMPRESSION_NONE;
    const bool read = exr_start_read(&ctx, path.c_str(), &init) == EXR_ERR_SUCCESS &&
                      exr_get_compression(ctx, opt.subimage, &c) == EXR_ERR_SUCCESS;
    if (ctx) exr_finish(&ctx);
    g_exr_message.clear();
    return !read || (c != EXR_COMPRESSION_DWAA && c != EXR_COMPRESSION_DWAB);
}

Image read_exr(const std::string& path, const ReadOptions& opt) {
    Context f(path);
    const Layout L = describe(f, opt);
    ImageSpec spec = spec_of(f, L, opt);
    const DataType st = opt.keep_storage ? L.type : DataType::float32;
    const exr_compression_t comp = check_file_holds(f, L, spec, path);
    Image img(spec, st, Uninitialized{});  // every chunk's block is checked below
    const Chunks chunks = level_chunks(f, L, path);
    const std::string failure =
        ChunkDecoder(f, L, chunks, comp, static_cast<unsigned char*>(img.raw()), img.channels(), st).run();
    if (!failure.empty()) throw Error(path, "corrupt pixel data (" + failure + ")");
    return img;
}

namespace {

// A level decoded a band at a time (RowReader): scanline bands are whole chunks (several, so
// the chunks of a band decode in parallel), tiled bands one row of tiles.
class ExrBands : public BandSource {
public:
    ExrBands(const std::string& path, const ReadOptions& opt) : f_(path) {
        ReadOptions whole = opt;
        whole.max_memory = SIZE_MAX;  // the image is never held: the band is checked below
        L_ = describe(f_, whole);
        spec = spec_of(f_, L_, opt);
        type = opt.keep_storage ? L_.type : DataType::float32;
        comp_ = check_file_holds(f_, L_, spec, path);
        all_ = level_chunks(f_, L_, path);
        const int lines = L_.storage == EXR_STORAGE_TILED ? all_.th : all_.lines;
        band_rows = L_.storage == EXR_STORAGE_TILED ? lines : lines * std::max(4, (64 + lines - 1) / lines);
        band_rows = std::min(band_rows, L_.height);
        // The core's buffers per decoding thread: a packed and an unpacked chunk.
        const double chunk = double(L_.storage == EXR_STORAGE_TILED ? all_.tw : L_.width) * lines * spec.channels * 4;
        codec_bytes = std::size_t(2 * chunk * tbb::this_task_arena::max_concurrency());
        require_memory(path, double(codec_bytes) + double(band_rows) * L_.width * spec.channels * type_size(type) * 2,
                       opt.max_memory, "streaming");
    }

    void decode(int y0, int rows, unsigned char* dst) override {
        Chunks band{{}, all_.tw, all_.th, all_.lines};
        if (L_.storage == EXR_STORAGE_TILED) {
            for (int tx = 0; tx < (L_.width + all_.tw - 1) / all_.tw; ++tx) band.list.push_back({tx, y0 / all_.th});
        } else {
            for (long long y = L_.dw.min.y + y0; y < (long long)L_.dw.min.y + y0 + rows; y += all_.lines)
                band.list.push_back({int(y), 0});
        }
        ChunkDecoder d(f_, L_, band, comp_, dst, spec.channels, type);
        d.ybase = y0;
        const std::string failure = d.run();
        if (!failure.empty()) throw Error(f_.path, "corrupt pixel data (" + failure + ")");
    }

private:
    Context f_;
    Layout L_;
    exr_compression_t comp_ = EXR_COMPRESSION_NONE;
    Chunks all_;
};

}  // namespace

std::unique_ptr<BandSource> exr_bands(const std::string& path, const ReadOptions& opt) {
    return std::make_unique<ExrBands>(path, opt);
}

}  // namespace parvo::detail
