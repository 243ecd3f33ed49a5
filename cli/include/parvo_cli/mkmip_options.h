// parvo_cli/mkmip_options.h — mkmip's command line, shared with parvo-maketx.
//
//   parvo::cli::MkmipFront f;
//   parvo::cli::run("mkmip", "...", argc, argv,
//       [&](CLI::App& app, parvo::cli::Common& c) { add_mkmip_options(app, c, f); },
//       [&](const parvo::cli::Common& c) { return run_mkmip_front(f, c); });
//
// Typed values land in `o` as CLI11 parses them; list-valued options stay text until
// mkmip_job_options() parses them (parse.h), so their errors quote the option. parvo-maketx
// fills the same struct from maketx's spelling and runs it the same way.
#pragma once
#include <parvo/mkmip.h>
#include <parvo_cli/batch_options.h>
#include <parvo_cli/cli.h>
#include <parvo_cli/color_options.h>

#include <optional>
#include <string>
#include <vector>

namespace parvo::cli {

struct MkmipFront {
    Files files;  // INPUT... -o TEMPLATE, -u (batch_options.h)
    std::string wrap, type, compare, region, full_size, detect, channel_names, tile;
    std::vector<std::string> attributes;  // NAME=VALUE; wrap: "" is clamp (or the lat-long's)
    std::optional<float> coverage;
    ColorFront color;
    MakeTextureOptions o;
    std::optional<Layout> layout;
    bool udim_seams = false;
    bool runstats = false;  // parvo-maketx --runstats: the time summary on stderr
};

void add_mkmip_options(CLI::App& app, Common& c, MkmipFront& f);

// The job the parsed options ask for (throws UsageError for bad or conflicting values).
MakeTextureOptions mkmip_job_options(MkmipFront& f, const Common& c);

// mkmip_job_options, then run_mkmip for one file (the warnings and report, cli::finish, the -v
// line) or the batch runner for many (cli::run_files).
int run_mkmip_front(MkmipFront& f, const Common& c);

}  // namespace parvo::cli
