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

CLI::Option* add_color(CLI::App& app, ColorFront& f, const std::string& what) {
    auto* cs = app.add_option("--colorspace", f.space,
                              what + ": auto (the file's), linear, srgb, raw (data, never converted), or a colour "
                                     "space or role of the OpenColorIO config (default: auto)");
    cs->type_name("NAME");
    auto* cc = app.add_option("--colorconvert", f.convert,
                              "Convert from the config's colour space FROM to TO (maketx's spelling); the output "
                              "records TO");
    cc->expected(2)->type_name("FROM TO");
    app.add_option("--ocio-config", f.config, "The OpenColorIO config naming the colour spaces (default: $OCIO)")
        ->type_name("FILE");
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
        if (!f.config.empty() && !ColorConfig::available()) ColorConfig::open(f.config);  // says why it cannot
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

}  // namespace parvo::cli
