// RowWriter (parvo/stream.h): scanline OpenEXR, TIFF strips and PNG through io_exr_scanline.cpp's,
// io_tiff_strips.cpp's and io_png_write.cpp's row sinks, into an AtomicOutput; every other
// output collected whole and handed to write_image.
#include <parvo/stream.h>

#include "io_internal.h"
#include "io_png_write.h"

#include <fmt/format.h>

#include <cstring>
#include <stdexcept>

namespace parvo {

namespace {

void check_rows(int n, int next, int height) {
    if (n < 0 || n > height - next)
        throw std::logic_error(fmt::format("RowWriter::write({}) with {} of {} rows left", n, height - next, next));
}

// What write_image would write to (its extension and compression for `path`).
struct Target {
    std::string ext, shown;
    WriteOptions wo;
};
Target target(const std::string& path, const WriteOptions& opt) {
    Target t{opt.format.empty() ? "exr" : opt.format, path == "-" ? "<stdout>" : path, opt};
    t.wo.compression = output_compression(path, t.ext, opt.compression);
    return t;
}

bool exr_streams(const std::string& path, const Target& t) {
    const std::string ext = path == "-" ? t.ext : file_extension(path);
    return detail::own_exr() && (ext == "exr" || ext == "sxr" || ext == "mxr");
}
bool png_streams(const std::string& path, const Target& t) {
    return detail::own_png() && (path == "-" ? t.ext : file_extension(path)) == "png";
}

using SinkMaker = std::unique_ptr<detail::RowSink> (*)(const std::string&, const std::string&, const ImageSpec&,
                                                       DataType, const WriteOptions&);

bool tiff_streams(const std::string& path, const Target& t) {
    const std::string ext = path == "-" ? t.ext : file_extension(path);
    return detail::own_tiff() && (ext == "tif" || ext == "tiff" || ext == "tx");
}

class StreamWriter final : public RowWriter {
public:
    StreamWriter(const std::string& path, const Target& t, const ImageSpec& spec, DataType storage, SinkMaker make)
        : out_(path, t.ext), height_(spec.height) {
        sink_ = make(out_.path(), t.shown, spec, storage, t.wo);
    }
    bool ok() const { return sink_ != nullptr; }
    void write(int n, const void* src) override {
        check_rows(n, next_, height_);
        sink_->write(n, src);
        next_ += n;
    }
    void close() override {
        if (next_ != height_) throw std::logic_error(fmt::format("RowWriter::close() after {} of {} rows", next_, height_));
        sink_->finish();
        sink_.reset();
        out_.commit();
    }
    int next_row() const override { return next_; }
    std::size_t working_bytes() const override { return sink_ ? sink_->working : 0; }
    bool streamed() const override { return true; }

private:
    AtomicOutput out_;  // declared first: the sink (and its descriptor) goes before the temporary
    std::unique_ptr<detail::RowSink> sink_;
    int height_, next_ = 0;
};

class WholeWriter final : public RowWriter {
public:
    WholeWriter(std::string path, const ImageSpec& spec, DataType storage, const WriteOptions& wo)
        : path_(std::move(path)), wo_(wo), img_(spec, storage, Uninitialized{}) {}
    void write(int n, const void* src) override {
        check_rows(n, next_, img_.height());
        std::memcpy(img_.row<unsigned char>(next_), src, img_.row_bytes() * std::size_t(n));
        next_ += n;
    }
    void close() override {
        if (next_ != img_.height())
            throw std::logic_error(fmt::format("RowWriter::close() after {} of {} rows", next_, img_.height()));
        write_image(path_, img_, wo_);
    }
    int next_row() const override { return next_; }
    std::size_t working_bytes() const override { return img_.bytes(); }
    bool streamed() const override { return false; }

private:
    std::string path_;
    WriteOptions wo_;
    Image img_;
    int next_ = 0;
};

}  // namespace

std::unique_ptr<RowWriter> RowWriter::create(const std::string& path, const ImageSpec& spec, DataType storage,
                                             const WriteOptions& wo) {
    const Target t = target(path, wo);
    const SinkMaker make = exr_streams(path, t)    ? detail::exr_row_sink
                           : tiff_streams(path, t) ? detail::tiff_row_sink
                           : png_streams(path, t)  ? detail::png_row_sink
                                                   : nullptr;
    if (make) {
        auto w = std::make_unique<StreamWriter>(path, t, spec, storage, make);
        if (w->ok()) return w;
    }
    return std::make_unique<WholeWriter>(path, spec, storage, wo);
}

std::optional<std::size_t> row_writer_bytes(const std::string& path, const ImageSpec& spec, DataType storage,
                                            const WriteOptions& wo) {
    const Target t = target(path, wo);
    const std::string file = path == "-" ? "x." + t.ext : path;
    if (png_streams(path, t)) return detail::png_sink_bytes(file, spec, storage, t.wo);
    if (tiff_streams(path, t)) return detail::tiff_sink_bytes(file, spec, storage, t.wo);
    if (!exr_streams(path, t)) return std::nullopt;
    return detail::exr_sink_bytes(file, spec, storage, t.wo);
}

}  // namespace parvo
