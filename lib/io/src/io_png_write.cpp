// parvo's PNG writer (io_png_write.h). libpng deflates one zlib stream on one thread (12 s for a
// 4096² 16-bit normal map whose compute takes 0.2 s); here bands of rows are converted,
// filtered and deflated in parallel, each band a raw deflate stream that a sync flush ends on a
// byte boundary (the last one Z_FINISH), so the bands concatenate into one zlib stream whose
// Adler-32 is combined from theirs, as pigz does. One encoder takes the bands of both paths:
// write_png's (pointers into the image) and a RowWriter's (rows copied as they come), so the
// bytes are the same by construction.
//
// Library: zlib. ISA-L's igzip (Debian's libisal-dev 2.30) deflated filtered rows 3x faster than
// zlib's run-length strategy but, at its best level, 7% (detailed 16-bit normals) to 50% (smooth
// ones) larger, larger than OIIO's files too; Z_RLE came out 1-1.5% smaller than OIIO's level 6
// at 1/8-1/17 of its time (docs/pipelines.md has the table).
#include "io_png_write.h"

#include "band_pipeline.h"
#include "io_internal.h"

#include <Imath/half.h>
#include <libdeflate.h>
#include <parvo/detail/simd.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <limits>
#include <new>
#include <optional>
#include <unistd.h>

namespace parvo::detail {

namespace {

using u8 = unsigned char;

constexpr std::size_t kBandBytes = 256 << 10;  // filtered bytes a band aims at (size within 0.1% of 1 MiB's)
constexpr std::size_t kMaxRow = 256 << 20;     // wider rows go to OIIO (a band's IDAT stays < 2^31)

struct Codec {
    int level = 1;
    int strategy = Z_RLE;  // level 1-9 is all the same to it
    // Matches reach back beyond a row only for the LZ77 strategies: they get the previous
    // band's last 32 KiB as a dictionary.
    bool wants_dictionary() const { return level > 0 && strategy != Z_RLE && strategy != Z_HUFFMAN_ONLY; }
};

Codec png_codec(const std::string& name) {
    if (name.empty() || name == "zip" || name == "deflate" || name == "rle") return {};
    if (name == "none") return {0, Z_DEFAULT_STRATEGY};
    if (name.size() == 5 && name.rfind("zip:", 0) == 0 && name[4] >= '1' && name[4] <= '9')
        return {name[4] - '0', Z_DEFAULT_STRATEGY};
    // OIIO's PNG writer took these zlib strategies, at its level 6.
    if (name == "default") return {6, Z_DEFAULT_STRATEGY};
    if (name == "filtered") return {6, Z_FILTERED};
    if (name == "huffman") return {6, Z_HUFFMAN_ONLY};
    if (name == "fixed") return {6, Z_FIXED};
    throw UsageError("PNG compression '" + name +
                     "' is not one of: none, zip (or rle), zip:1 ... zip:9, default, filtered, huffman, fixed");
}

// The two bytes zlib's deflate() starts a stream with at this level and strategy.
unsigned zlib_header(const Codec& c) {
    const unsigned flevel = c.strategy >= Z_HUFFMAN_ONLY || c.level < 2 ? 0 : c.level < 6 ? 1 : c.level == 6 ? 2 : 3;
    const unsigned h = 0x7800u | flevel << 6;
    return h + 31 - h % 31;
}

// ---- Rows in the file's type, as OIIO 2.4's writer converts them.

// Within a task, convert_type<float, T> (Debian's SSE2 build) rounds runs of four values half
// away from zero and clamps (NaN -> 0); the rest it converts as clamp(v × max ± 0.5). The two
// differ only where v × max is the float just below 0.5 (the second gives 1).
template <class T> T round4(float x) {
    constexpr float mx = float(std::numeric_limits<T>::max());
    if (!(x >= 0.5f)) return T(0);
    const float t = x + 0.5f;  // exact below 2^22; above, clamped anyway
    return t >= mx ? T(mx) : T(t);
}
template <class T> T round1(float x) {
    constexpr float mx = float(std::numeric_limits<T>::max());
    const float s = x + (x < 0 ? -0.5f : 0.5f);
    return !(0.f <= s) ? T(0) : s > mx ? T(mx) : T(s);
}

template <class T> void quantize(const float* f, T* out, std::size_t n, int threads) {
    constexpr float mx = float(std::numeric_limits<T>::max());
    const std::size_t task = std::max<std::size_t>(1, n / (2 * std::size_t(threads)));
    for (std::size_t b = 0; b < n; b += task) {
        const std::size_t e = std::min(n, b + task), v = b + (e - b) / 4 * 4;
        for (std::size_t i = b; i < v; ++i) out[i] = round4<T>(f[i] * mx);
        for (std::size_t i = v; i < e; ++i) out[i] = round1<T>(f[i] * mx);
    }
}

// convert_to_float: integers scaled by a float 1/max, half and double as their float values.
void row_as_float(const u8* src, DataType t, std::size_t n, float* out) {
    auto scaled = [&](auto* p, float scale) {
        for (std::size_t i = 0; i < n; ++i) out[i] = float(p[i]) * scale;
    };
    switch (t) {
        case DataType::uint8: return scaled(src, 1.0f / 255.0f);
        case DataType::uint16: return scaled(reinterpret_cast<const uint16_t*>(src), 1.0f / 65535.0f);
        case DataType::uint32: return scaled(reinterpret_cast<const uint32_t*>(src), 1.0f / float(4294967295u));
        case DataType::float64: return scaled(reinterpret_cast<const double*>(src), 1.0f);
        case DataType::float32: std::memcpy(out, src, n * 4); return;
        case DataType::half: {  // exact either way
            const auto* p = reinterpret_cast<const uint16_t*>(src);
            static const bool fast = simd::available();
            if (fast) simd::half_to_float(p, out, n);
            else
                for (std::size_t i = 0; i < n; ++i) out[i] = imath_half_to_float(p[i]);
        }
    }
}

// PNGOutput::deassociateAlpha at gamma 1, on the converted integers; alpha is the last channel.
template <class T> void divide_by_alpha(T* p, int width, int nc) {
    const unsigned max = std::numeric_limits<T>::max();
    for (int x = 0; x < width; ++x, p += nc)
        if (const unsigned a = p[nc - 1])
            for (int c = 0; c < nc - 1; ++c) p[c] = T(std::min(max, unsigned(p[c]) * max / a));
}

struct RowCoder {
    int width, channels;
    DataType storage;  // of the rows given
    DataType type;     // uint8 or uint16
    bool deassociate;  // OIIO divides by alpha unless the spec says it is unassociated
    int threads;       // OIIO's (which values round which way)
    std::size_t row_bytes() const { return std::size_t(width) * channels * type_size(type); }
    std::size_t source_bytes() const { return std::size_t(width) * channels * type_size(storage); }

    void row(const u8* src, u8* out, std::vector<float>& tmp) const {
        const std::size_t n = std::size_t(width) * channels;
        if (storage == type) {
            std::memcpy(out, src, row_bytes());
        } else {
            tmp.resize(n);
            row_as_float(src, storage, n, tmp.data());
            if (type == DataType::uint8) quantize(tmp.data(), out, n, threads);
            else quantize(tmp.data(), reinterpret_cast<uint16_t*>(out), n, threads);
        }
        if (type == DataType::uint8) {
            if (deassociate) divide_by_alpha(out, width, channels);
            return;
        }
        auto* p = reinterpret_cast<uint16_t*>(out);
        if (deassociate) divide_by_alpha(p, width, channels);
        for (std::size_t i = 0; i < n; ++i) p[i] = uint16_t(p[i] << 8 | p[i] >> 8);  // big-endian
    }
};

// ---- Filters.

constexpr std::size_t kSumBlock = std::size_t(1) << 24;  // 32-bit sums of magnitudes cannot wrap

// The residual of filter K (none, sub, up, average, Paeth) at byte i >= bpp of a row.
template <int K> u8 residual(const u8* __restrict row, const u8* __restrict prev, std::size_t i, std::size_t bpp) {
    const int16_t x = row[i], a = row[i - bpp], b = prev[i], c = prev[i - bpp];
    if constexpr (K == 0) return u8(x);
    if constexpr (K == 1) return u8(x - a);
    if constexpr (K == 2) return u8(x - b);
    if constexpr (K == 3) return u8(x - ((a + b) >> 1));
    // 16-bit lanes and no short cuts: gcc vectorizes this
    const int16_t pa = int16_t(std::abs(b - c)), pb = int16_t(std::abs(a - c)), pc = int16_t(std::abs(a + b - 2 * c));
    const int16_t bc = pb <= pc ? b : c;
    return u8(x - ((pa <= pb) & (pa <= pc) ? a : bc));
}

// A byte read as signed, its magnitude: min(v, -v) as bytes (gcc sums these with psadbw).
inline uint32_t magnitude(u8 v) { return uint32_t(std::abs(int(std::min<u8>(v, u8(-v))) - 0)); }

template <int K> uint64_t cost(const u8* row, const u8* prev, std::size_t n, std::size_t bpp) {
    uint64_t total = 0;
    for (std::size_t b = bpp; b < n; b += kSumBlock) {
        const std::size_t e = std::min(n, b + kSumBlock);
        uint32_t s = 0;
        for (std::size_t i = b; i < e; ++i) s += magnitude(residual<K>(row, prev, i, bpp));
        total += s;
    }
    return total;
}

template <int K> void apply(const u8* row, const u8* prev, std::size_t n, std::size_t bpp, u8* __restrict out) {
    for (std::size_t i = bpp; i < n; ++i) out[i] = residual<K>(row, prev, i, bpp);
}

// libpng's heuristic: of the five filters, the one whose bytes, read as signed, have the
// smallest sum of magnitudes (ties to the lower type), found without storing the candidates.
// `out` gets the type byte and the filtered row.
void filter_row(const u8* row, const u8* prev, std::size_t n, std::size_t bpp, u8* out) {
    using Cost = uint64_t (*)(const u8*, const u8*, std::size_t, std::size_t);
    using Apply = void (*)(const u8*, const u8*, std::size_t, std::size_t, u8*);
    static constexpr Cost costs[] = {cost<0>, cost<1>, cost<2>, cost<3>, cost<4>};
    static constexpr Apply applies[] = {apply<0>, apply<1>, apply<2>, apply<3>, apply<4>};
    const std::size_t head = std::min(bpp, n);
    auto first = [&](int k, std::size_t i) {  // no left neighbour: sub is none, Paeth is up
        return k == 0 || k == 1 ? row[i] : k == 3 ? u8(row[i] - (prev[i] >> 1)) : u8(row[i] - prev[i]);
    };
    int type = 0;
    uint64_t least = 0;
    for (int k = 0; k < 5; ++k) {
        uint64_t c = costs[k](row, prev, n, bpp);
        for (std::size_t i = 0; i < head; ++i) c += magnitude(first(k, i));
        if (k == 0 || c < least) least = c, type = k;
    }
    out[0] = u8(type);
    for (std::size_t i = 0; i < head; ++i) out[1 + i] = first(type, i);
    applies[type](row, prev, n, bpp, out + 1);
}

// ---- Bands.

struct Plan {
    RowCoder coder;
    Codec codec;
    std::string head;  // the signature and every chunk before IDAT
    int height, rows_per_band, bands, dict_rows;
    // Band i reads rows [first_row(i), end_row(i)): its own, the previous band's last dict_rows
    // (a deflate dictionary) and the row above those (the filters' previous row).
    int first_row(int i) const { return std::max(0, std::max(0, i * rows_per_band - dict_rows) - 1); }
    int end_row(int i) const { return std::min(height, (i + 1) * rows_per_band); }
};

// How write_png writes rows of `spec`; nullopt where OIIO must decide.
std::optional<Plan> png_plan(const std::string& file, const ImageSpec& s, DataType storage, const WriteOptions& opt) {
    const int nc = s.channels;
    if (file_extension(file) != "png" || s.width <= 0 || s.height <= 0 || nc < 1 || nc > 4 || opt.tile_width > 0)
        return std::nullopt;
    const Codec codec = png_codec(opt.compression);
    DataType type = opt.type ? *opt.type : s.original_type;
    if (type != DataType::uint8 && type != DataType::uint16) type = DataType::uint8;  // PNGOutput::open
    // OIIO's writer makes the alpha channel the last of 2 or 4 and divides by it unless the
    // spec says the alpha is unassociated (write_oiio's oiio:UnassociatedAlpha).
    const bool deassociate = (nc == 2 || nc == 4) && !(s.alpha_channel >= 0 && !s.alpha_premultiplied);
    const RowCoder coder{s.width, nc, storage, type, deassociate, oiio_threads()};
    const std::size_t fb = coder.row_bytes() + 1;
    if (fb > kMaxRow) return std::nullopt;
    std::optional<std::string> head = png_head(s, type, nc);
    if (!head) return std::nullopt;
    const int rows = int(std::max<std::size_t>(1, std::min<std::size_t>(kBandBytes / fb, std::size_t(s.height))));
    return Plan{coder, codec, std::move(*head), s.height, rows, (s.height + rows - 1) / rows,
                codec.wants_dictionary() ? int((32768 + fb - 1) / fb) : 0};
}

struct Scratch {
    Bytes rows, filtered, zeros;
    std::vector<float> tmp;
};

struct Zlib {
    z_stream z{};
    explicit Zlib(const Codec& c) {
        if (deflateInit2(&z, c.level, Z_DEFLATED, -15, 8, c.strategy) != Z_OK) throw std::bad_alloc();
    }
    ~Zlib() { deflateEnd(&z); }
    Zlib(const Zlib&) = delete;
};

struct BandSum {
    uint32_t adler = 1, crc = 0;  // of the band's filtered rows; of its chunk's type and data
    std::size_t length = 0;       // filtered bytes
};

// Band i's rows (src[k]: row first_row(i) + k) filtered into s.filtered, the dictionary rows
// first. Returns where band i's own rows start.
std::size_t filter_band(const Plan& p, int i, const u8* const* src, Scratch& s) {
    const int y0 = i * p.rows_per_band, y1 = p.end_row(i);
    const int d0 = std::max(0, y0 - p.dict_rows), c0 = p.first_row(i);
    const std::size_t rb = p.coder.row_bytes(), fb = rb + 1;
    const std::size_t bpp = std::size_t(p.coder.channels) * type_size(p.coder.type);
    s.rows.resize(std::size_t(y1 - c0) * rb);
    s.filtered.resize(std::size_t(y1 - d0) * fb);
    for (int y = c0; y < y1; ++y) p.coder.row(src[y - c0], s.rows.data() + std::size_t(y - c0) * rb, s.tmp);
    if (d0 == 0 && s.zeros.size() != rb) s.zeros.assign(rb, 0);
    for (int y = d0; y < y1; ++y) {
        const u8* row = s.rows.data() + std::size_t(y - c0) * rb;
        filter_row(row, y ? row - rb : s.zeros.data(), rb, bpp, s.filtered.data() + std::size_t(y - d0) * fb);
    }
    return std::size_t(y0 - d0) * fb;
}

// Band i as one IDAT chunk in b.data, less its CRC (the write stage may append the stream's
// Adler-32 to the last one): length (patched later), type, zlib header on band 0, deflate data.
void encode_band(const Plan& p, int i, const u8* const* src, Band& b, Scratch& s, z_stream& z, BandSum& sum) {
    const std::size_t from = filter_band(p, i, src, s), len = s.filtered.size() - from;
    const u8* data = s.filtered.data() + from;
    sum.adler = uint32_t(libdeflate_adler32(1, data, len));
    sum.length = len;
    if (deflateReset(&z) != Z_OK) throw std::bad_alloc();
    if (from > 0) {
        const std::size_t d = std::min<std::size_t>(from, 32768);
        deflateSetDictionary(&z, data - d, uInt(d));
    }
    b.data.resize(8);
    std::memcpy(b.data.data() + 4, "IDAT", 4);
    if (i == 0) {
        const unsigned h = zlib_header(p.codec);
        b.data.push_back(u8(h >> 8));
        b.data.push_back(u8(h));
    }
    const bool last = i + 1 == p.bands;
    z.next_in = const_cast<u8*>(data);
    z.avail_in = uInt(len);
    std::size_t at = b.data.size();
    for (;;) {
        b.data.resize(at + deflateBound(&z, z.avail_in) + 64);
        z.next_out = b.data.data() + at;
        z.avail_out = uInt(b.data.size() - at);
        const int r = deflate(&z, last ? Z_FINISH : Z_SYNC_FLUSH);
        at = b.data.size() - z.avail_out;
        if (r == Z_STREAM_END || (!last && r == Z_OK && z.avail_in == 0 && z.avail_out > 0)) break;
        if (r != Z_OK && r != Z_BUF_ERROR) throw std::runtime_error("zlib's deflate failed");
    }
    b.data.resize(at);
    sum.crc = uint32_t(libdeflate_crc32(0, b.data.data() + 4, b.data.size() - 4));
}

// ---- Output.

class OutFile {
public:
    OutFile(const std::string& path, const std::string& shown) : shown_(shown) {
        fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        if (fd_ < 0) throw Error(shown_, std::strerror(errno));
    }
    ~OutFile() {
        if (fd_ >= 0) ::close(fd_);
    }
    OutFile(const OutFile&) = delete;
    void write(const void* data, std::size_t n) {
        const char* p = static_cast<const char*>(data);
        while (n > 0) {
            const ssize_t w = ::write(fd_, p, n);
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) throw Error(shown_, std::strerror(w < 0 ? errno : EIO));
            p += w, n -= std::size_t(w);
        }
    }
    void close() {
        const int r = ::close(fd_);
        fd_ = -1;
        if (r != 0) throw Error(shown_, std::strerror(errno));
    }

private:
    int fd_ = -1;
    std::string shown_;
};

void put32(u8* p, uint32_t v) {
    for (int i = 0; i < 4; ++i) p[i] = u8(v >> (24 - 8 * i));
}

// The one encoder of both paths: bands given in order as pointers to their rows, each encoded on
// the TBB pool in one of K slots (a task_group each, so reusing a slot waits for its own band
// alone), written in order by the caller's thread as slots are reused and at finish().
class PngEncoder {
public:
    struct Slot {
        std::vector<const u8*> rows;  // rows [first_row(i), end_row(i)) of its band i
        Bytes copy;                   // a row sink's copy of them
        Band band;
        BandSum sum;
        std::unique_ptr<tbb::task_group> tasks = std::make_unique<tbb::task_group>();
    };

    PngEncoder(const std::string& file, const std::string& shown, Plan p)
        : p_(std::move(p)), out_(file, shown), zlib_(p_.codec), slots_(band_slots()) {
        out_.write(p_.head.data(), p_.head.size());
    }
    ~PngEncoder() {
        for (Slot& s : slots_) try {
                s.tasks->wait();
            } catch (...) {  // already failed: the file is discarded
            }
    }
    PngEncoder(const PngEncoder&) = delete;
    const Plan& plan() const { return p_; }

    // Band i's slot, once the band K before it is written, its rows sized for the caller to point.
    Slot& reserve(int i) {
        if (i >= int(slots_.size())) write_through(i - int(slots_.size()) + 1);
        Slot& s = slot(i);
        s.rows.resize(std::size_t(p_.end_row(i) - p_.first_row(i)));
        return s;
    }
    void submit(int i) {
        Slot& s = slot(i);
        s.tasks->run([this, i, &s] {
            s.band.data.clear();
            encode_band(p_, i, s.rows.data(), s.band, scratch_.local(), zlib_.local().z, s.sum);
        });
    }
    // Row y as given, while its band's slot is not yet reused (y in one of the last K bands).
    const u8* row(int y) {
        const int i = y / p_.rows_per_band;
        return slot(i).rows[std::size_t(y - p_.first_row(i))];
    }
    void finish() {
        write_through(p_.bands);
        static const u8 iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
        out_.write(iend, sizeof iend);
        out_.close();
    }

    Slot& slot(int i) { return slots_[std::size_t(i) % slots_.size()]; }

private:
    void write_through(int end) {
        for (; written_ < end; ++written_) {
            Slot& s = slot(written_);
            s.tasks->wait();
            write_band(written_, s.band.data, s.sum);
        }
    }
    void write_band(int i, Bytes& b, const BandSum& s) {
        adler_ = i == 0 ? s.adler : uint32_t(adler32_combine(adler_, s.adler, z_off_t(s.length)));
        uint32_t crc = s.crc;
        u8 tail[4];
        if (i + 1 == p_.bands) {  // the stream's Adler-32 ends the last chunk
            put32(tail, adler_);
            b.insert(b.end(), tail, tail + 4);
            crc = uint32_t(libdeflate_crc32(crc, tail, 4));
        }
        put32(b.data(), uint32_t(b.size() - 8));
        put32(tail, crc);
        b.insert(b.end(), tail, tail + 4);
        out_.write(b.data(), b.size());
    }

    Plan p_;
    OutFile out_;
    tbb::enumerable_thread_specific<Scratch> scratch_;
    tbb::enumerable_thread_specific<Zlib> zlib_;
    std::vector<Slot> slots_;
    uint32_t adler_ = 1;
    int written_ = 0;
};

template <class F> void writing(const std::string& shown, F f) {
    try {
        f();
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw Error(shown, "out of memory while writing");
    } catch (const std::exception& e) {
        throw Error(shown, e.what());
    }
}

// Rows pushed in order, copied into their band's slot with the rows above it that the band
// reads (still in the slots of the bands before it), the band submitted once complete.
class PngRowSink final : public RowSink {
public:
    PngRowSink(const std::string& file, const std::string& shown, Plan p) : shown_(shown) {
        working = sink_bytes(p);
        writing(shown_, [&] { enc_.emplace(file, shown, std::move(p)); });
    }
    void write(int n, const void* src) override {
        writing(shown_, [&] { push(n, static_cast<const u8*>(src)); });
    }
    void finish() override {
        writing(shown_, [&] { enc_->finish(); });
    }
    // K slots of a band's rows (with those above it) and its IDAT; per thread, the band
    // converted and filtered, a converted row in floats and zlib's state.
    static std::size_t sink_bytes(const Plan& p) {
        const std::size_t rows = std::size_t(std::min(p.height, p.rows_per_band + p.dict_rows + 1));
        const std::size_t rb = p.coder.row_bytes(), idat = std::size_t(p.rows_per_band) * (rb + 1);
        const std::size_t slot = rows * (p.coder.source_bytes() + sizeof(u8*)) + idat + idat / 8 + idat / 256 + 1024;
        const std::size_t thread = rows * (2 * rb + 1) + std::size_t(p.coder.width) * p.coder.channels * 4 + (300 << 10);
        return band_slots() * slot + std::size_t(tbb::this_task_arena::max_concurrency()) * thread;
    }

private:
    void push(int n, const u8* in) {
        const Plan& p = enc_->plan();
        const std::size_t sb = p.coder.source_bytes();
        while (n > 0) {
            const int i = next_ / p.rows_per_band, c0 = p.first_row(i), y1 = p.end_row(i);
            if (next_ == i * p.rows_per_band) start(i);
            PngEncoder::Slot& s = enc_->slot(i);
            const int k = std::min(n, y1 - next_);
            std::memcpy(s.copy.data() + std::size_t(next_ - c0) * sb, in, sb * std::size_t(k));
            in += sb * std::size_t(k), next_ += k, n -= k;
            if (next_ == y1) enc_->submit(i);
        }
    }
    void start(int i) {
        const Plan& p = enc_->plan();
        const std::size_t sb = p.coder.source_bytes();
        const int c0 = p.first_row(i), y0 = i * p.rows_per_band;
        PngEncoder::Slot& s = enc_->reserve(i);
        s.copy.resize(s.rows.size() * sb);
        for (int y = c0; y < y0; ++y) std::memcpy(s.copy.data() + std::size_t(y - c0) * sb, enc_->row(y), sb);
        for (std::size_t k = 0; k < s.rows.size(); ++k) s.rows[k] = s.copy.data() + k * sb;
    }

    std::string shown_;
    std::optional<PngEncoder> enc_;
    int next_ = 0;
};

}  // namespace

bool write_png(const std::string& file, const std::string& shown, const ImageRows& img, const WriteOptions& opt) {
    std::optional<Plan> p = png_plan(file, img.spec, img.storage, opt);
    if (!p) return false;
    writing(shown, [&] {
        PngEncoder enc(file, shown, std::move(*p));
        const Plan& q = enc.plan();
        for (int i = 0; i < q.bands; ++i) {  // the image's own rows, no copy
            PngEncoder::Slot& s = enc.reserve(i);
            for (int y = q.first_row(i); y < q.end_row(i); ++y)
                s.rows[std::size_t(y - q.first_row(i))] = static_cast<const u8*>(img.row(y));
            enc.submit(i);
        }
        enc.finish();
    });
    return true;
}

std::unique_ptr<RowSink> png_row_sink(const std::string& file, const std::string& shown, const ImageSpec& s,
                                      DataType storage, const WriteOptions& opt) {
    std::optional<Plan> p = png_plan(file, s, storage, opt);
    if (!p) return nullptr;
    return std::make_unique<PngRowSink>(file, shown, std::move(*p));
}

std::optional<std::size_t> png_sink_bytes(const std::string& file, const ImageSpec& s, DataType storage,
                                          const WriteOptions& opt) {
    const std::optional<Plan> p = png_plan(file, s, storage, opt);
    if (!p) return std::nullopt;
    return PngRowSink::sink_bytes(*p);
}

}  // namespace parvo::detail
