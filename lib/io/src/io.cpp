// Image I/O through OpenImageIO (the plugin, oiio_plugin.h; OpenEXR read through OpenEXR's core,
// io_exr.cpp; plain PNG and common TIFF read by io_png.cpp and io_tiff_read.cpp; PNG, TIFF and
// scanline EXR written by parvo, io_png_write.cpp, io_tiff_write.cpp and io_exr_scanline.cpp),
// with the guards asset builds need: the contents decide the reader, sizes are checked against
// the memory cap before allocation, and every output goes through AtomicOutput.
#include <parvo/io.h>

#include "io_internal.h"
#include "io_png_write.h"
#include "oiio_plugin.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <mutex>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace parvo {

namespace {

// Formats recognised from their first bytes, by OIIO plugin name. Content decides the reader;
// the extension only has to agree (a PNG named .exr is refused rather than guessed at).
std::string sniff_format(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    unsigned char m[16] = {};
    f.read(reinterpret_cast<char*>(m), sizeof m);
    const auto n = std::size_t(f.gcount());
    auto is = [&](std::initializer_list<int> bytes, std::size_t at = 0) {
        if (at + bytes.size() > n) return false;
        std::size_t i = at;
        for (int b : bytes)
            if (b >= 0 && m[i++] != b) return false;
            else if (b < 0) ++i;
        return true;
    };
    if (is({0x76, 0x2f, 0x31, 0x01})) return "openexr";
    if (is({0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a})) return "png";
    if (is({0xff, 0xd8, 0xff})) return "jpeg";
    if (is({'I', 'I', 42, 0}) || is({'M', 'M', 0, 42}) || is({'I', 'I', 43, 0}) || is({'M', 'M', 0, 43})) return "tiff";
    if (is({'#', '?', 'R', 'A', 'D', 'I', 'A', 'N', 'C', 'E'}) || is({'#', '?', 'R', 'G', 'B', 'E'})) return "hdr";
    if (is({'G', 'I', 'F', '8'})) return "gif";
    if (is({'B', 'M'}) && n >= 14) return "bmp";
    if (is({'D', 'D', 'S', ' '})) return "dds";
    if (is({'8', 'B', 'P', 'S'})) return "psd";
    if (is({'R', 'I', 'F', 'F', -1, -1, -1, -1, 'W', 'E', 'B', 'P'})) return "webp";
    if (n >= 3 && m[0] == 'P' && m[1] >= '1' && m[1] <= '7' && std::isspace(m[2])) return "pnm";
    return "";
}

// Walks the PNG chunk list: each length must fit in the file and the list must reach IEND.
// libpng reads only up to the last IDAT, so a PNG cut inside its final chunk reads "fine"; and a
// text chunk claiming more bytes than the file holds made libpng spin for seconds (found by
// fuzz_read_image: 183 bytes, 2.6 s of CPU).
void check_png_chunks(const std::string& path, const std::string& shown) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw Error(shown, std::strerror(errno));
    struct stat st{};
    const uint64_t size = ::fstat(fd, &st) == 0 ? uint64_t(st.st_size) : 0;
    uint64_t at = 8;
    for (;;) {  // one 8-byte read per chunk header (a buffered stream re-read the whole file)
        unsigned char h[8];
        if (at + 12 > size || ::pread(fd, h, 8, off_t(at)) != 8) {
            ::close(fd);
            throw Error(shown, "truncated PNG file (no IEND chunk at the end)");
        }
        const uint64_t len = uint64_t(h[0]) << 24 | uint64_t(h[1]) << 16 | uint64_t(h[2]) << 8 | h[3];
        const std::string type(reinterpret_cast<const char*>(h + 4), 4);
        if (len > size - at - 12) {
            ::close(fd);
            throw Error(shown, fmt::format("malformed PNG: chunk '{}' at byte {} claims {} bytes, past the end of the "
                                           "file ({} bytes)", printable(type), at, len, size));
        }
        if (type == "IEND") break;
        at += 12 + len;
    }
    ::close(fd);
}

// Some codec libraries print straight to stderr (libpng's default handlers: "libpng error: ...",
// "libpng warning: iCCP: known incorrect sRGB profile"). The library never prints, so while OIIO
// works fd 2 points at a scratch file whose contents are dropped (errors reach OIIO's message
// too). Sanitizer runs therefore send reports to files (log_path, scripts/test --sanitize).
class QuietStderr {
public:
    QuietStderr() {
        std::lock_guard<std::mutex> lock(mutex());
        if (depth()++ > 0) return;
        saved() = ::dup(2);
        const int scratch = ::memfd_create("parvo-stderr", MFD_CLOEXEC);
        if (saved() < 0 || scratch < 0 || ::dup2(scratch, 2) < 0) {
            if (saved() >= 0) ::close(saved());
            saved() = -1;
        }
        if (scratch >= 0) ::close(scratch);
    }
    ~QuietStderr() {
        std::lock_guard<std::mutex> lock(mutex());
        if (--depth() > 0 || saved() < 0) return;
        ::dup2(saved(), 2);
        ::close(saved());
        saved() = -1;
    }
    QuietStderr(const QuietStderr&) = delete;
    QuietStderr& operator=(const QuietStderr&) = delete;

private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    static int& depth() {
        static int d = 0;
        return d;
    }
    static int& saved() {
        static int fd = -1;
        return fd;
    }
};

// Check the file exists and is a readable regular file, with a reason worth printing.
void check_readable(const std::string& path, const std::string& shown) {
    struct stat st{};
    if (::stat(path.c_str(), &st) != 0) throw Error(shown, std::strerror(errno));
    if (S_ISDIR(st.st_mode)) throw Error(shown, "is a directory");
    if (!S_ISREG(st.st_mode)) throw Error(shown, "not a regular file");
    if (::access(path.c_str(), R_OK) != 0) throw Error(shown, std::strerror(errno));
    if (st.st_size == 0) throw Error(shown, "empty file");
}

// The format an extension names. OpenEXR's, PNG's and TIFF's need no OIIO (no plugin load for
// runs that read only those); TIFF's are OIIO's list for its TIFF reader.
std::string format_named(const std::string& ext, const std::string& shown) {
    if (ext.empty()) return "";
    if (ext == "exr" || ext == "sxr" || ext == "mxr") return "openexr";
    if (ext == "png") return "png";
    if (ext == "tif" || ext == "tiff" || ext == "tx" || ext == "env" || ext == "sm" || ext == "vsm") return "tiff";
    return detail::oiio(shown, "the ." + ext + " format").format_for_extension(ext);
}

}  // namespace

// Every guard that needs no decoder: a readable regular file whose contents and name agree on a
// format. Returns the OIIO format name. (PNG's chunk list is checked before OIIO sees the file;
// parvo's own PNG reader checks it itself.)
std::string detail::identify(const std::string& path, const std::string& shown) {
    check_readable(path, shown);
    const std::string format = sniff_format(path);
    const std::string ext = path == shown ? file_extension(path) : "";
    const std::string named = format_named(ext, shown);
    if (!format.empty() && !named.empty() && named != format)
        throw Error(shown, fmt::format("the contents are {} but the name ends in .{} ({})", format, ext, named));
    if (format.empty() && named.empty())
        throw Error(shown, ext.empty() ? "not an image format parvo recognises from its contents"
                                       : "." + ext + " is not an image format OpenImageIO reads");
    if (named == "null" || named == "term") throw Error(shown, "." + ext + " is not an image file format");
    return format.empty() ? named : format;
}

namespace {

using detail::own_png;
using detail::own_tiff;

using detail::own_exr;

// An Image as rows (its spec's size taken from the pixels, whatever the spec says).
ImageRows rows_of(const Image& img) {
    const auto* base = static_cast<const unsigned char*>(img.raw());
    const std::size_t stride = img.row_bytes();
    ImageRows r{img.spec(), img.storage(), [base, stride](int y) { return base + std::size_t(y) * stride; }};
    r.spec.width = img.width();
    r.spec.height = img.height();
    r.spec.channels = img.channels();
    return r;
}

// TIFF is read by io_tiff_read.cpp unless PARVO_TIFF_OIIO (own_tiff) or it declines. Its errors
// name `shown` already; only an allocation failure needs wording.
template <class F>
auto tiff_call(const std::string& shown, F f) -> decltype(f()) {
    try {
        return f();
    } catch (const std::bad_alloc&) {
        throw Error(shown, "out of memory while reading it");
    }
}

}  // namespace

ImageInfo probe_image(const std::string& path, const ReadOptions& opt) {
    const detail::StdinFile source(path, opt.max_memory);
    const QuietStderr quiet;
    const std::string format = detail::identify(source.path(), source.shown());
    if (format == "openexr")
        return detail::named_call(source.path(), source.shown(), [&] { return detail::probe_exr(source.path(), opt); });
    if (format == "png") {
        check_png_chunks(source.path(), source.shown());  // a probe reads only the header
        if (own_png())
            if (auto info = detail::probe_png(source.path(), source.shown(), opt)) return *info;
    }
    if (format == "tiff" && own_tiff())
        if (auto info = tiff_call(source.shown(), [&] { return detail::probe_tiff(source.path(), source.shown(), opt); }))
            return *info;
    const auto& plugin = detail::oiio(source.shown(), fmt::format("reading this {} file", format));
    return plugin.probe(source.path(), source.shown(), format, opt);
}

Image read_image(const std::string& path, const ReadOptions& opt) {
    const detail::StdinFile source(path, opt.max_memory);
    const std::string& shown = source.shown();
    const QuietStderr quiet;
    const std::string format = detail::identify(source.path(), shown);
    if (format == "openexr" && detail::exr_core_decodes(source.path(), opt))
        return detail::named_call(source.path(), shown, [&] { return detail::read_exr(source.path(), opt); });
    if (format == "png") {
        if (own_png())
            if (auto img = detail::read_png(source.path(), shown, opt)) return std::move(*img);
        check_png_chunks(source.path(), shown);
    }
    if (format == "tiff" && own_tiff())
        if (auto img = tiff_call(shown, [&] { return detail::read_tiff(source.path(), shown, opt); }))
            return std::move(*img);
    return detail::oiio(shown, fmt::format("reading this {} file", format)).read(source.path(), shown, format, opt);
}

void write_image_into(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt) {
    const QuietStderr quiet;
    // .png, .tif and plain .exr: parvo's parallel writers unless PARVO_PNG_OIIO / PARVO_TIFF_OIIO /
    // PARVO_EXR_OIIO or they decline (io_png_write.h, io_internal.h).
    if (own_png() && detail::write_png(file, shown, rows_of(img), opt)) return;
    if (own_tiff() && detail::write_tiff(file, shown, img, opt)) return;
    if (own_exr() && detail::write_exr_scanline(file, shown, rows_of(img), opt)) return;
    detail::write_oiio(file, shown, img, opt);
}

void write_tiled_oiio(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                      bool first_is_level0, Rounding rounding, const Attributes& attrs, const std::string& avg,
                      const TiledOptions& o) {
    const auto& plugin = detail::oiio(shown, fmt::format("writing this .{} pyramid", file_extension(shown)));
    plugin.write_mip(file, shown, levels, first_is_level0, rounding, attrs, avg, o);
}

std::string output_compression(const std::string& dest, const std::string& ext, const std::string& asked) {
    if (dest != "-" || !asked.empty()) return asked;
    for (const char* e : {"exr", "sxr", "tif", "tiff", "tx", "png"})
        if (ext == e) return "none";
    return asked;
}

void write_image(const std::string& path, const Image& img, const WriteOptions& opt) {
    const std::string ext = opt.format.empty() ? "exr" : opt.format;
    AtomicOutput out(path, ext);
    WriteOptions o = opt;
    o.compression = output_compression(path, ext, opt.compression);
    write_image_into(out.path(), path == "-" ? "<stdout>" : path, img, o);
    out.commit();
}

void write_image(const std::string& path, const ImageRows& rows, const WriteOptions& opt) {
    const std::string ext = opt.format.empty() ? "exr" : opt.format;
    AtomicOutput out(path, ext);
    const std::string shown = path == "-" ? "<stdout>" : path;
    WriteOptions o = opt;
    o.compression = output_compression(path, ext, opt.compression);
    if (!(own_png() && detail::write_png(out.path(), shown, rows, o)) &&
        !(own_exr() && detail::write_exr_scanline(out.path(), shown, rows, o))) {
        Image img(rows.spec, rows.storage, Uninitialized{});
        for (int y = 0; y < img.height(); ++y) std::memcpy(img.row<unsigned char>(y), rows.row(y), img.row_bytes());
        write_image_into(out.path(), shown, img, o);
    }
    out.commit();
}

}  // namespace parvo
