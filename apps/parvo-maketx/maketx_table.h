// parvo-maketx's table of maketx 2.4 options: what each maps to in mkmip, or why it is refused.
#pragma once
#include <parvo_cli/mkmip_options.h>

#include <map>
#include <string>
#include <vector>

namespace parvo::maketx {

// What the maketx command line said, as maketx resolves it after parsing (--swrap after --wrap,
// --oiio over --tile, and so on).
struct Said {
    std::string wrap = "black", swrap, twrap, filter = "box", type, format, sharpen;
    int tile_w = 0, tile_h = 0;
    bool oiio = false, prman = false, nomipmap = false, hicomp = false;
    std::vector<std::string> refused;  // "OPTION is not supported: why"
};

// Registers every maketx option on `app`: mapped ones fill `f` and `said`, refused ones are
// listed in said.refused (resolve() makes them one usage error naming each and why).
void add_maketx_options(CLI::App& app, cli::MkmipFront& f, Said& said);

// The rest of the mapping, once everything is parsed (throws UsageError for what maketx would
// do and mkmip cannot).
void resolve(const Said& said, cli::MkmipFront& f);

}  // namespace parvo::maketx
