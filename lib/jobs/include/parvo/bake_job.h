// parvo/bake_job.h — the bake-noise / bake-marble job: check, bake, write, report. (layer: jobs)
//
//   parvo::BakeJobOptions o;  o.solid.pattern = parvo::Pattern::marble;  o.output = "m.png";
//   o.width = 1024;  o.height = 512;                      // depth > 0: a volume (.vdb or %d slices)
//   parvo::JobResult r = parvo::run_bake(o);              // r.report["octaves_used"], ...
//
// An image (depth 0) is carved from `surface`, or from the OBJ `mesh` when it is set (which
// makes the surface a mesh; surface.mesh may also point at a mesh already loaded). A volume
// bakes `box` at width×height×depth voxels into .vdb, or into one image per slice when the
// output names one %d. `box.nx..nz` and `bake.width/height/type` are set from the options.
// Before any work: the output kind must match the resolution, a slice pattern must be valid,
// the baked texels must fit `max_memory` (volumes are float), and a mesh may not be the output.
//
// The report: pattern, noise, seed, resolution, kind (plane, sphere, ..., mesh, vdb, slices),
// clamp, threads (the worker threads tbb allows now), the bake's to_json(BakeReport) fields,
// seconds_total and outputs (the files written). Warnings: skipped (mesh faces without UVs).
// With `box_level` k > 0 (images only: no mesh, a float type, sides divisible by 2^k), the
// output is level k of the bake's box pyramid instead, in float: the width × height grid is
// baked in strips of full-density texels (stored as `type` would store them), each strip's box
// cascade run as mkmip runs it on the whole bake. So the (width/2^k)² file holds bit for bit
// what mkmip's level k (and, built on, every coarser level) of the full bake holds; the cost is
// the full bake's CPU time, not its bytes (texbuild's exact reduced bakes). Report: `box_level`.
// Streaming (parvo/stream.h): a plain image bake (no mesh, box level or colour conversion) into
// scanline OpenEXR (zip, zips, none), TIFF strips (zip, none, lzw) or PNG may go strip by strip (about 1 MiB of float texels, at least
// 16 rows) into a RowWriter: the same file. auto does so when the image would exceed max_memory;
// on always (other bakes and outputs are then a UsageError); the cap then applies to the strip
// and the writer ("streaming needs N MiB"). Report: `streamed`, `working_set_bytes` (the chosen
// path's predicted set); a streamed bake's `error` checks the first strip's texels.
// Pitfalls: `type` unset picks one by extension (half for EXR, float for HDR/PFM/VDB, uint16
// for TIFF, else uint8); `format` only matters when the output is "-".
#pragma once
#include <parvo/bake.h>
#include <parvo/io.h>
#include <parvo/job.h>
#include <parvo/ocio.h>
#include <parvo/streaming.h>

#include <cstddef>
#include <optional>
#include <string>

namespace parvo {

struct BakeJobOptions {
    Solid solid;
    Surface surface;    // images only; a volume bakes `box`
    BakeOptions bake;   // ramp, tileable, progress, reference samples
    Box box;            // volumes only (origin, size)
    int width = 512, height = 512, depth = 0;  // depth 0: an image
    std::string output;                          // image, .vdb, a name with one %d, or "-"
    std::string format = "png";                  // the file format when output is "-"
    std::string compression;                     // "" = the format's default
    std::string mesh;                            // OBJ with UVs ("" = none)
    std::optional<DataType> type;                // unset: by extension (see above)
    std::size_t max_memory = default_memory_cap();
    std::string resolution_text;  // how messages name the resolution ("" = WxH or WxHxD)
    int box_level = 0;            // > 0: write level k of the bake's box pyramid (see above)
    Streaming streaming = Streaming::auto_;  // strips into a RowWriter (see above)
    // An OpenColorIO config's spaces (images only): a ramp's linear colours, taken as color.from,
    // are converted to color.to in float, then stored in the output type and named; a bake
    // without a ramp is data and takes only a data space (named, untouched).
    ColorConversion color;
};

JobResult run_bake(const BakeJobOptions& o);

// The first checks run_bake makes (output kind against the resolution, the slice pattern), for
// a caller that wants them before its own later checks (the tools did them in that order).
void check_bake_output(const BakeJobOptions& o);

}  // namespace parvo
