// parvo/ocio.h — colour spaces named by an OpenColorIO config; conversions of float rows and
// images into the config's scene_linear role and back (layer: ocio).
//
//   auto cfg = parvo::ColorConfig::open("studio.ocio");     // "" opens $OCIO
//   parvo::ColorConversion cc{cfg, cfg->resolve("srgb_tx"), cfg->resolve("ACEScg")};
//   parvo::Image lin = parvo::to_working(cc, std::move(img));  // float, scene_linear, colorspace linear
//   ... filter: kernels see float linear rows, as for any linear image ...
//   parvo::from_working(cc, level, parvo::DataType::half);    // scene_linear -> cc.to, stored as half
//
// Names: resolve() accepts a colour space's name, any of its aliases, or a role ("scene_linear",
// "data"), case-insensitively as OCIO does, and returns the space's own name. An unknown name is
// a UsageError naming the config and listing the closest names.
//
// Conversions run OCIO's optimized CPU processor (one per pair of spaces, cached in the config,
// safe to share between threads) on rows of float pixels, in parallel over rows. Only the first
// three channels are colour; alpha and further channels pass through unchanged (OCIO never
// premultiplies: convert un-premultiplied values). A one- or two-channel image is grey: its first
// channel converts as R = G = B and keeps R.
//
// Data spaces (isdata, the `data` role) are never converted: to_working and from_working leave
// their values alone (colorspace raw), and convert() between a data space and a colour space is
// refused (UsageError).
//
// Errors: a missing or unreadable config, or one OCIO rejects, is an Error naming the file; no
// config at all (empty path, $OCIO unset) is a UsageError. Built without OpenColorIO (CMake
// PARVO_OCIO=OFF), available() is false and open() is a UsageError saying so.
#pragma once
#include <parvo/image.h>

#include <memory>
#include <string>
#include <vector>

namespace parvo {

class ColorConfig {
public:
    static bool available();  // built with OpenColorIO
    // The config in `path`, or in $OCIO when `path` is empty.
    static std::shared_ptr<const ColorConfig> open(const std::string& path);

    const std::string& path() const { return path_; }
    std::string resolve(const std::string& name) const;  // a space's name from a name, alias or role
    bool is_data(const std::string& space) const;
    std::string scene_linear() const;  // the space of the scene_linear role
    bool is_linear(const std::string& space) const;  // encoding scene-linear, or scene_linear's space
    std::vector<std::string> spaces() const;

    // In place: `rows` contiguous rows of n pixels of `channels` interleaved floats, from -> to
    // (names as resolve() gives). OCIO allocates a row buffer per call: pass blocks of rows.
    void convert(const std::string& from, const std::string& to, float* pixels, long n, int channels,
                 long rows = 1) const;
    // Out of place between storage types (uint8, uint16, half, float32; integers as [0, 1]), 3 or 4
    // channels (the fourth passes through, converted in type only): one pass where a float copy
    // and a conversion would take two; for 8- and 16-bit inputs OCIO turns the leading per-channel
    // curve into a table.
    static bool converts(DataType t, int channels);
    void convert(const std::string& from, const std::string& to, const void* in, DataType in_type, void* out,
                 DataType out_type, long n, int channels, long rows = 1) const;

    // Displays and their views: "" picks the config's default; an unknown name is a UsageError
    // listing the known ones. to_display: scene_linear pixels to what `view` of `display` shows.
    std::string resolve_display(const std::string& display) const;
    std::string resolve_view(const std::string& display, const std::string& view) const;
    void to_display(const std::string& display, const std::string& view, float* pixels, long n, int channels) const;

    struct Impl;
    ColorConfig(std::string path, std::shared_ptr<Impl> impl) : path_(std::move(path)), impl_(std::move(impl)) {}

private:
    std::string path_;
    std::shared_ptr<Impl> impl_;
};

// What a job applies: the input's space and the output's (the config's names); none without a config.
struct ColorConversion {
    std::shared_ptr<const ColorConfig> config;
    std::string from, to;
    explicit operator bool() const { return config != nullptr; }
    bool data() const;  // either end is a data space: values pass through untouched
};

// What a display format shows: a config's display and view of scene_linear; none: parvo's sRGB.
struct ColorDisplay {
    std::shared_ptr<const ColorConfig> config;
    std::string display, view;
    explicit operator bool() const { return config != nullptr; }
};

// `img` (any storage, values as stored, never sRGB-decoded by parvo) in the config's scene_linear
// role as float32 with colorspace linear; for a data space, `img` itself with colorspace raw.
Image to_working(const ColorConversion& c, Image img);
// In place of a float scene_linear level: converted to c.to and stored as `storage` (integers
// clamp to [0, 1]); colorspace linear for a scene-linear target, raw otherwise; the name goes in
// metadata "parvo:colorspace" (texfile writes it as OpenEXR's "oiio:ColorSpace").
void from_working(const ColorConversion& c, Image& level, DataType storage);
// The inverse of from_working for measuring: a stored level (say, another tool's) back in
// scene_linear float, colorspace linear.
Image stored_to_working(const ColorConversion& c, const Image& level);

// Converts every row of a float32 image in place (parallel), from -> to.
void convert_image(const ColorConfig& cfg, const std::string& from, const std::string& to, Image& img);
// A linear (scene_linear) image as `view` of `display` shows it, 8-bit (colorspace raw, named
// "display/view" in metadata "parvo:colorspace").
Image display_image(const ColorConfig& cfg, const std::string& display, const std::string& view, const Image& linear);

}  // namespace parvo
