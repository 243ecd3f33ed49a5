// parvo/mkmip.h — the whole mkmip job: read, check, build, write, measure. (layer: jobs)
//
//   parvo::MakeTextureOptions o;  o.pyramid.filter = parvo::Filter::lanczos3;
//   parvo::JobResult r = parvo::run_mkmip("in.png", "out.tx", o);   // r.report["levels"], ...
//
// With `measure`, every level is compared against a reference filtered directly from the
// original image in double precision with the same filter (not by cascading), and the other
// construction (direct when cascading, and vice versa) is timed too, so the report says what
// each costs and how far the cascade drifts. `compare_with` names another pyramid file (say,
// maketx's) whose levels are measured against the same reference.
// Errors are measured in linear light, premultiplied, on the values as stored (quantization
// included); RMSE/PSNR use peak 1.
// With `normal_map`, the input is read as raw data and built by build_normal_mip (normal.h):
// renormalized levels with a roughness channel; MIP layouts only, no filtering error report.
// With `bumpslopes`, the input is a height map (read as raw data) turned into maketx's six
// bump-slope channels by height_to_normal (normal.h, `bump` with output = bumpslopes, float),
// whose pyramid is then built and measured like any image's: one command for
// `mknormal --output-kind bumpslopes | mkmip`, without the file between them.
#pragma once
#include <parvo/io.h>
#include <parvo/job.h>
#include <parvo/normal.h>
#include <parvo/pyramid.h>
#include <parvo/texfile.h>

#include <array>
#include <optional>
#include <string>

namespace parvo {

struct MakeTextureOptions {
    ReadOptions read;
    PyramidOptions pyramid;
    TextureWriteOptions write;
    bool measure = false;
    std::string compare_with;  // another pyramid file to measure against the same reference
    bool normal_map = false;   // build_normal_mip with `normal` (its pyramid options come from `pyramid`)
    NormalMipOptions normal;
    bool bumpslopes = false;  // height_to_normal(input, bump) first, output = bumpslopes
    NormalOptions bump;
    // u0, v0, u1, v1: texels of every level not touching this uv rectangle are written as 0
    // (texneeds' region: no lookup reads them, and zero tiles compress to almost nothing).
    // Periodic axes take it modulo 1 (u0 may be negative); others clamp it to [0, 1].
    std::optional<std::array<double, 4>> region;
    // W, H: the input is a level of a W×H texture's chain (texbuild's reduced bakes); the file
    // records which one (Pyramid::first_level, full size), so lookups measure λ against W×H.
    std::optional<std::array<int, 2>> full_size;
    std::string build_key;  // recorded in the output (parvo/build_key.h); "" records none
};

// Zeroes the texels of `img` (one level) outside `region` (see MakeTextureOptions::region).
void zero_outside(Image& img, const std::array<double, 4>& region, const Wrap& wrap);

JobResult run_mkmip(const std::string& input, const std::string& output, const MakeTextureOptions& o);

// Error of `level` (any storage/encoding, decoded to linear premultiplied) against `ref`.
ErrorStats level_error(const Image& level, const std::vector<double>& ref);

}  // namespace parvo
