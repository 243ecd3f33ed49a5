// Image I/O through OpenImageIO (OpenEXR through OpenEXR's core, io_exr.cpp), with the guards
// asset builds need: the contents decide the reader, sizes are checked against the memory cap before allocation,
// and every output goes through AtomicOutput.
#include <parvo/io.h>

#include "io_internal.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace parvo {

namespace {

DataType storage_for(OIIO::TypeDesc t) {
    switch (t.basetype) {
        case OIIO::TypeDesc::UINT8: return DataType::uint8;
        case OIIO::TypeDesc::UINT16: return DataType::uint16;
        case OIIO::TypeDesc::UINT32: return DataType::uint32;
        case OIIO::TypeDesc::HALF: return DataType::half;
        case OIIO::TypeDesc::DOUBLE: return DataType::float64;
        default: return DataType::float32;  // float, signed and 64-bit integers
    }
}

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

// The OIIO format a file name's extension stands for ("" if none or unknown).
std::string format_for_extension(const std::string& ext) {
    static const std::map<std::string, std::string> table = [] {
        std::map<std::string, std::string> t;
        std::string list;
        OIIO::getattribute("extension_list", list);  // "openexr:exr,sxr;tiff:tif,tiff,tx;..."
        std::size_t pos = 0;
        while (pos < list.size()) {
            std::size_t end = list.find(';', pos);
            if (end == std::string::npos) end = list.size();
            const std::string entry = list.substr(pos, end - pos);
            const std::size_t colon = entry.find(':');
            if (colon != std::string::npos) {
                std::size_t e = colon + 1;
                while (e < entry.size()) {
                    std::size_t comma = entry.find(',', e);
                    if (comma == std::string::npos) comma = entry.size();
                    t.emplace(entry.substr(e, comma - e), entry.substr(0, colon));
                    e = comma + 1;
                }
            }
            pos = end + 1;
        }
        return t;
    }();
    const auto it = table.find(ext);
    return it == table.end() ? "" : it->second;
}

// OIIO settings every read relies on, set once: no guessing through all 30 readers when the
// named one fails (some misbehave on arbitrary bytes), and channel counts limited by the memory
// cap rather than OIIO's fixed 1024.
void configure_oiio() {
    static std::once_flag once;
    std::call_once(once, [] {
        OIIO::attribute("try_all_readers", 0);
        OIIO::attribute("limits:channels", 1 << 20);
        // Sizes are checked against ReadOptions::max_memory after open(), with a better message.
        OIIO::attribute("limits:imagesize_MB", INT_MAX);
    });
}

// Walks the PNG chunk list: each length must fit in the file and the list must reach IEND.
// libpng reads only up to the last IDAT, so a PNG cut inside its final chunk reads "fine"; and a
// text chunk claiming more bytes than the file holds made libpng spin for seconds (found by
// fuzz_read_image: 183 bytes, 2.6 s of CPU).
void check_png_chunks(const std::string& path, const std::string& shown) {
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    const uint64_t size = uint64_t(f.tellg());
    uint64_t at = 8;
    for (;;) {
        unsigned char h[8];
        f.seekg(std::streamoff(at));
        if (at + 12 > size || !f.read(reinterpret_cast<char*>(h), 8))
            throw Error(shown, "truncated PNG file (no IEND chunk at the end)");
        const uint64_t len = uint64_t(h[0]) << 24 | uint64_t(h[1]) << 16 | uint64_t(h[2]) << 8 | h[3];
        const std::string type(reinterpret_cast<const char*>(h + 4), 4);
        if (len > size - at - 12)
            throw Error(shown, fmt::format("malformed PNG: chunk '{}' at byte {} claims {} bytes, past the end of the "
                                           "file ({} bytes)", printable(type), at, len, size));
        if (type == "IEND") return;
        at += 12 + len;
    }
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

ColorSpace guess_colorspace(const OIIO::ImageSpec& s, const std::string& format) {
    std::string cs = s.get_string_attribute("oiio:ColorSpace");
    std::transform(cs.begin(), cs.end(), cs.begin(), ::tolower);
    if (cs == "srgb" || cs == "srgb_texture" || cs == "srgb_rec709_scene") return ColorSpace::srgb;
    if (cs == "linear" || cs == "lin_srgb" || cs == "lin_rec709" || cs == "scene_linear") return ColorSpace::linear;
    if (s.format.basetype == OIIO::TypeDesc::UINT8 &&
        (format == "png" || format == "jpeg" || format == "bmp" || format == "targa" || format == "gif"))
        return ColorSpace::srgb;
    return ColorSpace::linear;
}

ImageSpec to_spec(const OIIO::ImageSpec& s, const std::string& format, const ReadOptions& opt) {
    ImageSpec spec;
    spec.width = s.width;
    spec.height = s.height;
    spec.channels = s.nchannels;
    spec.channel_names = s.channelnames;
    if (int(spec.channel_names.size()) != s.nchannels) spec.channel_names = default_channel_names(s.nchannels);
    spec.alpha_channel = s.alpha_channel;
    // OpenEXR and most TIFFs hold associated alpha; PNG and friends never do.
    const bool unassociated = s.get_int_attribute("oiio:UnassociatedAlpha", 0) != 0 || format == "png" ||
                              format == "jpeg" || format == "targa" || format == "bmp" || format == "gif";
    spec.alpha_premultiplied = !unassociated;
    spec.colorspace = opt.colorspace ? *opt.colorspace : guess_colorspace(s, format);
    spec.original_type = storage_for(s.format);
    spec.data_window = Window{s.x, s.y, s.width, s.height};
    spec.display_window = Window{s.full_x, s.full_y, s.full_width, s.full_height};
    for (const auto& p : s.extra_attribs)
        if (p.type() == OIIO::TypeString) spec.metadata[p.name().string()] = p.get_string();
    return spec;
}

// Every guard that needs no decoder: a readable regular file whose contents and name agree on a
// format, complete if PNG. Returns the OIIO format name.
std::string identify(const std::string& path, const std::string& shown, const ReadOptions& opt) {
    configure_oiio();
    check_readable(path, shown);
    const std::string format = sniff_format(path);
    const std::string ext = path == shown ? file_extension(path) : "";
    const std::string named = format_for_extension(ext);
    if (!format.empty() && !named.empty() && named != format)
        throw Error(shown, fmt::format("the contents are {} but the name ends in .{} ({})", format, ext, named));
    if (format.empty() && named.empty())
        throw Error(shown, ext.empty() ? "not an image format parvo recognises from its contents"
                                       : "." + ext + " is not an image format OpenImageIO reads");
    if (named == "null" || named == "term") throw Error(shown, "." + ext + " is not an image file format");
    if (format == "png") check_png_chunks(path, shown);
    return format.empty() ? named : format;
}

// OpenEXR goes through OpenEXR's core (io_exr.cpp); its messages name the real path.
template <class F>
auto exr_call(const std::string& path, const std::string& shown, F f) -> decltype(f()) {
    try {
        return f();
    } catch (const Error& e) {
        const std::string what = e.what();
        const std::string reason = what.rfind(path + ": ", 0) == 0 ? what.substr(path.size() + 2) : what;
        throw Error(shown, detail::one_line(reason, path, shown));
    } catch (const std::bad_alloc&) {
        throw Error(shown, "out of memory while reading it");
    }
}

// Opens a file identify() accepted with OIIO and checks what the header says.
std::unique_ptr<OIIO::ImageInput> open_oiio(const std::string& path, const std::string& shown,
                                            const std::string& format, const ReadOptions& opt) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // PNG/TIFF: give us alpha as stored
    std::unique_ptr<OIIO::ImageInput> in;
    try {
        in = OIIO::ImageInput::create(format, false, &config);
        OIIO::ImageSpec spec;
        if (in && !in->open(path, spec, config)) {
            const std::string msg = in->geterror();
            throw Error(shown, msg.empty() ? "OpenImageIO could not open it" : detail::one_line(msg, path, shown));
        }
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw Error(shown, "out of memory while reading the header");
    } catch (const std::exception& e) {
        throw Error(shown, detail::one_line(e.what(), path, shown));
    }
    if (!in) throw Error(shown, detail::one_line(OIIO::geterror(), path, shown));
    if (opt.subimage > 0 && !in->seek_subimage(opt.subimage, 0))
        throw Error(shown, fmt::format("has no subimage {}", opt.subimage));
    if (opt.miplevel > 0 && !in->seek_subimage(opt.subimage, opt.miplevel))
        throw Error(shown, fmt::format("has no MIP level {}", opt.miplevel));
    const auto& s = in->spec();
    if (s.deep) throw Error(shown, "deep images are not supported");
    if (s.width <= 0 || s.height <= 0 || s.nchannels <= 0 || s.depth <= 0)
        throw Error(shown, fmt::format("empty image ({}x{}, {} channels)", s.width, s.height, s.nchannels));
    if (s.depth > 1) throw Error(shown, "volume images are not supported");
    // Found by the round-trip tests: OIIO 2.4.7 returns zeros for every pixel of a one-row TIFF
    // with 64-bit float samples (the file itself is fine). Refuse rather than hand out zeros.
    if (format == "tiff" && s.format == OIIO::TypeDesc::DOUBLE && s.height == 1 && OIIO::openimageio_version() < 20500)
        throw Error(shown, "one-row TIFF with 64-bit float samples: OpenImageIO 2.4 reads it as zeros "
                           "(store it as 32-bit float or OpenEXR)");
    const DataType st = opt.keep_storage ? storage_for(s.format) : DataType::float32;
    require_memory(shown, double(s.width) * s.height * s.nchannels * type_size(st), opt.max_memory,
                   fmt::format("{}x{} with {} channels", s.width, s.height, s.nchannels));
    return in;
}

}  // namespace

std::size_t default_memory_cap() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
    double ram = pages > 0 && size > 0 ? double(pages) * double(size) : double(std::size_t(8) << 30);
    // In a container the cgroup limit, not the machine, is what an allocation runs into.
    std::ifstream cg("/sys/fs/cgroup/memory.max");
    double limit = 0;
    if (cg >> limit && limit > 0) ram = std::min(ram, limit);
    return std::size_t(ram / 2);
}

void require_memory(const std::string& file, double bytes, std::size_t cap, const std::string& what) {
    if (bytes > double(cap))
        throw Error(file, fmt::format("{} needs {:.0f} MiB, over the memory cap of {} MiB (--max-memory)", what,
                                      std::ceil(bytes / 1048576.0), cap >> 20));
}

std::size_t parse_memory_size(const std::string& text) {
    const std::string bad = "memory size '" + printable(text) + "' ";
    // Digits, an optional fraction, an optional unit: no signs, exponents, hex or spaces.
    std::size_t i = 0;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i;
    const std::size_t int_end = i;
    if (i < text.size() && text[i] == '.') {
        ++i;
        while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i;
    }
    if (int_end == 0 || i > 24) throw UsageError(bad + "is not a number with an optional unit (e.g. 512M, 4G)");
    const double v = std::strtod(text.substr(0, i).c_str(), nullptr);
    const std::string unit = text.substr(i);
    double mul = 0;
    if (unit.empty() || unit == "B") mul = 1;
    else if (unit == "K" || unit == "k" || unit == "KiB") mul = 1024.0;
    else if (unit == "M" || unit == "m" || unit == "MiB") mul = 1048576.0;
    else if (unit == "G" || unit == "g" || unit == "GiB") mul = 1073741824.0;
    else if (unit == "T" || unit == "t" || unit == "TiB") mul = 1099511627776.0;
    else throw UsageError(bad + "has an unknown unit '" + printable(unit) + "' (K, M, G, T)");
    const double bytes = v * mul;
    if (!(bytes >= 1)) throw UsageError(bad + "must be at least 1 byte");
    if (bytes > 1e18) throw UsageError(bad + "is too large");
    return std::size_t(bytes);
}

std::string file_extension(const std::string& path) {
    const auto slash = path.find_last_of('/');
    const auto dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string e = path.substr(dot + 1);
    std::transform(e.begin(), e.end(), e.begin(), ::tolower);
    return e;
}

ImageInfo probe_image(const std::string& path, const ReadOptions& opt) {
    const detail::StdinFile source(path, opt.max_memory);
    const QuietStderr quiet;
    const std::string format = identify(source.path(), source.shown(), opt);
    if (format == "openexr")
        return exr_call(source.path(), source.shown(), [&] { return detail::probe_exr(source.path(), opt); });
    auto in = open_oiio(source.path(), source.shown(), format, opt);
    ImageInfo info;
    info.format = in->format_name();
    info.spec = to_spec(in->spec(), info.format, opt);
    info.tiled = in->spec().tile_width > 0;
    while (info.subimages < 100000 && in->seek_subimage(info.subimages, 0)) ++info.subimages;
    in->seek_subimage(opt.subimage, 0);
    for (int m = 0; m < 64 && in->seek_subimage(opt.subimage, m); ++m)
        info.levels.emplace_back(in->spec().width, in->spec().height);
    in->close();
    return info;
}

Image read_image(const std::string& path, const ReadOptions& opt) {
    const detail::StdinFile source(path, opt.max_memory);
    const std::string& shown = source.shown();
    const QuietStderr quiet;
    const std::string format = identify(source.path(), shown, opt);
    if (format == "openexr") return exr_call(source.path(), shown, [&] { return detail::read_exr(source.path(), opt); });
    auto in = open_oiio(source.path(), shown, format, opt);
    const OIIO::ImageSpec& s = in->spec();
    ImageSpec spec = to_spec(s, format, opt);
    const DataType st = opt.keep_storage ? storage_for(s.format) : DataType::float32;
    try {
        Image img(spec, st, Uninitialized{});  // OIIO fills every pixel or fails
        const bool ok = in->read_image(opt.subimage, opt.miplevel, 0, s.nchannels, detail::oiio_type(st), img.raw());
        // A reader may succeed yet record a complaint (libjpeg: "Premature end of JPEG file", then
        // grey padding): the pixels are not the file's, so that is an error too.
        const std::string msg = in->geterror();
        if (!ok || !msg.empty())
            throw Error(shown, msg.empty() ? "could not read the pixels" : detail::one_line(msg, source.path(), shown));
        in->close();
        return img;
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw Error(shown, "out of memory while reading the pixels (try a lower --max-memory to refuse earlier)");
    } catch (const std::exception& e) {
        throw Error(shown, detail::one_line(e.what(), source.path(), shown));
    }
}

void write_image(const std::string& path, const Image& img, const WriteOptions& opt) {
    AtomicOutput out(path, opt.format.empty() ? "exr" : opt.format);
    const QuietStderr quiet;
    detail::write_oiio(out.path(), path == "-" ? "<stdout>" : path, img, opt);
    out.commit();
}

}  // namespace parvo
