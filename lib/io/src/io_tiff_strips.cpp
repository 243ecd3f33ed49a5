// A plain image as TIFF strips of kStripRows rows, from rows pushed in order (RowSink): what
// write_image writes for a .tif and what RowWriter streams are this one writer, the in-memory
// image pushed whole. Zip: bands of strips (about 256 KiB of pixels each) predicted and deflated
// in parallel on the TBB pool, at most band_slots() in flight, written in order. Uncompressed:
// each strip as it fills (converted if the file's type differs). LZW: libtiff's, serial.
#include "io_internal.h"
#include "io_tiff_stream.h"
#include "io_tiff_writer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <strings.h>

#include <algorithm>
#include <cstring>
#include <optional>

namespace parvo::detail {

namespace {

// String attributes of a plain image as OIIO's writer passes them (write_oiio): the metadata
// without its compression and OIIO's bookkeeping, then the colour space.
Attributes plain_attributes(const ImageSpec& s) {
    Attributes a;
    for (const auto& [k, v] : s.metadata)
        if (k != "compression" && k.rfind("oiio:", 0) != 0) a[k] = v;
    a["oiio:ColorSpace"] = s.colorspace == ColorSpace::srgb ? "sRGB" : "Linear";
    return a;
}

// What only OIIO's writer does: separate planes, CMYK, IPTC and XMP metadata. Other prefixed
// names ("parvo:...", "openexr:...") have no TIFF tag, and OIIO's writer drops them too.
bool only_oiio_writes(const ImageSpec& s) {
    static const char* oiio_only[] = {"IPTC:", "GPS:", "tiff:", "photoshop:", "xmp", "dc:", "Iptc4xmpCore:",
                                      "aux:", "crs:", "pdf:"};
    for (const auto& [k, v] : s.metadata) {
        if (strcasecmp(k.c_str(), "planarconfig") == 0) {
            if (strcasecmp(v.c_str(), "contig") != 0) return true;
            continue;
        }
        for (const char* p : oiio_only)
            if (strncasecmp(k.c_str(), p, std::strlen(p)) == 0) return true;
    }
    return false;
}

// What write_tiff does with an image: nullopt where it declines (OIIO's to write).
std::optional<TiledOptions> plain_options(const std::string& file, const ImageSpec& s, const WriteOptions& opt) {
    const std::string ext = file_extension(file);
    if ((ext != "tif" && ext != "tiff" && ext != "tx") || s.width <= 0 || s.height <= 0 || s.channels <= 0 ||
        only_oiio_writes(s))
        return std::nullopt;
    const std::string& c = opt.compression;
    if (!(c.empty() || c == "none" || c == "zip" || c == "deflate" || c == "lzw" || (c.size() == 5 && c.rfind("zip:", 0) == 0)))
        return std::nullopt;  // jpeg, packbits, ...: OIIO's
    TiledOptions o;
    o.type = opt.type;
    o.compression = c;
    o.tile = std::max(0, opt.tile_width);
    o.tile_h = opt.tile_width > 0 ? std::max(0, opt.tile_height) : 0;
    return o;
}

// The strip layout of an image: rows per band, slots, and the working set that follows.
struct StripPlan {
    TiledOptions o;
    TileCoder k;
    int per_band = 1;  // strips a band
    std::size_t slots = 1, working = 0;
    StripPlan(const ImageSpec& s, DataType storage, const TiledOptions& opt)
        : o(opt), k{0, s.channels, 0, tiff_file_type(s, opt), tiff_codec(opt.compression), storage} {
        k.es = type_size(k.type);
        const std::size_t row = std::size_t(s.width) * s.channels, strip = row * k.es * kStripRows;
        const bool zip = k.codec.compression == COMPRESSION_ADOBE_DEFLATE;
        if (zip) per_band = int(std::max<std::size_t>(1, (std::size_t(256) << 10) / strip));
        if (zip) slots = band_slots();
        const std::size_t lines = std::size_t(std::min(per_band * kStripRows, s.height));
        const std::size_t in = row * type_size(storage) * lines, out = zip ? row * k.es * lines * 65 / 64 + 64 * per_band : 0;
        const std::size_t threads = zip ? std::size_t(tbb::this_task_arena::max_concurrency()) : 1;
        working = slots * (in + out) + threads * 3 * std::min(strip, row * k.es * std::size_t(s.height));
    }
    int lines(int height) const { return std::min(per_band * kStripRows, height); }
};

class StripSink final : public RowSink {
public:
    StripSink(const std::string& file, const std::string& shown, const ImageSpec& s, StripPlan p)
        : p_(std::move(p)), h_(s.height), lines_(p_.lines(s.height)), slots_(p_.slots), deflaters_(p_.k.codec.zip_level) {
        working = p_.working;
        ImageSpec band = s;
        band.height = lines_;
        for (std::size_t i = 0; i < p_.slots; ++i) rows_.emplace_back(band, p_.k.from, Uninitialized{});
        attrs_ = plain_attributes(s);
        f_.shown = shown;
        open_tiff(f_, file, tiff_big(std::size_t(s.width) * s.height * s.channels * p_.k.es));
        set_tags(f_, s, p_.k.type, p_.k.codec, p_.o, attrs_, true, false);
        // The directory goes before the pixels, as OIIO's writer puts it (write_tiff_levels).
        f_.run("cannot write a directory", [&] { return TIFFCheckpointDirectory(f_.tif); });
    }
    ~StripSink() override {
        try {
            tg_->wait();
        } catch (...) {  // already failed: the file is discarded
        }
    }

    void write(int n, const void* src) override {
        c_.push(n, static_cast<const unsigned char*>(src), rows_[0].row_bytes(),
                [this](int y) { return slot_image(y / lines_).row<unsigned char>(y % lines_); },
                [this](int i) { submit(i); }, [this] { drain(); });
    }

    // A whole image, zipped: bands deflated straight from its rows (no copy into slots) on
    // run_bands' pipeline, with no barrier per round of slots as push() and drain() have.
    void write_whole(const Image& img) {
        if (p_.k.codec.compression != COMPRESSION_ADOBE_DEFLATE) return write(img.height(), img.raw());
        run_bands((h_ + lines_ - 1) / lines_, slots_, [&](int i, Band& b) { encode(img, i * lines_, band_rows_of(i), b); },
                  [&](int i, Band& b) { put_zipped(i, b); });
    }

    void finish() override {
        drain();
        f_.run("cannot write a level's directory", [&] { return TIFFWriteDirectory(f_.tif); });
        write_exif(f_, attrs_);
        close_tiff(f_);
    }

private:
    struct Scratch {
        Bytes strip, tmp, band;
    };
    Image& slot_image(int band) { return rows_[std::size_t(band) % rows_.size()]; }
    Band& slot(int band) { return slots_[std::size_t(band) % slots_.size()]; }
    int band_rows_of(int band) const { return std::min(lines_, h_ - band * lines_); }

    void submit(int i) {
        if (p_.k.codec.compression == COMPRESSION_ADOBE_DEFLATE) {
            tg_->run([this, i] {
                Band& b = slot(i);
                b.data.clear();
                b.ends.clear();
                encode(slot_image(i), 0, band_rows_of(i), b);
            });
        } else {
            put_plain(i);
            ++c_.written;
        }
    }
    void drain() {
        tg_->wait();
        for (; c_.written < c_.submitted; ++c_.written) put_zipped(c_.written, slot(c_.written));
    }
    // The strips of rows y0 .. y0 + n - 1 of img predicted and deflated, appended to b (any thread).
    void encode(const Image& img, int y0, int n, Band& b) {
        Scratch& s = scratch_.local();
        Deflater& d = deflaters_.local();
        for (int y = 0; y < n; y += kStripRows) {
            const int th = std::min(kStripRows, n - y);
            std::size_t stride = 0;
            const unsigned char* rows = band_rows(p_.k, img, y0 + y, th, s.band, stride);
            s.strip.assign(rows, rows + stride * th);
            predict_rows(p_.k, s.strip.data(), img.width(), th, s.tmp);
            d.zlib_append(s.strip.data(), s.strip.size(), b.data);
            b.ends.push_back(b.data.size());
        }
    }
    void put_zipped(int i, Band& b) {
        for (std::size_t j = 0; j < b.ends.size(); ++j) {
            const std::size_t from = j ? b.ends[j - 1] : 0;
            f_.run("cannot write a strip", [&] {
                return TIFFWriteRawStrip(f_.tif, uint32_t(i * p_.per_band + int(j)), b.data.data() + from,
                                         tmsize_t(b.ends[j] - from)) >= 0;
            });
        }
    }
    // Band i (one strip) uncompressed, or LZW through libtiff, in the calling thread.
    void put_plain(int i) {
        Scratch& s = scratch_.local();
        std::size_t stride = 0;
        const int th = band_rows_of(i);
        const unsigned char* rows = band_rows(p_.k, slot_image(i), 0, th, s.band, stride);
        const std::size_t n = stride * th;
        f_.run("cannot write a strip", [&] {
            if (p_.k.codec.compression == COMPRESSION_NONE)
                return TIFFWriteRawStrip(f_.tif, uint32_t(i), const_cast<unsigned char*>(rows), tmsize_t(n)) >= 0;
            s.strip.assign(rows, rows + n);  // libtiff predicts in place
            return TIFFWriteEncodedStrip(f_.tif, uint32_t(i), s.strip.data(), tmsize_t(n)) >= 0;
        });
    }

    StripPlan p_;
    int h_, lines_;
    BandCursor c_{h_, lines_, int(p_.slots)};
    Attributes attrs_;
    TiffFile f_;
    std::vector<Image> rows_;  // a band's rows per slot, in the rows' storage
    std::vector<Band> slots_;
    tbb::enumerable_thread_specific<Scratch> scratch_;
    tbb::enumerable_thread_specific<Deflater> deflaters_;
    std::unique_ptr<tbb::task_group> tg_ = std::make_unique<tbb::task_group>();  // its destructor may throw
};

}  // namespace

std::unique_ptr<RowSink> tiff_row_sink(const std::string& file, const std::string& shown, const ImageSpec& s,
                                       DataType storage, const WriteOptions& opt) {
    const auto o = plain_options(file, s, opt);
    if (!o || o->tile > 0) return nullptr;
    return std::make_unique<StripSink>(file, shown, s, StripPlan(s, storage, *o));
}

std::optional<std::size_t> tiff_sink_bytes(const std::string& file, const ImageSpec& s, DataType storage,
                                           const WriteOptions& opt) {
    const auto o = plain_options(file, s, opt);
    if (!o || o->tile > 0) return std::nullopt;
    return StripPlan(s, storage, *o).working;
}

bool write_tiff(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt) {
    const auto o = plain_options(file, img.spec(), opt);
    if (!o) return false;
    if (o->tile > 0) {
        write_tiff_levels(file, shown, {&img}, plain_attributes(img.spec()), *o, true, false);
        return true;
    }
    StripSink sink(file, shown, img.spec(), StripPlan(img.spec(), img.storage(), *o));
    sink.write_whole(img);
    sink.finish();
    return true;
}

}  // namespace parvo::detail
