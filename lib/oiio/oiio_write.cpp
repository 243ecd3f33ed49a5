// Writing through OpenImageIO: single images in any format it writes, and tiled MIP files other
// than OpenEXR (io_exr_write.cpp writes those itself).
#include "oiio_internal.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

namespace parvo::detail {

OIIO::TypeDesc oiio_type(DataType t) {
    static const OIIO::TypeDesc types[] = {OIIO::TypeDesc::UINT8, OIIO::TypeDesc::UINT16, OIIO::TypeDesc::UINT32,
                                           OIIO::TypeDesc::HALF,  OIIO::TypeDesc::FLOAT,  OIIO::TypeDesc::DOUBLE};
    return types[int(t)];
}

namespace {

// Size, type, channels and alpha of `img`; with `windows`, its data and display windows too.
OIIO::ImageSpec base_spec(const Image& img, DataType type, bool windows) {
    const ImageSpec& s = img.spec();
    OIIO::ImageSpec spec(img.width(), img.height(), img.channels(), oiio_type(type));
    spec.channelnames = s.channel_names;
    spec.alpha_channel = s.alpha_channel;
    if (!windows) return spec;
    spec.x = s.data_window.x;
    spec.y = s.data_window.y;
    spec.full_x = s.display_window.x;
    spec.full_y = s.display_window.y;
    spec.full_width = s.display_window.width > 0 ? s.display_window.width : img.width();
    spec.full_height = s.display_window.height > 0 ? s.display_window.height : img.height();
    return spec;
}

// A write-only file on a plain descriptor that remembers the first failure and its errno. Some
// OIIO writers ignore short writes (PNG on a full disk "succeeded" with a truncated file);
// through this proxy none can.
class CheckedFile final : public OIIO::Filesystem::IOProxy {
public:
    explicit CheckedFile(const std::string& path) : IOProxy(path, Write) {
        fd_ = ::open(path.c_str(), O_RDWR | O_TRUNC | O_CLOEXEC);
        if (fd_ < 0) {
            error_ = errno;
            m_mode = Closed;
        }
    }
    ~CheckedFile() override { close(); }
    const char* proxytype() const override { return "parvo-checked"; }
    void close() override {
        if (fd_ >= 0 && ::close(fd_) != 0 && error_ == 0) error_ = errno;
        fd_ = -1;
        m_mode = Closed;
    }
    size_t write(const void* buf, size_t size) override {
        const size_t n = pwrite(buf, size, m_pos);
        m_pos += int64_t(n);
        return n;
    }
    size_t pwrite(const void* buf, size_t size, int64_t offset) override {
        const char* p = static_cast<const char*>(buf);
        size_t done = 0;
        while (done < size && fd_ >= 0) {
            const ssize_t w = ::pwrite(fd_, p + done, size - done, off_t(offset) + off_t(done));
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) {
                if (error_ == 0) error_ = w < 0 ? errno : EIO;
                break;
            }
            done += size_t(w);
        }
        end_ = std::max(end_, offset + int64_t(done));
        return done;
    }
    size_t read(void* buf, size_t size) override {
        const size_t n = pread(buf, size, m_pos);
        m_pos += int64_t(n);
        return n;
    }
    size_t pread(void* buf, size_t size, int64_t offset) override {
        const ssize_t r = fd_ >= 0 ? ::pread(fd_, buf, size, off_t(offset)) : -1;
        return r > 0 ? size_t(r) : 0;
    }
    size_t size() const override { return size_t(end_); }
    int error_number() const { return error_; }

private:
    int fd_ = -1, error_ = 0;
    int64_t end_ = 0;
};

}  // namespace

void write_oiio_unguarded(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt) {
    auto fail = [&](const std::string& msg) {
        return Error(shown, msg.empty() ? "could not write it" : one_line(msg, file, shown));
    };
    // The proxy outlives the writer: on an error path the writer's destructor still closes the
    // file through it (ASan: stack-use-after-scope on a full disk when it was declared after).
    CheckedFile proxy(file);
    if (!proxy.opened()) throw Error(shown, std::strerror(proxy.error_number()));
    auto out = OIIO::ImageOutput::create(file);
    if (!out) throw Error(shown, "no image format for this file name");
    const ImageSpec& s = img.spec();
    const DataType type = opt.type ? *opt.type : s.original_type;
    OIIO::ImageSpec spec = base_spec(img, type, true);
    // Metadata travels, but not the input's compression (outputs get the format default unless
    // asked) nor OIIO's own bookkeeping.
    for (const auto& [k, v] : s.metadata)
        if (k != "compression" && k.rfind("oiio:", 0) != 0) spec.attribute(k, v);
    spec.attribute("oiio:ColorSpace", s.colorspace == ColorSpace::srgb ? "sRGB" : "Linear");
    if (s.alpha_channel >= 0 && !s.alpha_premultiplied) spec.attribute("oiio:UnassociatedAlpha", 1);
    if (!opt.compression.empty()) spec.attribute("compression", opt.compression);
    if (opt.type == DataType::half) spec.attribute("tiff:half", 1);  // asked for: as parvo's TIFF writer
    if (opt.tile_width > 0) {
        spec.tile_width = opt.tile_width;
        spec.tile_height = opt.tile_height > 0 ? opt.tile_height : opt.tile_width;
    }
    // Not for TIFF: libtiff sees its own short writes, and through the proxy OIIO 2.4 pointed the
    // header of a TIFF with an Exif block (every sRGB one) at that block: an unreadable file.
    const bool proxied = std::string(out->format_name()) != "tiff" && out->supports("ioproxy") && out->set_ioproxy(&proxy);
    if (!proxied) proxy.close();  // this writer opens the path itself
    auto written = [&] {
        if (proxied && proxy.error_number()) throw Error(shown, std::strerror(proxy.error_number()));
    };
    if (!out->open(file, spec)) written(), throw fail(out->geterror());
    if (!out->write_image(oiio_type(img.storage()), img.raw())) written(), throw fail(out->geterror());
    if (!out->close()) written(), throw fail(out->geterror());
    proxy.close();
    written();
}


namespace {

OIIO::ImageSpec level_spec(const Image& lv, bool level0, Rounding rounding, DataType type, const TiledOptions& o,
                           const Attributes& attrs, const std::string& avg) {
    const ImageSpec& s = lv.spec();
    OIIO::ImageSpec spec = base_spec(lv, type, level0);  // level 0 keeps its windows
    for (const auto& [k, v] : attrs) spec.attribute(k, v);
    spec.tile_width = o.tile, spec.tile_height = o.height();
    spec.attribute("openexr:roundingmode", rounding == Rounding::down ? 0 : 1);
    spec.attribute("oiio:AverageColor", avg);
    spec.attribute("oiio:ColorSpace", s.colorspace == ColorSpace::srgb ? "sRGB" : "Linear");
    if (s.alpha_channel >= 0 && !s.alpha_premultiplied) spec.attribute("oiio:UnassociatedAlpha", 1);
    // Separate planes when asked (PRMan's files), and then PRMan's metadata without Exif.
    if (!attrs.count("planarconfig")) spec.attribute("planarconfig", "contig");
    if (attrs.count("PixarTextureFormat")) spec.attribute("tiff:write_exif", 0);
    return spec;
}

}  // namespace

void write_mip_oiio(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                    bool first_is_level0, Rounding rounding, const Attributes& attrs, const std::string& avg,
                    const TiledOptions& o) {
    auto out = OIIO::ImageOutput::create(file);
    if (!out) throw Error(shown, "no image format for this file name");
    // TIFF stores MIP levels as reduced-resolution subimages (as maketx writes them).
    const bool mip = out->supports("mipmap");
    if (!out->supports("tiles") || (!mip && !out->supports("multiimage")))
        throw UsageError(shown + ": format " + out->format_name() + " holds no tiled MIP maps (use .exr, .tx or .tif)");
    const auto append = mip ? OIIO::ImageOutput::AppendMIPLevel : OIIO::ImageOutput::AppendSubimage;
    const bool exr = std::string(out->format_name()) == "openexr";
    for (std::size_t k = 0; k < levels.size(); ++k) {
        const Image& lv = *levels[k];
        DataType type = o.type ? *o.type : lv.spec().original_type;
        if (exr && (type == DataType::uint8 || type == DataType::uint16)) type = DataType::half;
        if (exr && type == DataType::float64) type = DataType::float32;
        OIIO::ImageSpec spec = level_spec(lv, k == 0 && first_is_level0, rounding, type, o, attrs, avg);
        spec.attribute("compression", !o.compression.empty() ? o.compression : exr ? "zip" : "none");
        if (o.type == DataType::half) spec.attribute("tiff:half", 1);
        if (!out->open(file, spec, k == 0 ? OIIO::ImageOutput::Create : append))
            throw Error(shown, out->geterror());
        if (!out->write_image(oiio_type(lv.storage()), lv.raw())) throw Error(shown, out->geterror());
    }
    if (!out->close()) throw Error(shown, out->geterror());
}

}  // namespace parvo::detail
