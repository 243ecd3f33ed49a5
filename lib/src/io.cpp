// Image I/O through OpenImageIO, with the guards asset builds need: malformed EXR files are
// checked before OIIO parses them, sizes are checked against the memory cap before allocation,
// and every output goes through AtomicOutput.
#include <parvo/io.h>

#include "io_internal.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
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

bool exr_magic(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    unsigned char m[4] = {0, 0, 0, 0};
    f.read(reinterpret_cast<char*>(m), 4);
    return f.gcount() == 4 && m[0] == 0x76 && m[1] == 0x2f && m[2] == 0x31 && m[3] == 0x01;
}

// Check the file exists and is a readable regular file, with a reason worth printing.
void check_readable(const std::string& path) {
    struct stat st{};
    if (::stat(path.c_str(), &st) != 0) throw Error(path, std::strerror(errno));
    if (S_ISDIR(st.st_mode)) throw Error(path, "is a directory");
    if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode) && !S_ISCHR(st.st_mode))
        throw Error(path, "not a regular file");
    if (::access(path.c_str(), R_OK) != 0) throw Error(path, std::strerror(errno));
    if (S_ISREG(st.st_mode) && st.st_size == 0) throw Error(path, "empty file");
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

// Opens a file for reading with every guard; the path must be a real file (not "-").
std::unique_ptr<OIIO::ImageInput> open_guarded(const std::string& path, const ReadOptions& opt) {
    check_readable(path);
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // PNG/TIFF: give us alpha as stored
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        std::string msg = OIIO::geterror();
        if (msg.empty()) msg = "not an image file OpenImageIO can read";
        throw Error(path, msg);
    }
    if (opt.subimage > 0 && !in->seek_subimage(opt.subimage, 0))
        throw Error(path, fmt::format("has no subimage {}", opt.subimage));
    if (opt.miplevel > 0 && !in->seek_subimage(opt.subimage, opt.miplevel))
        throw Error(path, fmt::format("has no MIP level {}", opt.miplevel));
    const auto& s = in->spec();
    if (s.deep) throw Error(path, "deep images are not supported");
    if (s.width <= 0 || s.height <= 0 || s.nchannels <= 0 || s.depth <= 0)
        throw Error(path, fmt::format("empty image ({}x{}, {} channels)", s.width, s.height, s.nchannels));
    if (s.depth > 1) throw Error(path, "volume images are not supported");
    const DataType st = opt.keep_storage ? storage_for(s.format) : DataType::float32;
    const double need = double(s.width) * s.height * s.nchannels * type_size(st);
    if (need > double(opt.max_memory))
        throw Error(path, fmt::format("{}x{} with {} channels needs {:.0f} MiB, over the memory cap of {} MiB "
                                      "(--max-memory)",
                                      s.width, s.height, s.nchannels, need / 1048576.0, opt.max_memory >> 20));
    return in;
}

}  // namespace

std::size_t default_memory_cap() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || size <= 0) return std::size_t(4) << 30;
    return std::size_t(pages) * std::size_t(size) / 2;
}

std::size_t parse_memory_size(const std::string& text) {
    std::size_t pos = 0;
    double v = 0;
    try {
        v = std::stod(text, &pos);
    } catch (...) {
        throw UsageError("memory size '" + text + "' is not a number (e.g. 512M, 4G)");
    }
    std::string unit = text.substr(pos);
    double mul = 1;
    if (unit == "K" || unit == "k" || unit == "KiB") mul = 1024.0;
    else if (unit == "M" || unit == "m" || unit == "MiB") mul = 1048576.0;
    else if (unit == "G" || unit == "g" || unit == "GiB") mul = 1073741824.0;
    else if (!unit.empty()) throw UsageError("memory size '" + text + "' has an unknown unit (K, M, G)");
    if (!std::isfinite(v) || v <= 0 || v * mul > 1e18)
        throw UsageError("memory size '" + text + "' must be positive and finite");
    return std::size_t(v * mul);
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
    detail::StdinFile stdin_copy(path);
    const std::string& real = stdin_copy.path();
    check_readable(real);
    if (exr_magic(real)) return detail::probe_exr(real, opt);  // OIIO never parses EXR headers
    auto in = open_guarded(real, opt);
    ImageInfo info;
    info.format = in->format_name();
    info.spec = to_spec(in->spec(), info.format, opt);
    info.tiled = in->spec().tile_width > 0;
    while (in->seek_subimage(info.subimages, 0)) ++info.subimages;
    in->seek_subimage(opt.subimage, 0);
    for (int m = 0; in->seek_subimage(opt.subimage, m); ++m)
        info.levels.emplace_back(in->spec().width, in->spec().height);
    in->close();
    return info;
}

Image read_image(const std::string& path, const ReadOptions& opt) {
    detail::StdinFile stdin_copy(path);
    const std::string& real = stdin_copy.path();
    check_readable(real);
    if (exr_magic(real)) return detail::read_exr(real, opt);
    auto in = open_guarded(real, opt);
    const std::string format = in->format_name();
    const OIIO::ImageSpec& s = in->spec();
    ImageSpec spec = to_spec(s, format, opt);
    const DataType st = opt.keep_storage ? storage_for(s.format) : DataType::float32;
    Image img;
    try {
        img = Image(spec, st, Uninitialized{});  // OIIO fills every pixel or fails
    } catch (const std::bad_alloc&) {
        throw Error(path, "out of memory");
    }
    static const OIIO::TypeDesc oiio_type[] = {OIIO::TypeDesc::UINT8, OIIO::TypeDesc::UINT16,
                                               OIIO::TypeDesc::UINT32, OIIO::TypeDesc::HALF,
                                               OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::DOUBLE};
    if (!in->read_image(opt.subimage, opt.miplevel, 0, s.nchannels, oiio_type[int(st)], img.raw())) {
        std::string msg = in->geterror();
        throw Error(path == "-" ? "<stdin>" : path, msg.empty() ? "could not read pixels" : msg);
    }
    in->close();
    return img;
}

void write_image(const std::string& path, const Image& img, const WriteOptions& opt) {
    AtomicOutput out(path, opt.format.empty() ? "exr" : opt.format);
    detail::write_oiio(out.path(), path, img, opt);
    out.commit();
}

}  // namespace parvo
