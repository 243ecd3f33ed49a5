// TiledMipStream: level 0 tile rows straight to the file in order, coarser levels' encoded tiles
// spooled and appended in tile order at the end (libtiff writes directories in sequence).
#include <parvo/tiled_stream.h>

#include "io_tiff_stream.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <stdexcept>
#include <utility>

namespace parvo {

namespace {

// A tile row being filled: its rows (in the level's storage) and how many have arrived.
struct Pending {
    Image band;
    int filled = 0;
};

struct Level {
    ImageSpec spec;
    DataType storage;
    int ntx = 0, nty = 0;
    std::map<int, Pending> open;                           // tile rows by index
    std::vector<std::pair<uint64_t, uint64_t>> spooled;    // (offset, size) per tile, coarser levels
    int next = 0;                                          // level 0: the next tile row to write
};

}  // namespace

namespace {

// The file format under the spool: TIFF's directories (one per level, in order) or OpenEXR's
// one header and chunk table.
struct Sink {
    virtual ~Sink() = default;
    virtual void begin(int) {}  // level k's tiles follow
    virtual void encode_row(const Image& band, detail::Band& out) = 0;
    virtual void write_tile(int k, int tx, int ty, int ntx, unsigned char* data, std::size_t n) = 0;
    virtual void end(int) {}
    virtual void finish() = 0;
    virtual void late(const Attributes&) { throw std::logic_error("TiledMipStream: late attributes into an OpenEXR file"); }
};

struct TiffSink : Sink {
    detail::TiffLevels tiff;
    const std::vector<Level>& levels;
    Attributes attrs;
    bool first_is_level0;
    TiffSink(const std::string& file, const std::string& shown, const TiledOptions& o, bool big,
             const std::vector<Level>& lv, const Attributes& a, bool first)
        : tiff(file, shown, o, big), levels(lv), attrs(a), first_is_level0(first) {}
    void begin(int k) override {
        const Level& L = levels[std::size_t(k)];
        tiff.begin(L.spec, L.storage, attrs, k == 0 && first_is_level0);
    }
    void encode_row(const Image& band, detail::Band& out) override { tiff.encode_row(band, out); }
    void write_tile(int, int tx, int ty, int ntx, unsigned char* d, std::size_t n) override {
        tiff.write_tile(uint32_t(ty) * ntx + tx, d, n);
    }
    void end(int k) override { tiff.end_level(k == 0 && changed ? &attrs : nullptr); }
    void finish() override { tiff.finish(attrs); }
    void late(const Attributes& a) override {
        auto keys = [](const Attributes& m) {
            std::vector<std::string> v;
            for (const auto& kv : m) v.push_back(kv.first);
            return v;
        };
        // New tags would follow the others in libtiff's order, not write_tiled_tiff's.
        if (keys(a) != keys(attrs)) throw std::logic_error("TiledMipStream: late attributes change the keys");
        attrs = a;
        changed = true;
    }
    bool changed = false;
};

struct ExrSink : Sink {
    detail::ExrLevels exr;
    template <class... A> explicit ExrSink(A&&... a) : exr(std::forward<A>(a)...) {}
    void encode_row(const Image& band, detail::Band& out) override { exr.encode_row(band, out); }
    void write_tile(int k, int tx, int ty, int, unsigned char* d, std::size_t n) override { exr.write_tile(tx, ty, k, d, n); }
    void finish() override { exr.finish(); }
};

// OpenEXR's type for levels of this spec (write_tiled_exr's rule: no 8/16-bit integers, no doubles).
DataType exr_type(const ImageSpec& s, const TiledOptions& o) {
    DataType t = o.type ? *o.type : s.original_type;
    if (t == DataType::uint8 || t == DataType::uint16) t = DataType::half;
    return t == DataType::float64 ? DataType::float32 : t;
}

}  // namespace

struct TiledMipStream::Impl {
    std::string file, shown;
    Attributes attrs;
    TiledOptions o;
    bool first_is_level0;
    std::vector<Level> levels;
    std::unique_ptr<Sink> sink;
    int spool = -1;
    uint64_t spool_end = 0;
    detail::Band band;
    ~Impl() {
        if (spool >= 0) ::close(spool);
    }
    [[noreturn]] void fail(const char* what) const {
        throw Error(shown, std::string(what) + ": " + std::strerror(errno));
    }
    int rows_of(const Level& L, int ty) const { return std::min(o.height(), L.spec.height - ty * o.height()); }
    void complete(int k, int ty, Image& rows);
    void spool_row(Level& L, int ty);
};

TiledMipStream::TiledMipStream(const std::string& file, const std::string& shown, bool exr, std::vector<ImageSpec> specs,
                               DataType first, DataType rest, const Attributes& attrs, const TiledOptions& o,
                               bool first_is_level0, Rounding rounding)
    : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.file = file, m.shown = shown, m.attrs = attrs, m.o = o, m.first_is_level0 = first_is_level0;
    std::size_t total = 0;
    for (std::size_t k = 0; k < specs.size(); ++k) {
        const ImageSpec& s = specs[k];
        Level L{s, k == 0 ? first : rest, 0, 0, {}, {}, 0};
        L.ntx = (s.width + o.tile - 1) / o.tile, L.nty = (s.height + o.height() - 1) / o.height();
        if (k > 0) L.spooled.assign(std::size_t(L.ntx) * L.nty, {0, 0});
        total += std::size_t(s.width) * s.height * s.channels * type_size(detail::TiffLevels::type_of(s, o));
        m.levels.push_back(std::move(L));
    }
    if (exr) {
        if (specs.size() != mip_sizes(specs[0].width, specs[0].height, rounding).size())
            throw Error(shown, "an OpenEXR MIP file holds every level down to 1x1");
        m.sink = std::make_unique<ExrSink>(file, shown, specs[0], int(specs.size()), rounding, attrs, o, exr_type(specs[0], o));
    } else {
        m.sink = std::make_unique<TiffSink>(file, shown, o, detail::tiff_big(total), m.levels, attrs, first_is_level0);
    }
    const std::string spool = file + ".levels";
    m.spool = ::open(spool.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (m.spool < 0) m.fail("cannot create the spool of coarser levels");
    ::unlink(spool.c_str());  // gone when closed, whatever happens
    m.sink->begin(0);
}

TiledMipStream::~TiledMipStream() = default;

void TiledMipStream::rows(int k, int y0, const Image& band) {
    Impl& m = *impl_;
    Level& L = m.levels[std::size_t(k)];
    const int th = m.o.height();
    const std::size_t row = std::size_t(L.spec.width) * L.spec.channels * type_size(L.storage);
    for (int y = y0; y < y0 + band.height();) {
        const int ty = y / th, n = std::min(y0 + band.height(), (ty + 1) * th) - y;
        auto [it, fresh] = L.open.try_emplace(ty);
        Pending& p = it->second;
        if (fresh) {
            ImageSpec s = band.spec();
            s.height = m.rows_of(L, ty);
            p.band = Image(s, L.storage, Uninitialized{});
        }
        std::memcpy(p.band.row<unsigned char>(y - ty * th), band.row<unsigned char>(y - y0), row * std::size_t(n));
        p.filled += n;
        y += n;
        if (p.filled < p.band.height()) continue;
        Image done = std::move(p.band);
        L.open.erase(it);
        m.complete(k, ty, done);
    }
}

// A full tile row: level 0's to the file in order (kept until the rows before it are out),
// another level's encoded into the spool.
void TiledMipStream::Impl::complete(int k, int ty, Image& rows) {
    Level& L = levels[std::size_t(k)];
    if (k > 0) {
        band.data.clear(), band.ends.clear();
        sink->encode_row(rows, band);
        for (int tx = 0; tx < L.ntx; ++tx) {
            const std::size_t from = tx ? band.ends[std::size_t(tx) - 1] : 0;
            L.spooled[std::size_t(ty) * L.ntx + tx] = {spool_end + from, band.ends[std::size_t(tx)] - from};
        }
        for (std::size_t at = 0; at < band.data.size();) {
            const ssize_t w = ::pwrite(spool, band.data.data() + at, band.data.size() - at, off_t(spool_end + at));
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) fail("cannot write the spool of coarser levels");
            at += std::size_t(w);
        }
        spool_end += band.data.size();
        return;
    }
    if (ty != L.next) {  // not the next: wait (rows of level 0 come in order, so this is rare)
        const int h = rows.height();
        L.open[ty] = Pending{std::move(rows), h};
        return;
    }
    for (;;) {
        band.data.clear(), band.ends.clear();
        sink->encode_row(rows, band);
        for (int tx = 0; tx < L.ntx; ++tx) {
            const std::size_t from = tx ? band.ends[std::size_t(tx) - 1] : 0;
            sink->write_tile(0, tx, ty, L.ntx, band.data.data() + from, band.ends[std::size_t(tx)] - from);
        }
        ty = ++L.next;
        auto it = L.open.find(ty);
        if (it == L.open.end() || it->second.filled < it->second.band.height()) return;
        rows = std::move(it->second.band);
        L.open.erase(it);
    }
}

void TiledMipStream::late_attributes(const Attributes& attrs) { impl_->sink->late(attrs); }

void TiledMipStream::finish() {
    Impl& m = *impl_;
    if (m.levels[0].next != m.levels[0].nty || !m.levels[0].open.empty())
        throw Error(m.shown, "level 0 is incomplete");
    m.sink->end(0);
    detail::Bytes buf;
    for (std::size_t k = 1; k < m.levels.size(); ++k) {
        Level& L = m.levels[k];
        if (!L.open.empty()) throw Error(m.shown, "level " + std::to_string(k) + " is incomplete");
        m.sink->begin(int(k));
        for (std::size_t i = 0; i < L.spooled.size(); ++i) {
            const auto [at, n] = L.spooled[i];
            buf.resize(n);
            for (std::size_t got = 0; got < n;) {
                const ssize_t r = ::pread(m.spool, buf.data() + got, n - got, off_t(at + got));
                if (r < 0 && errno == EINTR) continue;
                if (r <= 0) m.fail("cannot read the spool of coarser levels");
                got += std::size_t(r);
            }
            m.sink->write_tile(int(k), int(i) % L.ntx, int(i) / L.ntx, L.ntx, buf.data(), n);
        }
        m.sink->end(int(k));
    }
    m.sink->finish();
}

std::string TiledMipStream::blocker(bool exr, const TiledOptions& o) {
    if (exr) return detail::ExrLevels::encodes(o) ? "" : "OpenEXR compression other than zip, zips or none";
    return o.compression == "lzw" ? "LZW compression" : "";
}

std::size_t TiledMipStream::working_bytes(const std::vector<ImageSpec>& levels, DataType storage, const TiledOptions& o) {
    std::size_t n = 0;
    for (std::size_t k = 0; k < levels.size(); ++k) {
        const std::size_t row = std::size_t(levels[k].width) * levels[k].channels * type_size(storage);
        n += row * std::size_t(std::min(levels[k].height, o.height())) * (k == 0 ? 1 : 2);
    }
    // the row being encoded, converted to the file's type (up to float), and its tiles
    const std::size_t top = std::size_t(levels[0].width) * levels[0].channels * 4 * std::size_t(o.height());
    return n + 2 * top;
}

}  // namespace parvo
