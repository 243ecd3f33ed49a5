// The OpenImageIO half of the io module, loaded on first use (not a public header).
//
// OIIO 2.4 links some 260 shared libraries (GDAL, DCMTK, OpenCV, FFmpeg, ...); loading and
// relocating them costs ~0.45 s per process, longer than building a 4096² pyramid. Everything
// that needs OIIO or OpenVDB lives in libparvo_oiio.so (lib/oiio/), which libparvo dlopens the
// first time a file that is not OpenEXR is read or written. EXR-only runs never load it.
//
// The plugin links its own copy of the few core objects it uses (Image, io_common); it calls
// nothing that would load the plugin again. Both sides come from one build (abi check).
#pragma once
#include <parvo/io.h>
#include <parvo/tiled.h>
#include <parvo/volume.h>

#include <map>
#include <string>

namespace parvo::detail {

struct OiioPlugin {
    int abi = 0;
    // The OIIO format a (lower-case) file extension stands for, "" if none.
    std::string (*format_for_extension)(const std::string& ext) = nullptr;
    // Files identify() accepted (`format` is OIIO's name); messages name `shown`.
    ImageInfo (*probe)(const std::string& path, const std::string& shown, const std::string& format,
                       const ReadOptions& opt) = nullptr;
    Image (*read)(const std::string& path, const std::string& shown, const std::string& format,
                  const ReadOptions& opt) = nullptr;
    // One image into `file` (a temporary path), unguarded: write_oiio adds the full-disk checks.
    void (*write)(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt) = nullptr;
    // Tiled MIP levels as OIIO writes them (TIFF reduced-resolution subfiles); `attrs` are the
    // string attributes of every level (textureformat, wrapmodes, ...), `avg` the average colour.
    void (*write_mip)(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                      bool first_is_level0, Rounding rounding, const Attributes& attrs, const std::string& avg,
                      const TiledOptions& o) = nullptr;
    void (*write_vdb)(const std::string& file, const std::string& shown, const Volume& v,
                      const std::string& grid_name) = nullptr;
    Volume (*read_vdb)(const std::string& path) = nullptr;
};

inline constexpr int oiio_plugin_abi = 2;

// The loaded plugin, for `need` on `file` (as shown in messages): "reading this jpeg file",
// "writing .jpg". Throws Error naming where it looked when it cannot be loaded, and in a build
// without OpenImageIO (-DPARVO_OIIO=OFF) "FILE: NEED needs OpenImageIO, which this build ...".
const OiioPlugin& oiio(const std::string& file, const std::string& need);

}  // namespace parvo::detail

extern "C" const parvo::detail::OiioPlugin* parvo_oiio_plugin();
