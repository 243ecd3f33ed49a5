// parvo/batch_tools.h — mkmip, mknormal and mksat as batch tools (parvo/batch.h). (layer: jobs)
//
//   parvo::BatchTool t = parvo::mkmip_batch(options, "--filter=lanczos3");
//   parvo::BatchResult r = parvo::run_batch(parvo::plan_files(inputs, "out/", "tx"), t, {});
//
// Each file runs the tool's job with the same options, without per-file progress, and records
// its build key in the output. A UDIM set's tiles are built with the same level count (mkmip:
// the chain of the set's smallest tile, unless the coarsest level is given).
// Predicted peaks come from the input's header (no pixels are read), fitted to GNU time's
// maximum resident set (scripts/job-peaks; docs/pipelines.md "On a cluster"): per file, 2 MiB
// of buffers plus, per pixel, mkmip: the level chain (4/3 of level 0 in the levels' type, 4×
// for RIP, less when it stops at a coarsest level; float where levels are built in float),
// 1.5 bytes per channel of resampler rows (half that for level 0 alone),
// and the input in its type when it is converted rather than becoming level 0; --bumpslopes:
// six float channels, the float heights and a gradient; --normal-map four float channels;
// measuring adds the other construction and a double reference. mknormal: the input, the
// float heights and the output in half. mksat: the input, the table (4 bytes per entry and
// channel for 8-bit, float or texture values at order 1, else 8, times the order) and the
// texture values (4 floats). The process's own size is not included (job_memory.h adds it).
#pragma once
#include <parvo/batch.h>
#include <parvo/mkmip.h>
#include <parvo/mknormal.h>
#include <parvo/mksat.h>

#include <string>
#include <vector>

namespace parvo {

// The jobs' predicted peak bytes of one file (Error if its header cannot be read).
std::size_t predict_mkmip(const std::string& input, const std::string& output, const MakeTextureOptions& o);
std::size_t predict_mknormal(const std::string& input, const MakeNormalOptions& o);
std::size_t predict_mksat(const std::string& input, const MakeSatOptions& o);
// The same from a header already read (or the shape a job will give a file).
std::size_t predict_mkmip(const ImageSpec& input, const std::string& output, const MakeTextureOptions& o);
std::size_t predict_mknormal(const ImageSpec& input, const MakeNormalOptions& o);
std::size_t predict_mksat(const ImageSpec& input, const MakeSatOptions& o);

// `options`: the canonical option text for the build key.
// With `udim_seams`, each UDIM set is one run of run_mkmip_udim (Usage error without a set).
BatchTool mkmip_batch(const MakeTextureOptions& o, const std::string& options, const std::vector<FileJob>& jobs,
                      bool udim_seams = false);

// mkmip of a UDIM set's tiles (in tile order, FileJob::udim set) filtered across their borders
// (udim.h), each written with keys[i]. With `measure`, each report gets `udim_seams`: per level
// the largest jump across a tile border with seams handled and without (each tile alone), and
// their largest difference from the jump at the same place in the one image of all tiles.
std::vector<JobResult> run_mkmip_udim(const std::vector<FileJob>& tiles, const MakeTextureOptions& o,
                                      const std::vector<std::string>& keys);
BatchTool mknormal_batch(const MakeNormalOptions& o, const std::string& options);
BatchTool mksat_batch(const MakeSatOptions& o, const std::string& options);

}  // namespace parvo
