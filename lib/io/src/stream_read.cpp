// RowReader (parvo/stream.h): a format's BandSource (io_exr.cpp, io_tiff_read.cpp, io_png.cpp)
// behind one band buffer, or, where parvo's own readers decline, the image read_image gives.
#include <parvo/stream.h>

#include "io_internal.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <new>
#include <stdexcept>
#include <sys/stat.h>

namespace parvo {

void RowReader::check_read(int n) const {
    const int height = spec().height, left = height - next_row();
    if (n < 0 || n > left) throw std::logic_error(fmt::format("RowReader::read({}) with {} of {} rows left", n, left, height));
}

namespace {

// Bands decoded one after another into `band_`, copied out (converted to float32 when asked:
// Image::converted's rows, so the bits are read_image's).
class BandReader final : public RowReader {
public:
    BandReader(std::unique_ptr<detail::BandSource> src, DataType storage, std::string path, std::string shown)
        : src_(std::move(src)), storage_(storage), path_(std::move(path)), shown_(std::move(shown)) {
        ImageSpec band = src_->spec;
        band.height = src_->band_rows;
        band_ = Image(band, src_->type, Uninitialized{});
    }
    const ImageSpec& spec() const override { return src_->spec; }
    DataType storage() const override { return storage_; }
    int next_row() const override { return next_; }
    bool streamed() const override { return true; }
    std::size_t working_bytes() const override {
        return band_.bytes() * (storage_ != src_->type ? 2 : 1) + src_->codec_bytes;
    }

    void read(int n, void* dst) override {
        check_read(n);
        auto* out = static_cast<unsigned char*>(dst);
        const std::size_t rb = row_bytes();
        while (n > 0) {
            if (next_ == band_end_) fill();
            const Image& from = storage_ != src_->type ? converted_ : band_;
            const int k = std::min(n, band_end_ - next_);
            std::memcpy(out, from.row<unsigned char>(next_ - band_start_), rb * std::size_t(k));
            out += rb * std::size_t(k);
            next_ += k, n -= k;
        }
    }

private:
    void fill() {
        if (failed_) throw Error(shown_, "an earlier read failed");
        failed_ = true;
        band_start_ = band_end_;
        const int rows = std::min(src_->band_rows, spec().height - band_start_);
        detail::named_call(path_, shown_, [&] { src_->decode(band_start_, rows, static_cast<unsigned char*>(band_.raw())); });
        if (storage_ != src_->type) converted_ = band_.converted(storage_);
        band_end_ = band_start_ + rows;
        failed_ = false;
    }

    std::unique_ptr<detail::BandSource> src_;
    DataType storage_;
    std::string path_, shown_;
    Image band_, converted_;
    int next_ = 0, band_start_ = 0, band_end_ = 0;
    bool failed_ = false;
};

// The whole image, from read_image: formats and kinds parvo does not stream.
class WholeReader final : public RowReader {
public:
    explicit WholeReader(Image img) : img_(std::move(img)) {}
    const ImageSpec& spec() const override { return img_.spec(); }
    DataType storage() const override { return img_.storage(); }
    int next_row() const override { return next_; }
    bool streamed() const override { return false; }
    std::size_t working_bytes() const override { return img_.bytes(); }
    void read(int n, void* dst) override {
        check_read(n);
        std::memcpy(dst, img_.row<unsigned char>(next_), img_.row_bytes() * std::size_t(n));
        next_ += n;
    }

private:
    Image img_;
    int next_ = 0;
};

// The band source parvo's own reader of this file's format gives, or null. Standard input and
// pipes are read from their spool (StdinFile: on disk, not in memory).
std::unique_ptr<detail::BandSource> band_source(const std::string& path, const std::string& shown, const ReadOptions& ro) {
    struct stat st{};
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return nullptr;  // read_image's error
    const std::string format = detail::identify(path, shown);
    if (format == "openexr" && detail::exr_core_decodes(path, ro))  // DWA: OIIO reads it whole
        return detail::named_call(path, shown, [&] { return detail::exr_bands(path, ro); });
    if (format == "png" && detail::own_png()) return detail::png_bands(path, shown, ro);
    if (format == "tiff" && detail::own_tiff()) return detail::tiff_bands(path, shown, ro);
    return nullptr;
}

}  // namespace

std::unique_ptr<RowReader> RowReader::open(const std::string& path, const ReadOptions& ro) {
    const detail::StdinFile source(path, SIZE_MAX);  // a pipe's spool is shared by every reader of it
    if (auto src = band_source(source.path(), source.shown(), ro)) {
        const DataType st = ro.keep_storage ? src->spec.original_type : DataType::float32;
        return std::make_unique<BandReader>(std::move(src), st, source.path(), source.shown());
    }
    return std::make_unique<WholeReader>(read_image(path, ro));
}

}  // namespace parvo
