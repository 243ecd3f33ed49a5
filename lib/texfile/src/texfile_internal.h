// texfile.cpp's pieces that the streamed MIP writer (texfile_stream.cpp) shares.
#pragma once
#include <parvo/texfile.h>
#include <parvo/tiled.h>

namespace parvo::detail {
// The TIFF attributes write_pyramid writes for `p` (only levels[0]'s spec, the wrap, filter,
// rounding and place are read while oiio:AverageColor is in the metadata).
Attributes tiff_mip_attributes(const Pyramid& p);
Attributes exr_mip_attributes(const Pyramid& p);  // the same for OpenEXR
TiledOptions tiled_options(const TextureWriteOptions& o);
}  // namespace parvo::detail
