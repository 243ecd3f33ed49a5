// Images into the config's scene_linear role and back, row by row in parallel.
#include <parvo/error.h>
#include <parvo/ocio.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <fmt/format.h>

namespace parvo {

bool ColorConversion::data() const { return config && (config->is_data(from) || config->is_data(to)); }

namespace {

// OCIO converts colour, never coverage: premultiplied pixels are divided by alpha first and
// multiplied back after (a zero alpha leaves its pixel as it is).
void premultiply(Image& img, bool divide) {
    const int a = img.spec().alpha_channel, nc = img.channels();
    if (a < 0 || !img.spec().alpha_premultiplied) return;
    tbb::parallel_for(0, img.height(), [&](int y) {
        float* p = img.row<float>(y);
        for (int x = 0; x < img.width(); ++x, p += nc) {
            const float al = p[a];
            if (al == 0) continue;
            for (int c = 0; c < std::min(nc, 3); ++c)
                if (c != a) p[c] = divide ? p[c] / al : p[c] * al;
        }
    });
}

void check_channels(const Image& img) {
    const int a = img.spec().alpha_channel;
    if (img.channels() >= 3 && a >= 0 && a < 3)
        throw Error(fmt::format("alpha is channel {}, among the colour channels R, G, B an OpenColorIO conversion reads", a));
}

// One pass from `src` to a new image of `storage` (both of a type ColorConfig::converts), where
// unassociated alpha (or none) lets OCIO see the pixels as they are.
bool one_pass(const Image& src, DataType storage) {
    const auto& s = src.spec();
    return ColorConfig::converts(src.storage(), src.channels()) && ColorConfig::converts(storage, src.channels()) &&
           (s.alpha_channel < 0 || (s.alpha_channel == 3 && !s.alpha_premultiplied));
}

Image convert_into(const ColorConfig& cfg, const std::string& from, const std::string& to, const Image& src,
                   DataType storage) {
    Image out(src.spec(), storage, Uninitialized{});
    cfg.convert(from, to, nullptr, src.storage(), nullptr, storage, 0, src.channels());  // the processor, once
    const auto* in = static_cast<const unsigned char*>(src.raw());
    auto* o = static_cast<unsigned char*>(out.raw());
    tbb::parallel_for(tbb::blocked_range<int>(0, src.height(), 32), [&](const tbb::blocked_range<int>& r) {
        const std::size_t y = std::size_t(r.begin());
        cfg.convert(from, to, in + y * src.row_bytes(), src.storage(), o + y * out.row_bytes(), storage, src.width(),
                    src.channels(), long(r.size()));
    });
    return out;
}

}  // namespace

void convert_image(const ColorConfig& cfg, const std::string& from, const std::string& to, Image& img) {
    if (img.storage() != DataType::float32) throw Error("a colour conversion needs float pixels");
    if (from == to) return;
    cfg.convert(from, to, nullptr, 0, img.channels());  // refusals and the processor, once, before the rows
    tbb::parallel_for(tbb::blocked_range<int>(0, img.height(), 16), [&](const tbb::blocked_range<int>& r) {
        cfg.convert(from, to, img.row<float>(r.begin()), img.width(), img.channels(), long(r.size()));
    });
}

Image display_image(const ColorConfig& cfg, const std::string& display, const std::string& view, const Image& linear) {
    check_channels(linear);
    Image img = linear.storage() == DataType::float32 ? linear : linear.converted(DataType::float32);
    premultiply(img, true);
    cfg.to_display(display, view, nullptr, 0, img.channels());  // the processor, once
    tbb::parallel_for(tbb::blocked_range<int>(0, img.height(), 16), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y < r.end(); ++y) cfg.to_display(display, view, img.row<float>(y), img.width(), img.channels());
    });
    img.spec().alpha_premultiplied = false;
    Image out = img.converted(DataType::uint8);
    out.spec().colorspace = ColorSpace::raw;
    out.spec().metadata["parvo:colorspace"] = display + "/" + view;
    return out;
}

Image to_working(const ColorConversion& c, Image img) {
    if (c.data()) {
        img.spec().colorspace = ColorSpace::raw;
        return img;
    }
    check_channels(img);
    if (one_pass(img, DataType::float32)) {
        img = convert_into(*c.config, c.from, c.config->scene_linear(), img, DataType::float32);
    } else {
        if (img.storage() != DataType::float32) img = img.converted(DataType::float32);
        premultiply(img, true);
        convert_image(*c.config, c.from, c.config->scene_linear(), img);
        premultiply(img, false);
    }
    img.spec().colorspace = ColorSpace::linear;
    return img;
}

void from_working(const ColorConversion& c, Image& level, DataType storage) {
    const std::string working = c.data() ? c.to : c.config->scene_linear();
    if (working != c.to) {
        check_channels(level);
        if (one_pass(level, storage)) {
            level = convert_into(*c.config, working, c.to, level, storage);
        } else {
            if (level.storage() != DataType::float32) level = level.converted(DataType::float32);
            premultiply(level, true);
            convert_image(*c.config, working, c.to, level);
            premultiply(level, false);
        }
        level.spec().colorspace = c.config->is_linear(c.to) ? ColorSpace::linear : ColorSpace::raw;
    }
    if (level.storage() != storage) {  // OCIO's identity narrows in one vector pass
        level = !c.data() && one_pass(level, storage) ? convert_into(*c.config, c.to, c.to, level, storage)
                                                      : level.converted(storage);
    }
    level.spec().metadata["parvo:colorspace"] = c.to;
}

Image stored_to_working(const ColorConversion& c, const Image& level) {
    ColorConversion back{c.config, c.to, c.to};
    Image out = to_working(back, level);
    return out;
}

}  // namespace parvo
