// Reading through OpenImageIO: every format but OpenEXR (io_exr.cpp reads that itself).
#include "oiio_internal.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <climits>
#include <map>
#include <mutex>

namespace parvo::detail {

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
    spec.colorspace = opt.colorspace ? *opt.colorspace
                                     : colorspace_from_name(s.get_string_attribute("oiio:ColorSpace"), storage_for(s.format), format);
    spec.original_type = storage_for(s.format);
    spec.data_window = Window{s.x, s.y, s.width, s.height};
    spec.display_window = Window{s.full_x, s.full_y, s.full_width, s.full_height};
    for (const auto& p : s.extra_attribs)
        if (p.type() == OIIO::TypeString) spec.metadata[p.name().string()] = p.get_string();
    return spec;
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

ImageInfo probe_oiio(const std::string& path, const std::string& shown, const std::string& format,
                     const ReadOptions& opt) {
    configure_oiio();
    auto in = open_oiio(path, shown, format, opt);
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

Image read_oiio(const std::string& path, const std::string& shown, const std::string& format, const ReadOptions& opt) {
    configure_oiio();
    auto in = open_oiio(path, shown, format, opt);
    const OIIO::ImageSpec& s = in->spec();
    ImageSpec spec = to_spec(s, format, opt);
    const DataType st = opt.keep_storage ? storage_for(s.format) : DataType::float32;
    try {
        Image img(spec, st, Uninitialized{});  // OIIO fills every pixel or fails
        const bool ok = in->read_image(opt.subimage, opt.miplevel, 0, s.nchannels, oiio_type(st), img.raw());
        // A reader may succeed yet record a complaint (libjpeg: "Premature end of JPEG file", then
        // grey padding): the pixels are not the file's, so that is an error too.
        const std::string msg = in->geterror();
        if (!ok || !msg.empty())
            throw Error(shown, msg.empty() ? "could not read the pixels" : one_line(msg, path, shown));
        in->close();
        return img;
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw Error(shown, "out of memory while reading the pixels (a lower memory cap refuses earlier)", Remedy::memory_cap);
    } catch (const std::exception& e) {
        throw Error(shown, one_line(e.what(), path, shown));
    }
}

}  // namespace parvo::detail
