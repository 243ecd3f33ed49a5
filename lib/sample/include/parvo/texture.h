// parvo/texture.h — a texture ready for lookups: every level in float linear RGBA (layer: sample).
//
//   parvo::Texture tex = parvo::Texture::load("bricks.exr");   // mkmip output or a plain image
//   tex.levels(), tex.level(k).texel(x, y), tex.wrap(), tex.mean()
//
// A Texture holds every level once in float linear RGBA, premultiplied (sRGB decoded, alpha
// associated): grey is replicated into RGB and a missing alpha is 1. Lookups return that.
//
// The sat methods read summed-area tables of level 0 that the texture builds on first use and
// keeps (none exists until a sat Sampler asks): sat a float32 mean-offset table (4 bytes per
// texel and channel, error ~1e-7 of the values), sat-tent a fixed-point one, exact64 (8 bytes,
// unit <= 2^-20 of the largest value) up to about 1024² texels, else exact128 (16 bytes). Only
// channels that vary are summed (not a constant alpha, nor grey's copies of R).
// A file without its finest levels (mkmip --finest F) records F and level 0's size; lookups
// measure λ against that size and count levels in the full chain (ChainPlace), so such a file
// gives the full file's lookups bit for bit wherever they read only the levels it holds.
// Pitfalls: wrap modes come from the file's "wrapmodes" (as OIIO writes them) unless
// TextureOptions::wrap overrides them. NaN texels are replaced by 0 at load (nonfinite_texels()
// counts them) and values are clamped to ±1e38 so that differences of texels cannot overflow.
#pragma once
#include <parvo/io.h>
#include <parvo/pyramid.h>

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace parvo {

class Sat;
class Sampler;
namespace detail { struct SatCache; struct SatTable; }

// One level: width × height texels of 4 floats.
struct TexLevel {
    int width = 0, height = 0;
    std::vector<float> texels;
    const float* texel(int x, int y) const { return texels.data() + (std::size_t(y) * width + x) * 4; }
};

// Where the stored levels sit in the full MIP chain: level(0) is level `first` of a chain whose
// level 0 is width × height (0 × 0: level(0)'s own size, first 0).
struct ChainPlace {
    int first = 0, width = 0, height = 0;
};

struct TextureOptions {
    std::optional<Wrap> wrap;  // default: the file's wrapmodes, else clamp
    bool rip = false;          // plain image: also build RIP levels (for Method::ripmap)
    PyramidOptions pyramid;    // plain image: how the levels are built
    ReadOptions read;
    // Stored values to float linear, applied to every image read (each level of a pyramid file,
    // or a plain image before its pyramid is built): an OpenColorIO space into scene_linear.
    std::function<Image(Image)> to_linear;
};

class Texture {
public:
    Texture() = default;
    // mkmip outputs (tiled MIP EXR/TIFF, RIP EXR, Williams layout) or maketx's; a plain image
    // gets its pyramid built in memory with opt.pyramid.
    static Texture load(const std::string& path, const TextureOptions& opt = {});
    // Finest first, each half the last.
    Texture(const std::vector<Image>& mip_levels, Wrap wrap, const ChainPlace& place = {});
    explicit Texture(const Pyramid& p);
    explicit Texture(const RipMap& r);  // also fills the MIP chain from its diagonal

    int width() const { return mip_.empty() ? 0 : mip_[0].width; }
    int height() const { return mip_.empty() ? 0 : mip_[0].height; }
    int channels() const { return channels_; }  // of the source (1..4 are used)
    int levels() const { return int(mip_.size()); }  // stored; level(k) is chain level first_level() + k
    int first_level() const { return place_.first; }
    int full_width() const { return place_.width; }  // level 0 of the full chain: what λ is measured against
    int full_height() const { return place_.height; }
    const TexLevel& level(int k) const { return mip_[std::size_t(k)]; }
    bool has_rip() const { return rip_nx_ > 0; }
    int rip_nx() const { return rip_nx_; }
    int rip_ny() const { return rip_ny_; }
    const TexLevel& rip(int lx, int ly) const { return rip_[std::size_t(ly) * rip_nx_ + lx]; }
    const Wrap& wrap() const { return wrap_; }
    const std::array<float, 4>& mean() const { return mean_; }
    std::size_t nonfinite_texels() const { return nonfinite_; }

    // The base texture as a continuous function: bilinear on level 0, in double (references).
    void reference(double u, double v, double out[4]) const;

    // The summed-area table of order 1 (Method::sat) or 2 (sat_tent) is built on first use by a
    // Sampler (thread-safe) and shared by copies of this texture: its build time and size once built.
    double sat_seconds(int order) const;  // 0 until built
    std::size_t sat_bytes(int order) const;
    // Those lookups read `table` instead (mksat --texture: SatOptions::texture_values of this
    // texture's level 0, same size, channels and colour space; order >= the method's). Throws
    // Error naming `name` when it does not match.
    void use_sat(const Sat& table, const std::string& name);
    bool sat_from_file() const;

private:
    void finish();
    std::vector<TexLevel> mip_, rip_;
    int rip_nx_ = 0, rip_ny_ = 0, channels_ = 0;
    Wrap wrap_;
    ChainPlace place_;
    std::array<float, 4> mean_{};
    std::size_t nonfinite_ = 0;
    ColorSpace colorspace_ = ColorSpace::raw;  // of the source's level 0, and its channels
    std::vector<std::string> names_;
    int alpha_ = -1;
    std::shared_ptr<detail::SatCache> sat_;
    friend struct TextureBuilder;
    friend class Sampler;
    const detail::SatTable& sat_table(int order) const;
};

}  // namespace parvo
