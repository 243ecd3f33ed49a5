// Plain (scanline) OpenEXR written by parvo: OpenEXR's C core for the header and chunk table,
// our ZIP encoding (io_exr_chunks.h) in parallel bands. The file is the one OIIO 2.4's writer
// makes from write_oiio's spec (types, windows, channels, header attributes), which compressed
// serially with zlib and cost a plugin load besides: 8 of mksat's 10 seconds.
#include "io_exr_chunks.h"
#include "io_internal.h"

#include <Imath/half.h>
#include <fmt/format.h>
#include <parvo/detail/simd.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <optional>
#include <set>

namespace parvo::detail {

namespace {

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// OIIO's own names (compared in any case) and what its EXR writer makes of a string value:
// renamed, or "" dropped (the typed ones refuse a string: "type mismatch").
const std::map<std::string, std::string>& oiio_renames() {
    static const std::map<std::string, std::string> m = {
        {"worldtocamera", ""}, {"worldtondc", ""}, {"worldtoscreen", ""}, {"datetime", "capDate"},
        {"capdate", "capDate"}, {"imagedescription", "comments"}, {"description", "comments"},
        {"comments", "comments"}, {"copyright", "owner"}, {"owner", "owner"}, {"xdensity", ""},
        {"exposuretime", ""}, {"exptime", ""}, {"fnumber", ""}, {"aperture", ""},
        {"openexr:dwacompressionlevel", ""}, {"dwacompressionlevel", ""}, {"smpte:timecode", ""},
        {"timecode", ""}, {"smpte:keycode", ""}, {"keycode", ""}, {"yresolution", ""}, {"planarconfig", ""},
        {"type", ""}, {"tiles", ""}, {"chunkcount", ""}, {"maxsamplesperpixel", ""}, {"openexr:roundingmode", ""}};
    return m;
}

// Keys whose effect is more than a string attribute (compression, line order, MIP levels,
// aspect fix-ups, the part name), and OpenEXR's typed standard attributes as strings: OIIO
// writes those files.
bool oiio_decides(const std::string& key, const std::string& exr_name) {
    static const std::set<std::string> keys = {"compression", "openexr:lineorder", "textureformat", "xresolution",
                                               "pixelaspectratio", "name", "oiio:subimagename"};
    static const std::set<std::string> typed = {
        "name", "version", "envmap", "multiView", "deepImageState", "originalDataWindow", "adoptedNeutral",
        "chromaticities", "whiteLuminance", "utcOffset", "longitude", "latitude", "altitude", "focus", "isoSpeed",
        "framesPerSecond", "imageCounter", "preview", "idManifest", "tiledesc"};
    return keys.count(lower(key)) || typed.count(exr_name) || key.size() > 255 || key.find('\0') != std::string::npos;
}

// Where OIIO puts metadata key `k` ("" = dropped); nullopt: only OIIO knows.
std::optional<std::string> exr_name_for(const std::string& k) {
    static const std::set<std::string> header = {"channels", "compression", "dataWindow", "displayWindow",
                                                 "lineOrder", "pixelAspectRatio", "screenWindowCenter",
                                                 "screenWindowWidth"};
    const std::string lk = lower(k);
    const auto r = oiio_renames().find(lk);
    std::string name = r != oiio_renames().end() ? r->second : k;
    if (oiio_decides(k, name)) return std::nullopt;
    if (name.empty() || header.count(name)) return "";  // OpenEXR refuses a string there: dropped
    if (lk.rfind("oiio:", 0) == 0)
        return lk == "oiio:constantcolor" || lk == "oiio:averagecolor" || lk == "oiio:sha-1" ? name : "";
    const auto colon = lk.find(':');
    if (colon == std::string::npos) return name;
    const std::string prefix = lk.substr(0, colon);
    if (prefix == "parvo" || prefix == "openexr") return name;
    if (prefix == "tiff" || prefix == "png" || prefix == "jpeg") return "";  // another format's
    return std::nullopt;  // a prefix OIIO drops only if it names one of its plugins
}

// The string attributes OIIO's EXR writer puts in the header for write_oiio's spec of `s`
// (which leaves out "compression" and "oiio:*" and adds colour space and alpha flags OIIO then
// drops); a later key mapping to the same name wins, as in its header. nullopt: OIIO decides.
// Unlike OIIO, no capDate of now when there is no DateTime: the same input gives the same bytes.
std::optional<std::map<std::string, std::string>> header_attributes(const ImageSpec& s) {
    std::map<std::string, std::string> out;
    std::set<std::string> seen;
    for (const auto& [k, v] : s.metadata) {
        if (k == "compression" || k.rfind("oiio:", 0) == 0 || k.empty()) continue;
        if (!seen.insert(lower(k)).second) return std::nullopt;  // OIIO's spec keeps one of "Key", "key"
        const auto name = exr_name_for(k);
        if (!name) return std::nullopt;
        if (!name->empty()) out[*name] = v.c_str();  // a C string there too
    }
    return out;
}

// OIIO's conversion to float (convert_to_float: integers times 1/max in float, half by table).
void oiio_floats(const void* src, DataType t, std::size_t n, float* out) {
    auto scale = [&](auto* p, float k) {
        for (std::size_t i = 0; i < n; ++i) out[i] = float(p[i]) * k;
    };
    switch (t) {
        case DataType::uint8: scale(static_cast<const uint8_t*>(src), 1.f / 255.f); break;
        case DataType::uint16: scale(static_cast<const uint16_t*>(src), 1.f / 65535.f); break;
        case DataType::uint32: scale(static_cast<const uint32_t*>(src), 1.f / 4294967295.f); break;
        case DataType::half: {  // Imath's table, as OIIO: F16C would quiet signalling NaNs
            const auto* p = static_cast<const uint16_t*>(src);
            for (std::size_t i = 0; i < n; ++i) out[i] = imath_half_to_float(p[i]);
            break;
        }
        case DataType::float32: std::memcpy(out, src, n * 4); break;
        case DataType::float64: scale(static_cast<const double*>(src), 1.f); break;  // OIIO's cast
    }
}

// libdeflate's level 1, not OpenEXR's 4: twice the speed, and within 3% of OIIO's zlib-4 files
// (mksat's 512 MiB table +1.5%, a marble texture +3%, normals +1.4%, RGBA half photos 0%);
// level 4 took 8 s of CPU for mksat's table.
constexpr int kScanlineZipLevel = 1;

// Channel c of an interleaved row, as stored (a fixed size per sample: no memcpy call each).
template <class T> void gather(const unsigned char* row, int width, int nc, int c, unsigned char* dst) {
    for (int x = 0; x < width; ++x) {
        T v;
        std::memcpy(&v, row + (std::size_t(x) * nc + c) * sizeof(T), sizeof(T));
        std::memcpy(dst + std::size_t(x) * sizeof(T), &v, sizeof(T));
    }
}

struct Layout {
    exr_pixel_type_t pt;
    std::size_t es;  // bytes a sample in the file
    bool direct;     // samples copied as stored
    int lines;       // per chunk
    bool zip;
    bool pxr24;      // PXR24 (half and uint32 only: lossless) rather than zip
    int level;       // libdeflate's, when zip or pxr24
};

// Chunks packed (per line, each file channel's samples), deflated in parallel bands, written
// in order. Buffers are per thread; a band holds chunks worth about 1 MiB raw.
struct ScanlineWriter {
    CoreWriter& w;
    const ImageRows& img;
    const int width, height, nc;
    const Layout L;
    int part, y0;
    std::vector<int> order;
    std::size_t chunk_raw;
    int chunks, per_band;
    tbb::enumerable_thread_specific<Deflater> deflaters{L.level};
    tbb::enumerable_thread_specific<Bytes> raws;
    tbb::enumerable_thread_specific<std::vector<float>> rows;
    tbb::enumerable_thread_specific<std::vector<uint16_t>> halves;

    ScanlineWriter(CoreWriter& w, const ImageRows& img, const Layout& L, int part)
        : w(w), img(img), width(img.spec.width), height(img.spec.height), nc(img.spec.channels), L(L), part(part),
          y0(img.spec.data_window.y), order(exr_channel_order(img.spec.channel_names)),
          chunk_raw(std::size_t(width) * nc * L.es * L.lines), chunks((height + L.lines - 1) / L.lines),
          per_band(int(std::clamp<std::size_t>((std::size_t(1) << 20) / chunk_raw, 1, 256))) {}

    // Image row y into dst as the file stores a line: channel by channel in file order.
    void pack_line(int y, unsigned char* dst) {
        const int wd = width;
        const auto* src = static_cast<const unsigned char*>(img.row(y));
        if (!L.direct) src = converted(src);
        for (int k = 0; k < nc; ++k, dst += std::size_t(wd) * L.es) {
            if (L.es == 4) gather<uint32_t>(src, wd, nc, order[std::size_t(k)], dst);
            else gather<uint16_t>(src, wd, nc, order[std::size_t(k)], dst);
        }
    }

    // A row in the file's type (float or half), as OIIO converts it; a per-thread buffer.
    const unsigned char* converted(const unsigned char* src) {
        std::vector<float>& row = rows.local();
        row.resize(std::size_t(width) * nc);
        oiio_floats(src, img.storage, row.size(), row.data());
        if (L.pt == EXR_PIXEL_FLOAT) return reinterpret_cast<const unsigned char*>(row.data());
        std::vector<uint16_t>& h = halves.local();
        h.resize(row.size());
        static const bool fast = simd::available();
        if (fast) simd::float_to_half(row.data(), h.data(), row.size());
        else
            for (std::size_t i = 0; i < row.size(); ++i) h[i] = imath_float_to_half(row[i]);
        return reinterpret_cast<const unsigned char*>(h.data());
    }

    void encode_band(int band, Band& b) {
        Bytes& raw = raws.local();
        raw.resize(chunk_raw);
        const std::size_t line = chunk_raw / L.lines;
        for (int ch = band * per_band; ch < std::min(chunks, (band + 1) * per_band); ++ch) {
            const int first = ch * L.lines, n = std::min(L.lines, height - first);
            for (int i = 0; i < n; ++i) pack_line(first + i, raw.data() + line * i);
            if (L.pxr24) pxr24_chunk(deflaters.local(), raw.data(), line * n, std::size_t(width), L.es, b.data);
            else if (L.zip) zip_chunk(deflaters.local(), raw.data(), line * n, b.data);
            else b.data.insert(b.data.end(), raw.data(), raw.data() + line * n);
            b.ends.push_back(b.data.size());
        }
    }

    void write_band(int i, const Band& b) {
        for (std::size_t j = 0; j < b.ends.size(); ++j) {
            const std::size_t from = j ? b.ends[j - 1] : 0;
            const int y = y0 + (i * per_band + int(j)) * L.lines;
            w.check(exr_write_scanline_chunk(w.ctx, part, y, b.data.data() + from, b.ends[j] - from),
                    "cannot write a scanline chunk");
        }
    }
    int bands() const { return (chunks + per_band - 1) / per_band; }

    void run() {
        std::vector<Band> slots(band_slots());
        run_bands(bands(), slots, [&](int i, Band& b) { encode_band(i, b); },
                  [&](int i, const Band& b) { write_band(i, b); });
    }
};

// The part's header, as OIIO's spec_to_header makes it from write_oiio's spec.
int write_header(CoreWriter& w, const ImageSpec& s, const Layout& L, exr_compression_t comp,
                 const std::map<std::string, std::string>& attrs) {
    int part = 0;
    w.check(exr_add_part(w.ctx, nullptr, EXR_STORAGE_SCANLINE, &part), "cannot add the image part");
    const Window& d = s.data_window;
    const Window& f = s.display_window;
    const int fw = f.width > 0 ? f.width : s.width, fh = f.height > 0 ? f.height : s.height;
    const exr_attr_box2i_t dw{{d.x, d.y}, {d.x + s.width - 1, d.y + s.height - 1}};
    const exr_attr_box2i_t disp{{f.x, f.y}, {f.x + fw - 1, f.y + fh - 1}};
    const exr_attr_v2f_t centre{0.f, 0.f};
    w.check(exr_initialize_required_attr(w.ctx, part, &disp, &dw, 1.f, &centre, 1.f, EXR_LINEORDER_INCREASING_Y, comp),
            "cannot set the header");
    for (const auto& n : s.channel_names)
        w.check(exr_add_channel(w.ctx, part, n.c_str(), L.pt, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1),
                "cannot add a channel");
    for (const auto& [k, v] : attrs) w.check(exr_attr_set_string(w.ctx, part, k.c_str(), v.c_str()), "bad attribute");
    w.check(exr_write_header(w.ctx), "cannot write the header");
    int32_t lines = 0;
    w.check(exr_get_scanlines_per_chunk(w.ctx, part, &lines), "no chunk size");
    if (lines != L.lines) throw Error(w.shown, fmt::format("OpenEXR puts {} lines in a chunk, not {}", lines, L.lines));
    return part;
}

// Channel names OIIO would write as given: present, distinct, within OpenEXR's 255 bytes.
bool plain_names(const ImageSpec& s) {
    const int channels = s.channels;
    if (int(s.channel_names.size()) != channels) return false;
    const std::set<std::string> distinct(s.channel_names.begin(), s.channel_names.end());
    if (int(distinct.size()) != channels) return false;
    for (const auto& n : s.channel_names)
        if (n.empty() || n.size() > 255 || n.find('\0') != std::string::npos) return false;
    return true;
}

}  // namespace

namespace {

// How write_exr_scanline writes an image; nullopt where OIIO must decide.
struct Plan {
    Layout L{};
    exr_compression_t comp = EXR_COMPRESSION_NONE;
    std::map<std::string, std::string> attrs;
};

std::optional<Plan> plan(const std::string& file, const ImageSpec& s, DataType storage, const WriteOptions& opt) {
    const std::string ext = file_extension(file);
    if ((ext != "exr" && ext != "sxr" && ext != "mxr") || s.width <= 0 || s.height <= 0 || s.channels <= 0 ||
        opt.tile_width > 0 || !(core_encodes(opt.compression) || opt.compression == "pxr24") || !plain_names(s))
        return std::nullopt;
    // OIIO's EXR types: uint32 stays, float and double become float, the rest half.
    const DataType type = opt.type ? *opt.type : s.original_type;
    Plan p;
    Layout& L = p.L;
    L.pt = type == DataType::uint32 ? EXR_PIXEL_UINT
           : type == DataType::float32 || type == DataType::float64 ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF;
    if (L.pt == EXR_PIXEL_UINT && storage != DataType::uint32) return std::nullopt;  // OIIO's rounding via double
    L.es = L.pt == EXR_PIXEL_HALF ? 2 : 4;
    L.direct = storage == (L.pt == EXR_PIXEL_HALF ? DataType::half
                           : L.pt == EXR_PIXEL_UINT ? DataType::uint32 : DataType::float32);
    L.pxr24 = opt.compression == "pxr24";
    if (L.pxr24 && L.pt == EXR_PIXEL_FLOAT) return std::nullopt;  // floats rounded to 24 bits: OIIO's
    L.zip = !L.pxr24 && opt.compression != "none";
    const auto [zip_name, level] = L.zip ? exr_zip(opt.compression, kScanlineZipLevel)
                                         : std::pair<std::string, int>{"", kScanlineZipLevel};
    L.level = level;
    L.lines = L.pxr24 || zip_name == "zip" ? 16 : 1;  // PXR24's chunks are ZIP's 16 lines
    p.comp = L.pxr24 ? EXR_COMPRESSION_PXR24
             : !L.zip ? EXR_COMPRESSION_NONE : L.lines == 16 ? EXR_COMPRESSION_ZIP : EXR_COMPRESSION_ZIPS;
    auto attrs = header_attributes(s);
    if (!attrs) return std::nullopt;
    p.attrs = std::move(*attrs);
    return p;
}

template <class F> void writing(const std::string& file, const std::string& shown, F f) {
    try {
        f();
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw Error(shown, "out of memory while writing");
    } catch (const std::exception& e) {
        throw Error(shown, one_line(e.what(), file, shown));
    }
}

// A row sink's memory: K slots of a band's rows and its encoded chunks (at most about as
// large), and each thread's packing and deflate buffers.
std::size_t sink_bytes(std::size_t row_bytes, int band_lines, std::size_t chunk_raw) {
    return band_slots() * row_bytes * std::size_t(band_lines) * 2 +
           chunk_raw * 3 * std::size_t(tbb::this_task_arena::max_concurrency());
}

// The same chunks as write_exr_scanline, from rows pushed in order: each band's rows copied into
// one of K slots and encoded on the TBB pool; when K are in flight they are waited for and
// written in order (a task_group, so a single-threaded arena still runs them).
class ExrRowSink final : public RowSink {
public:
    ExrRowSink(const std::string& file, const std::string& shown, const ImageSpec& s, DataType storage, Plan p)
        : file_(file), w_(file, shown), rows_{s, storage, [this](int y) { return row(y); }},
          rb_(std::size_t(s.width) * s.channels * type_size(storage)) {
        part_ = write_header(w_, s, p.L, p.comp, p.attrs);
        sw_.emplace(w_, rows_, p.L, part_);
        lines_ = sw_->per_band * p.L.lines;
        slots_.resize(band_slots());
        c_ = {s.height, lines_, int(slots_.size())};
        band_rows_.resize(slots_.size());
        for (auto& r : band_rows_) r.resize(rb_ * std::size_t(std::min(lines_, s.height)));
        working = sink_bytes(rb_, std::min(lines_, s.height), sw_->chunk_raw);
    }
    ~ExrRowSink() override {
        try {
            tg_->wait();
        } catch (...) {  // already failed: the file is discarded
        }
    }

    void write(int n, const void* src) override {
        c_.push(n, static_cast<const unsigned char*>(src), rb_, [this](int y) { return row(y); },
                [this](int i) { submit(i); }, [this] { drain(); });
    }

    void finish() override {
        writing(file_, w_.shown, [&] {
            drain();
            w_.finish();
        });
    }

private:
    unsigned char* row(int y) {
        return band_rows_[std::size_t(y / lines_) % slots_.size()].data() + std::size_t(y % lines_) * rb_;
    }
    void submit(int i) {
        tg_->run([this, i] {
            Band& b = slots_[std::size_t(i) % slots_.size()];
            b.data.clear();
            b.ends.clear();
            sw_->encode_band(i, b);
        });
    }
    void drain() {
        writing(file_, w_.shown, [&] {
            tg_->wait();
            for (; c_.written < c_.submitted; ++c_.written)
                sw_->write_band(c_.written, slots_[std::size_t(c_.written) % slots_.size()]);
        });
    }

    std::string file_;
    CoreWriter w_;
    ImageRows rows_;
    std::size_t rb_;
    int part_ = 0, lines_ = 1;
    BandCursor c_;
    std::optional<ScanlineWriter> sw_;
    std::vector<Band> slots_;
    std::vector<Bytes> band_rows_;
    std::unique_ptr<tbb::task_group> tg_ = std::make_unique<tbb::task_group>();  // its destructor may throw
};

}  // namespace

std::unique_ptr<RowSink> exr_row_sink(const std::string& file, const std::string& shown, const ImageSpec& s,
                                      DataType storage, const WriteOptions& opt) {
    auto p = plan(file, s, storage, opt);
    if (!p) return nullptr;
    std::unique_ptr<RowSink> sink;
    writing(file, shown, [&] { sink = std::make_unique<ExrRowSink>(file, shown, s, storage, std::move(*p)); });
    return sink;
}

std::optional<std::size_t> exr_sink_bytes(const std::string& file, const ImageSpec& s, DataType storage,
                                          const WriteOptions& opt) {
    const auto p = plan(file, s, storage, opt);
    if (!p) return std::nullopt;
    const std::size_t rb = std::size_t(s.width) * s.channels * type_size(storage);
    const std::size_t chunk_raw = std::size_t(s.width) * s.channels * p->L.es * p->L.lines;
    const int per_band = int(std::clamp<std::size_t>((std::size_t(1) << 20) / chunk_raw, 1, 256));
    return sink_bytes(rb, std::min(per_band * p->L.lines, s.height), chunk_raw);
}

bool write_exr_scanline(const std::string& file, const std::string& shown, const ImageRows& img,
                        const WriteOptions& opt) {
    const auto p = plan(file, img.spec, img.storage, opt);
    if (!p) return false;
    writing(file, shown, [&] {
        CoreWriter w(file, shown);
        const int part = write_header(w, img.spec, p->L, p->comp, p->attrs);
        ScanlineWriter(w, img, p->L, part).run();
        w.finish();
    });
    return true;
}

}  // namespace parvo::detail
