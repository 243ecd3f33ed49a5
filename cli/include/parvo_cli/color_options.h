// parvo_cli/color_options.h — --colorspace, --colorconvert and --ocio-config: one spelling and
// one meaning in every tool that takes colour.
//
//   parvo::cli::ColorFront color;
//   parvo::cli::add_color(app, color, "Input colour space");            // in setup
//   if (auto cs = parvo::cli::builtin_colorspace(color)) o.read.colorspace = cs;   // in the body
//   o.color = parvo::cli::color_conversion(color);                      // opens the config, checks names
//
// The four built-in words (auto, linear, srgb, raw) mean what they always did and need no
// config. Any other --colorspace NAME, and both names of --colorconvert FROM TO, are a space,
// alias or role of the OpenColorIO config (--ocio-config FILE, else $OCIO). color_conversion()
// resolves them before any work, so an unknown name or a missing config is a usage error.
#pragma once
#include <parvo/image.h>
#include <parvo/ocio.h>

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace parvo::cli {

struct ColorFront {
    std::string space = "auto";        // --colorspace
    std::vector<std::string> convert;  // --colorconvert FROM TO
    std::string config;                // --ocio-config FILE
};

// Adds the options; `what` begins --colorspace's help, which lists the built-in words when
// `words` is true; --colorconvert only when `convert` is. Returns --colorspace.
CLI::Option* add_color(CLI::App& app, ColorFront& f, const std::string& what, bool words = true, bool convert = true);
// The built-in word's colour space (none for auto, a config's name or --colorconvert).
std::optional<ColorSpace> builtin_colorspace(const ColorFront& f);
// The config's conversion (empty for the built-in words): --colorspace NAME is NAME to NAME.
ColorConversion color_conversion(const ColorFront& f);

// --display NAME, --view NAME and --ocio-config FILE: how display formats show a render.
struct DisplayFront {
    std::string display, view, config;
};
// `config`: also add --ocio-config (false when add_color already has; share ColorFront::config).
void add_display(CLI::App& app, DisplayFront& f, bool config = true);
// The config's display and view (empty when neither option is given); checked before any work.
ColorDisplay color_display(const DisplayFront& f);

}  // namespace parvo::cli
