// parvo_cli/bake_options.h — the command line bake-noise and bake-marble share.
//
//   parvo::cli::BakeFront f;
//   parvo::cli::run("bake-noise", "...", argc, argv,
//       [&](CLI::App& app, parvo::cli::Common& c) { add_bake_options(app, c, f, parvo::cli::BakeTool::noise); },
//       [&](const parvo::cli::Common& c) { return run_bake_front(f, c); });
//
// Typed values (enums, numbers, flags) land in `job` as CLI11 parses them; list-valued options
// stay text until bake_job_options() parses them (parse.h), so their errors quote the option.
// Checks whose messages name options (--region against --origin, --surface mesh without
// --mesh, --surface with a volume, --octaves auto with --no-clamp) are made here: the job and
// the library refuse the same with neutral words.
#pragma once
#include <parvo/bake_job.h>
#include <parvo_cli/cache_options.h>
#include <parvo_cli/cli.h>
#include <parvo_cli/color_options.h>

#include <string>

namespace parvo::cli {

enum class BakeTool { noise, marble };  // marble: the pattern is fixed, 6 octaves, a marble ramp

struct BakeFront {
    BakeTool tool = BakeTool::noise;
    BakeJobOptions job;
    RampInterp interp = RampInterp::catmull_rom;
    std::string resolution = "512", octaves = "4", ramp;
    std::string origin, u_axis, v_axis, size, region, center, axis, axis_point, profile;
    ColorFront color;  // the output's space in an OpenColorIO config
};

void add_bake_options(CLI::App& app, Common& c, BakeFront& f, BakeTool tool);

// The job the parsed options ask for (throws UsageError for bad or conflicting values).
BakeJobOptions bake_job_options(const BakeFront& f, const Common& c);

// What the job writes (a stack's slices, else the output), for --cache.
CacheFiles bake_files(const BakeJobOptions& o);

// The whole run: the job, through --cache, with progress, warnings, report and the -v line.
int run_bake_front(const BakeFront& f, const Common& c);

// The -v line: "N octaves of M (K below Nyquist), T s, R M samples/s".
std::string bake_summary(const JobResult& r);

}  // namespace parvo::cli
