// Output side of io: atomic temporary files, standard input/output, single-image writes.
#include <parvo/io.h>

#include "io_internal.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace parvo {
namespace detail {

namespace {
std::string temp_dir() {
    const char* t = std::getenv("TMPDIR");
    return t && *t ? t : "/tmp";
}

void copy_fd(int from, int to, const std::string& what) {
    char buf[1 << 16];
    for (;;) {
        ssize_t n = ::read(from, buf, sizeof buf);
        if (n == 0) return;
        if (n < 0) {
            if (errno == EINTR) continue;
            throw Error(what, std::strerror(errno));
        }
        for (ssize_t off = 0; off < n;) {
            ssize_t w = ::write(to, buf + off, size_t(n - off));
            if (w < 0) {
                if (errno == EINTR) continue;
                throw Error(what, std::strerror(errno));
            }
            off += w;
        }
    }
}
}  // namespace

std::string make_temp_path(const std::string& dir, const std::string& base, const std::string& ext) {
    std::string tmpl = dir + "/." + base + ".parvo-tmp-XXXXXX" + (ext.empty() ? "" : "." + ext);
    const int suffix = ext.empty() ? 0 : int(ext.size() + 1);
    int fd = ::mkstemps(tmpl.data(), suffix);
    if (fd < 0) throw Error(dir, std::string("cannot create a temporary file: ") + std::strerror(errno));
    ::close(fd);
    return tmpl;
}

StdinFile::StdinFile(const std::string& path) : path_(path) {
    if (path != "-") return;
    path_ = make_temp_path(temp_dir(), "stdin", "");
    temp_ = true;
    int fd = ::open(path_.c_str(), O_WRONLY | O_TRUNC);
    if (fd < 0) throw Error("<stdin>", std::strerror(errno));
    try {
        copy_fd(0, fd, "<stdin>");
    } catch (...) {
        ::close(fd);
        ::unlink(path_.c_str());
        throw;
    }
    ::close(fd);
}

StdinFile::~StdinFile() {
    if (temp_) ::unlink(path_.c_str());
}

const char* oiio_type_name(DataType t) {
    // OIIO spells 32-bit unsigned "uint": TypeDesc("uint32") is UNKNOWN and EXR then writes half.
    static const char* names[] = {"uint8", "uint16", "uint", "half", "float", "double"};
    return names[int(t)];
}

void write_oiio(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt) {
    auto out = OIIO::ImageOutput::create(file);
    if (!out) throw Error(shown, "no image format for this file name: " + OIIO::geterror());
    const ImageSpec& s = img.spec();
    const DataType type = opt.type ? *opt.type : s.original_type;
    OIIO::ImageSpec spec(img.width(), img.height(), img.channels(), OIIO::TypeDesc(oiio_type_name(type)));
    spec.channelnames = s.channel_names;
    spec.alpha_channel = s.alpha_channel;
    spec.x = s.data_window.x;
    spec.y = s.data_window.y;
    spec.full_x = s.display_window.x;
    spec.full_y = s.display_window.y;
    spec.full_width = s.display_window.width > 0 ? s.display_window.width : img.width();
    spec.full_height = s.display_window.height > 0 ? s.display_window.height : img.height();
    for (const auto& [k, v] : s.metadata) spec.attribute(k, v);
    spec.attribute("oiio:ColorSpace", s.colorspace == ColorSpace::srgb ? "sRGB" : "Linear");
    if (s.alpha_channel >= 0 && !s.alpha_premultiplied) spec.attribute("oiio:UnassociatedAlpha", 1);
    if (!opt.compression.empty()) spec.attribute("compression", opt.compression);
    if (opt.tile_width > 0) {
        spec.tile_width = opt.tile_width;
        spec.tile_height = opt.tile_height > 0 ? opt.tile_height : opt.tile_width;
    }
    static const OIIO::TypeDesc src_type[] = {OIIO::TypeDesc::UINT8, OIIO::TypeDesc::UINT16,
                                              OIIO::TypeDesc::UINT32, OIIO::TypeDesc::HALF,
                                              OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::DOUBLE};
    if (!out->open(file, spec)) throw Error(shown, out->geterror());
    if (!out->write_image(src_type[int(img.storage())], img.raw())) throw Error(shown, out->geterror());
    if (!out->close()) throw Error(shown, out->geterror());
}

}  // namespace detail

AtomicOutput::AtomicOutput(std::string dest, std::string ext_for_stdout) : dest_(std::move(dest)) {
    if (dest_.empty()) throw UsageError("output path is empty");
    if (dest_ == "-") {
        temp_ = detail::make_temp_path(detail::temp_dir(), "stdout", ext_for_stdout);
        return;
    }
    const auto slash = dest_.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : dest_.substr(0, slash));
    const std::string base = slash == std::string::npos ? dest_ : dest_.substr(slash + 1);
    struct stat st{};
    if (::stat(dest_.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw Error(dest_, "is a directory");
    temp_ = detail::make_temp_path(dir, base, file_extension(base));
}

AtomicOutput::~AtomicOutput() {
    if (!done_ && !temp_.empty()) ::unlink(temp_.c_str());
}

void AtomicOutput::commit() {
    const std::string shown = dest_ == "-" ? "<stdout>" : dest_;
    int fd = ::open(temp_.c_str(), O_RDONLY);
    if (fd < 0) throw Error(shown, std::strerror(errno));
    if (dest_ == "-") {
        try {
            detail::copy_fd(fd, 1, shown);
        } catch (...) {
            ::close(fd);
            throw;
        }
        ::close(fd);
        ::unlink(temp_.c_str());
        done_ = true;
        return;
    }
    if (::fsync(fd) != 0) {
        const int e = errno;
        ::close(fd);
        throw Error(shown, std::string("cannot flush: ") + std::strerror(e));
    }
    ::close(fd);
    struct stat st{};
    if (::stat(dest_.c_str(), &st) == 0) ::chmod(temp_.c_str(), st.st_mode & 07777);
    else ::chmod(temp_.c_str(), 0666 & ~[] { mode_t m = ::umask(0); ::umask(m); return m; }());
    if (::rename(temp_.c_str(), dest_.c_str()) != 0) throw Error(shown, std::strerror(errno));
    done_ = true;
}

void refuse_overwriting_input(const std::vector<std::string>& inputs, const std::string& out) {
    if (out == "-") return;
    struct stat so{};
    const bool out_exists = ::stat(out.c_str(), &so) == 0;
    for (const auto& in : inputs) {
        if (in == "-") continue;
        struct stat si{};
        if (in == out || (out_exists && ::stat(in.c_str(), &si) == 0 && si.st_dev == so.st_dev && si.st_ino == so.st_ino))
            throw UsageError(out + ": output would overwrite input " + in);
    }
}

}  // namespace parvo
