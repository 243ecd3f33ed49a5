// Volume storage, z slices and image stacks.
#include <parvo/color.h>
#include <parvo/volume.h>

#include <fmt/format.h>

#include <cstdio>

namespace parvo {

Volume::Volume(int x, int y, int z, int c) : nx(x), ny(y), nz(z), channels(c) {
    if (x < 1 || y < 1 || z < 1 || c < 1) throw Error(fmt::format("volume {}x{}x{}x{} is empty", x, y, z, c));
    data.assign(std::size_t(x) * y * z * c, 0.0f);
}

Image Volume::slice(int z, DataType type) const {
    Image img(nx, ny, channels, type);
    ImageSpec& spec = img.spec();
    spec.alpha_channel = -1;
    spec.channel_names = channels == 1 ? std::vector<std::string>{"Y"} : default_channel_names(channels);
    // Integer slices of colour volumes hold display values, as 2D bakes do.
    const bool encode = colorspace == ColorSpace::linear && is_integer(type);
    spec.colorspace = encode ? ColorSpace::srgb : colorspace;
    spec.metadata["parvo:slice"] = std::to_string(z);
    std::vector<float> row(std::size_t(nx) * channels);
    for (int y = 0; y < ny; ++y) {
        const float* src = at(0, y, z);
        for (std::size_t i = 0; i < row.size(); ++i) row[i] = encode ? linear_to_srgb(src[i]) : src[i];
        img.set_row(y, row.data());
    }
    return img;
}

std::string slice_path(const std::string& pattern, int z) {
    // Exactly one %d, optionally with flags/width (e.g. %03d); %% is a literal percent.
    int fields = 0;
    for (std::size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '%') continue;
        if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
            ++i;
            continue;
        }
        std::size_t j = i + 1;
        while (j < pattern.size() && (pattern[j] == '0' || (pattern[j] >= '1' && pattern[j] <= '9'))) ++j;
        if (j >= pattern.size() || pattern[j] != 'd' || j - i > 4)
            throw UsageError("slice pattern '" + pattern + "' may only hold %d fields (like slice_%03d.png)");
        ++fields;
        i = j;
    }
    if (fields != 1) throw UsageError("slice pattern '" + pattern + "' needs exactly one %d (like slice_%03d.png)");
    char buf[4096];
    const int n = std::snprintf(buf, sizeof buf, pattern.c_str(), z);
    if (n < 0 || n >= int(sizeof buf)) throw UsageError("slice pattern '" + pattern + "' is too long");
    return buf;
}

std::vector<std::string> write_slices(const std::string& pattern, const Volume& v, DataType type,
                                      const WriteOptions& opt) {
    std::vector<std::string> files;
    for (int z = 0; z < v.nz; ++z) {
        files.push_back(slice_path(pattern, z));
        write_image(files.back(), v.slice(z, type), opt);
    }
    return files;
}

}  // namespace parvo
