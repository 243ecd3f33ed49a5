#include <parvo_cli/color_options.h>

#include <parvo/enums.h>
#include <parvo/error.h>

#include <algorithm>
#include <cstdlib>

namespace parvo::cli {

namespace {
const std::vector<std::string> builtin_words = {"auto", "linear", "srgb", "raw"};
bool builtin(const std::string& s) { return std::find(builtin_words.begin(), builtin_words.end(), s) != builtin_words.end(); }
}  // namespace

CLI::Option* add_color(CLI::App& app, ColorFront& f, const std::string& what, bool words, bool convert) {
    const std::string help = words ? what + ": auto (the file's), linear, srgb, raw (data, never converted), or a "
                                            "colour space or role of the OpenColorIO config (default: auto)"
                                   : what + ": a colour space or role of the OpenColorIO config";
    auto* cs = app.add_option("--colorspace", f.space, help);
    cs->type_name("NAME");
    app.add_option("--ocio-config", f.config, "The OpenColorIO config naming the colour spaces (default: $OCIO)")
        ->type_name("FILE");
    if (!convert) return cs;
    auto* cc = app.add_option("--colorconvert", f.convert,
                              "Convert from the config's colour space FROM to TO (maketx's spelling); the output "
                              "records TO");
    cc->expected(2)->type_name("FROM TO");
    cc->excludes(cs);
    return cs;
}

std::optional<ColorSpace> builtin_colorspace(const ColorFront& f) {
    if (!f.convert.empty() || f.space == "auto" || !builtin(f.space)) return std::nullopt;
    return parse_enum<ColorSpace>(f.space);
}

ColorConversion color_conversion(const ColorFront& f) {
    const bool named = !f.convert.empty() || !builtin(f.space);
    if (!named) {
        if (!f.config.empty()) ColorConfig::open(f.config);  // a bad config (or none in this build) says so
        return {};
    }
    if (f.config.empty() && !std::getenv("OCIO") && ColorConfig::available())
        throw UsageError("'" + (f.convert.empty() ? f.space : f.convert[0]) +
                         "' is not one of auto, linear, srgb, raw, and no OpenColorIO config names it (--ocio-config "
                         "FILE or $OCIO)");
    ColorConversion c;
    c.config = ColorConfig::open(f.config);
    c.from = c.config->resolve(f.convert.empty() ? f.space : f.convert[0]);
    c.to = f.convert.empty() ? c.from : c.config->resolve(f.convert[1]);
    if (c.config->is_data(c.from) != c.config->is_data(c.to))
        throw UsageError("'" + c.from + "' to '" + c.to + "': a data space and a colour space do not convert");
    c.config->scene_linear();  // a config without the role fails here, before any work
    return c;
}

void add_display(CLI::App& app, DisplayFront& f, bool config) {
    app.add_option("--display", f.display,
                   "Show display formats (PNG, JPEG) through this display of the OpenColorIO config, the render "
                   "taken as its scene_linear (default with --view: the config's default display)")
        ->type_name("NAME");
    app.add_option("--view", f.view, "With a display: its view (default: the display's default view)")->type_name("NAME");
    if (!config) return;
    app.add_option("--ocio-config", f.config, "The OpenColorIO config naming displays and views (default: $OCIO)")
        ->type_name("FILE");
}

ColorDisplay color_display(const DisplayFront& f) {
    if (f.display.empty() && f.view.empty()) {
        if (!f.config.empty()) ColorConfig::open(f.config);  // a bad config (or none in this build) says so
        return {};
    }
    if (f.config.empty() && !std::getenv("OCIO") && ColorConfig::available())
        throw UsageError("a display and view need an OpenColorIO config (--ocio-config FILE or $OCIO)");
    ColorDisplay d;
    d.config = ColorConfig::open(f.config);
    d.display = d.config->resolve_display(f.display);
    d.view = d.config->resolve_view(d.display, f.view);
    d.config->to_display(d.display, d.view, nullptr, 0, 3);  // a view the config cannot build fails here
    return d;
}

}  // namespace parvo::cli
