// parvo/job_memory.h — the predicted peak memory of each job of a texbuild graph, for Ninja
// pools and SLURM's --mem (asset_schedule.h). (layer: jobs)
//
//   parvo::AssetGraph g = ...;                  // plan_assets or plan_library
//   parvo::predict_job_memory(g, 1);            // each job's `peak`, with -j 1
//
// A job's peak is the tool process's own size (kProcessBytes: code, libraries, thread stacks)
// plus what its files hold (batch_tools.h: predict_mkmip, predict_mknormal, predict_mksat),
// from each input's header and the job's options as words: mkmip's --bumpslopes,
// --normal-map, -d/--type, --layout, --coarsest and -o; mknormal's --output-kind; mksat's
// --order and --texture; bake-noise's --resolution, --box-level, --ramp and -o (the baked
// image in its type). An input the graph makes itself has the shape its job gives it (a
// bake's size, channels and type; mknormal's normals in 8 bits for PNG, half for EXR), so a
// chain is predicted before it runs.
// A UDIM set's job builds min(tiles, threads) tiles at once: the sum of its largest tiles
// that many, 4 MiB per thread beyond the first and 1 MiB per further tile. `threads` is each
// job's -j (0: this machine's cores, what the tools use then).
// Measured within ±25% of /usr/bin/time's maximum resident set for the tools' inputs from
// 512² to 4096² (tests/cli/job_memory.sh; scripts/bench cluster lists every job); options
// outside those words (filters, colour conversions) are not modelled. An input
// neither on disk nor made by the graph, or whose header cannot be read, leaves its job's peak 0.
#pragma once
#include <parvo/asset_graph.h>

#include <cstddef>
#include <string>
#include <vector>

namespace parvo {

constexpr std::size_t kProcessBytes = std::size_t(14) << 20;

// Sets every job's peak; returns the inputs whose header could not be read (their jobs' peak is 0).
std::vector<std::string> predict_job_memory(AssetGraph& g, int threads);

}  // namespace parvo
