// parvo's PNG writer (io_png_write.h). libpng deflates one zlib stream on one thread (12 s for a
// 4096² 16-bit normal map whose compute takes 0.2 s); here bands of rows are converted,
// filtered and deflated in parallel (band_pipeline.h), each band a raw deflate stream that a
// sync flush ends on a byte boundary (the last one Z_FINISH), so the bands concatenate into one
// zlib stream whose Adler-32 is combined from theirs, as pigz does.
//
// Library: zlib. ISA-L's igzip (Debian's libisal-dev 2.30) deflated filtered rows 3x faster than
// zlib's run-length strategy but, at its best level, 7% (detailed 16-bit normals) to 50% (smooth
// ones) larger, larger than OIIO's files too; Z_RLE came out 1-1.5% smaller than OIIO's level 6
// at 1/8-1/17 of its time (docs/pipelines.md has the table).
#include "io_png_write.h"

#include "band_pipeline.h"
#include "io_internal.h"

#include <libdeflate.h>
#include <tbb/enumerable_thread_specific.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <limits>
#include <new>
#include <optional>
#include <set>
#include <string_view>
#include <strings.h>
#include <thread>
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

// ---- The chunks before the pixels, as libpng writes what OIIO's PNGOutput gives it.

void put32(std::string& s, uint32_t v) {
    for (int i = 24; i >= 0; i -= 8) s += char(v >> i);
}

void add_chunk(std::string& out, const char* type, const std::string& data) {
    put32(out, uint32_t(data.size()));
    const std::size_t at = out.size();
    out += type;
    out += data;
    put32(out, libdeflate_crc32(0, out.data() + at, out.size() - at));
}

bool ieq(const std::string& a, const char* b) { return strcasecmp(a.c_str(), b) == 0; }

// libpng's keyword rules (png_check_keyword): 1-79 printable Latin-1 bytes, single inner spaces.
bool plain_keyword(const std::string& k) {
    if (k.empty() || k.size() > 79 || k.front() == ' ' || k.back() == ' ') return false;
    for (std::size_t i = 0; i < k.size(); ++i) {
        const auto c = u8(k[i]);
        if (c == ' ' ? k[i - 1] == ' ' : !((c > 32 && c <= 126) || c >= 161)) return false;
    }
    return true;
}

// OIIO 2.4's Strutil::parse_int: blanks, a sign, decimal digits saturating at int's range.
bool parse_int(std::string_view& s, int& v) {
    std::size_t i = 0;
    while (i < s.size() && std::isspace(u8(s[i]))) ++i;
    const bool neg = i < s.size() && s[i] == '-';
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    const int64_t limit = neg ? -int64_t(INT_MIN) : INT_MAX;
    int64_t acc = 0;
    const std::size_t first = i;
    for (; i < s.size() && std::isdigit(u8(s[i])); ++i) acc = std::min(acc * 10 + (s[i] - '0'), limit + 1);
    if (i == first) return false;
    v = acc > limit ? (neg ? INT_MIN : INT_MAX) : int(neg ? -acc : acc);
    s.remove_prefix(i);
    return true;
}

// A tIME chunk's data from a DateTime as OIIO's Strutil::scan_datetime reads it; none if it
// does not parse (OIIO then drops the attribute).
std::optional<std::string> png_time(const std::string& text) {
    std::string_view s = text;
    int t[6];
    auto sep = [&](bool date) {
        if (s.empty() || !(s[0] == ':' || (date && (s[0] == '-' || s[0] == '/')))) return false;
        s.remove_prefix(1);
        return true;
    };
    if (!(parse_int(s, t[0]) && sep(true) && parse_int(s, t[1]) && sep(true) && parse_int(s, t[2]) &&
          parse_int(s, t[3]) && sep(false) && parse_int(s, t[4]) && sep(false) && parse_int(s, t[5])))
        return std::nullopt;
    if (t[1] < 1 || t[1] > 12 || t[2] < 1 || t[2] > 31 || t[3] < 0 || t[3] > 23 || t[4] < 0 || t[4] > 59 || t[5] < 0 ||
        t[5] > 59)
        return std::nullopt;
    std::string d{char(t[0] >> 8), char(t[0])};
    for (int i = 1; i < 6; ++i) d += char(t[i]);
    return d;
}

// pHYs for a ResolutionUnit alone (OIIO's write_info: 100 pixels per unit, in metres).
std::string png_phys(const std::string& unit) {
    int type = 0;
    float scale = 1;
    if (ieq(unit, "meter") || ieq(unit, "m")) type = 1;
    else if (ieq(unit, "cm")) type = 1, scale = 100;
    else if (ieq(unit, "inch") || ieq(unit, "in")) type = 1, scale = float(100.0 / 2.54);
    const auto n = uint32_t(100.0f * scale);
    std::string d;
    put32(d, n);
    put32(d, n);
    return d + char(type);
}

// The metadata's pHYs, tIME and tEXt chunks, in libpng's order; none where OIIO must decide.
std::optional<std::string> metadata_chunks(const ImageSpec& s) {
    std::string phys, time, text;
    std::set<std::string> seen;
    for (const auto& [k, v] : s.metadata) {
        if (k == "compression" || k.rfind("oiio:", 0) == 0) continue;  // write_oiio leaves these out
        std::string lower(k);
        for (char& c : lower) c = char(std::tolower(u8(c)));
        if (k.empty() || !seen.insert(lower).second) return std::nullopt;  // OIIO merges keys equal but for case
        if (lower.rfind("oiio:", 0) == 0 || lower.rfind("png:", 0) == 0 || lower == "xresolution" ||
            lower == "yresolution" || lower == "pixelaspectratio" || lower == "iccprofile")
            return std::nullopt;
        if (lower == "compression" || lower == "planarconfig") continue;
        if (lower == "resolutionunit") {
            if (!v.empty()) add_chunk(phys, "pHYs", png_phys(v));
            continue;
        }
        if (lower == "datetime") {
            if (auto t = png_time(v)) add_chunk(time, "tIME", *t);
            continue;
        }
        const std::string key = lower == "artist" ? "Author"
                                : lower == "name" || lower == "documentname" ? "Title"
                                : lower == "description" || lower == "imagedescription" ? "Description"
                                                                                       : k;
        if (!plain_keyword(key)) return std::nullopt;
        add_chunk(text, "tEXt", key + '\0' + std::string(v.c_str()));  // libpng stops at a NUL
    }
    const auto named = s.metadata.find("parvo:colorspace");  // an OpenColorIO config's name (parvo/ocio.h)
    const std::string cs = named != s.metadata.end() ? named->second : s.colorspace == ColorSpace::srgb ? "sRGB" : "Linear";
    add_chunk(text, "tEXt", std::string("oiio:ColorSpace") + '\0' + cs);
    return phys + time + text;
}

// Signature and every chunk before IDAT.
std::optional<std::string> png_head(const Image& img, DataType type) {
    const ImageSpec& s = img.spec();
    std::optional<std::string> meta = metadata_chunks(s);
    if (!meta) return std::nullopt;
    std::string out("\x89PNG\r\n\x1a\n", 8), d;
    put32(d, uint32_t(img.width()));
    put32(d, uint32_t(img.height()));
    static const char colour[] = {0, 4, 2, 6};  // Y, YA, RGB, RGBA
    d += {char(type == DataType::uint16 ? 16 : 8), colour[img.channels() - 1], 0, 0, 0};
    add_chunk(out, "IHDR", d);
    d.clear();
    if (s.colorspace == ColorSpace::srgb) {  // png_set_sRGB_gAMA_and_cHRM, absolute intent
        put32(d, 45455);
        add_chunk(out, "gAMA", d);
        add_chunk(out, "sRGB", std::string(1, '\3'));
        d.clear();
        for (uint32_t v : {31270u, 32900u, 64000u, 33000u, 30000u, 60000u, 15000u, 6000u}) put32(d, v);
        add_chunk(out, "cHRM", d);
    } else {  // OIIO's "Linear": gamma 1
        put32(d, 100000);
        add_chunk(out, "gAMA", d);
    }
    d.clear();
    put32(d, uint32_t(s.data_window.x));
    put32(d, uint32_t(s.data_window.y));
    add_chunk(out, "oFFs", d + '\0');  // OIIO always writes it, in pixels
    return out + *meta;
}

// ---- Rows in the file's type, as OIIO 2.4's writer converts them.

// OIIO's parallel_convert_from_float splits a row into tasks of max(1, n / (2 × threads))
// values; its threads: $OPENIMAGEIO_THREADS, else $CUE_THREADS, else the hardware's, at least 2.
int oiio_threads() {
    const char* e = std::getenv("OPENIMAGEIO_THREADS");
    if (!e) e = std::getenv("CUE_THREADS");
    std::string_view s = e ? e : "";
    int n = 0;
    if (!parse_int(s, n) || n < 1) n = int(std::thread::hardware_concurrency());
    return std::max(2, n);
}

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
void row_as_float(const Image& img, int y, float* out) {
    const std::size_t n = std::size_t(img.width()) * img.channels();
    auto scaled = [&](auto* p, float scale) {
        for (std::size_t i = 0; i < n; ++i) out[i] = float(p[i]) * scale;
    };
    switch (img.storage()) {
        case DataType::uint8: return scaled(img.row<uint8_t>(y), 1.0f / 255.0f);
        case DataType::uint16: return scaled(img.row<uint16_t>(y), 1.0f / 65535.0f);
        case DataType::uint32: return scaled(img.row<uint32_t>(y), 1.0f / float(4294967295u));
        case DataType::float64: {
            const double* p = img.row<double>(y);
            for (std::size_t i = 0; i < n; ++i) out[i] = float(p[i]);
            return;
        }
        default: img.get_row(y, out);  // half (exact), float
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
    const Image& img;
    DataType type;     // uint8 or uint16
    bool deassociate;  // OIIO divides by alpha unless the spec says it is unassociated
    int threads;       // OIIO's (which values round which way)
    std::size_t row_bytes() const { return std::size_t(img.width()) * img.channels() * type_size(type); }

    void row(int y, u8* out, std::vector<float>& tmp) const {
        const std::size_t n = std::size_t(img.width()) * img.channels();
        if (img.storage() == type) {
            std::memcpy(out, img.row<u8>(y), row_bytes());
        } else {
            tmp.resize(n);
            row_as_float(img, y, tmp.data());
            if (type == DataType::uint8) quantize(tmp.data(), out, n, threads);
            else quantize(tmp.data(), reinterpret_cast<uint16_t*>(out), n, threads);
        }
        if (type == DataType::uint8) {
            if (deassociate) divide_by_alpha(out, img.width(), img.channels());
            return;
        }
        auto* p = reinterpret_cast<uint16_t*>(out);
        if (deassociate) divide_by_alpha(p, img.width(), img.channels());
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
    int height, rows_per_band, bands, dict_rows;
};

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

// Band i's rows filtered into s.filtered, the previous band's last dict_rows first.
// Returns where band i's own rows start.
std::size_t filter_band(const Plan& p, int i, Scratch& s) {
    const int y0 = i * p.rows_per_band, y1 = std::min(p.height, y0 + p.rows_per_band);
    const int d0 = std::max(0, y0 - p.dict_rows), c0 = std::max(0, d0 - 1);  // c0: the row above d0
    const std::size_t rb = p.coder.row_bytes(), fb = rb + 1;
    const std::size_t bpp = std::size_t(p.coder.img.channels()) * type_size(p.coder.type);
    s.rows.resize(std::size_t(y1 - c0) * rb);
    s.filtered.resize(std::size_t(y1 - d0) * fb);
    for (int y = c0; y < y1; ++y) p.coder.row(y, s.rows.data() + std::size_t(y - c0) * rb, s.tmp);
    if (d0 == 0 && s.zeros.size() != rb) s.zeros.assign(rb, 0);
    for (int y = d0; y < y1; ++y) {
        const u8* row = s.rows.data() + std::size_t(y - c0) * rb;
        filter_row(row, y ? row - rb : s.zeros.data(), rb, bpp, s.filtered.data() + std::size_t(y - d0) * fb);
    }
    return std::size_t(y0 - d0) * fb;
}

// Band i as one IDAT chunk in b.data, less its CRC (the write stage may append the stream's
// Adler-32 to the last one): length (patched later), type, zlib header on band 0, deflate data.
void encode_band(const Plan& p, int i, Band& b, Scratch& s, z_stream& z, BandSum& sum) {
    const std::size_t from = filter_band(p, i, s), len = s.filtered.size() - from;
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

void write_bands(const Plan& p, OutFile& out) {
    std::vector<Band> slots(band_slots());
    std::vector<BandSum> sums(slots.size());
    tbb::enumerable_thread_specific<Scratch> scratch;
    tbb::enumerable_thread_specific<Zlib> zlib(p.codec);
    uint32_t adler = 1;
    auto encode = [&](int i, Band& b) {
        encode_band(p, i, b, scratch.local(), zlib.local().z, sums[std::size_t(i) % slots.size()]);
    };
    auto write = [&](int i, Band& b) {
        const BandSum& s = sums[std::size_t(i) % slots.size()];
        adler = i == 0 ? s.adler : uint32_t(adler32_combine(adler, s.adler, z_off_t(s.length)));
        uint32_t crc = s.crc;
        u8 tail[4];
        if (i + 1 == p.bands) {  // the stream's Adler-32 ends the last chunk
            put32(tail, adler);
            b.data.insert(b.data.end(), tail, tail + 4);
            crc = uint32_t(libdeflate_crc32(crc, tail, 4));
        }
        put32(b.data.data(), uint32_t(b.data.size() - 8));
        put32(tail, crc);
        b.data.insert(b.data.end(), tail, tail + 4);
        out.write(b.data.data(), b.data.size());
    };
    run_bands(p.bands, slots, encode, write);
}

}  // namespace

bool write_png(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt) {
    const int nc = img.channels();
    if (file_extension(file) != "png" || img.empty() || nc < 1 || nc > 4 || opt.tile_width > 0) return false;
    const Codec codec = png_codec(opt.compression);
    DataType type = opt.type ? *opt.type : img.spec().original_type;
    if (type != DataType::uint8 && type != DataType::uint16) type = DataType::uint8;  // PNGOutput::open
    const ImageSpec& s = img.spec();
    // OIIO's writer makes the alpha channel the last of 2 or 4 and divides by it unless the
    // spec says the alpha is unassociated (write_oiio's oiio:UnassociatedAlpha).
    const bool deassociate = (nc == 2 || nc == 4) && !(s.alpha_channel >= 0 && !s.alpha_premultiplied);
    const RowCoder coder{img, type, deassociate, oiio_threads()};
    const std::size_t fb = coder.row_bytes() + 1;
    if (fb > kMaxRow) return false;
    const std::optional<std::string> head = png_head(img, type);
    if (!head) return false;
    const int rows = int(std::max<std::size_t>(1, std::min<std::size_t>(kBandBytes / fb, std::size_t(img.height()))));
    const Plan plan{coder, codec, img.height(), rows, (img.height() + rows - 1) / rows,
                    codec.wants_dictionary() ? int((32768 + fb - 1) / fb) : 0};
    try {
        OutFile out(file, shown);
        out.write(head->data(), head->size());
        write_bands(plan, out);
        static const u8 iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
        out.write(iend, sizeof iend);
        out.close();
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw Error(shown, "out of memory while writing");
    } catch (const std::exception& e) {
        throw Error(shown, e.what());
    }
    return true;
}

}  // namespace parvo::detail
