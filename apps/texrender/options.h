// texrender's options (options.cpp): what main() hands to run_texrender.
#pragma once
#include <parvo/texrender.h>
#include <parvo_cli/cli.h>
#include <parvo_cli/color_options.h>

#include <string>
#include <vector>

namespace texrender {

struct Text {  // options parsed after CLI11: lists, vectors, sizes
    std::string size = "512x384", eye, look, up, ambient, wrap, compare;
    std::vector<std::string> lights;
    parvo::Pattern solid = parvo::Pattern::marble;
};

struct Front {
    parvo::TexrenderOptions o = [] {
        parvo::TexrenderOptions t;
        t.solid = parvo::Solid{};
        t.solid->octaves = 6;  // reset after parsing unless --solid
        return t;
    }();
    Text text;
    bool write_bricks = false;
    parvo::cli::DisplayFront display;
    parvo::cli::ColorFront color;  // the colour maps' space; its --ocio-config is the display's too
};

// Every option; after parsing, the texts are parsed into `o` and combinations checked.
void add_options(CLI::App& app, parvo::cli::Common& c, Front& f);

}  // namespace texrender
