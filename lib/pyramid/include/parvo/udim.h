// parvo/udim.h — a UDIM set's MIP pyramids, filtered across tile borders. (layer: pyramid)
//
//   std::vector<parvo::UdimTile> set = {{0, 0, &t1001}, {1, 0, &t1002}, {0, 1, &t1011}};
//   std::vector<parvo::Pyramid> p = parvo::build_udim_mips(set, o);   // p[i]: tile i's levels
//
// Tile (u, v) covers uv [u, u+1] × [v, v+1]: tile 1002 (u 1) sits right of 1001, 1011 (v 1)
// above it, so 1011's last row borders 1001's first row (images are stored top row first).
// Each tile's levels are filtered with its neighbours' texels beyond its edges instead of the
// wrap mode: the levels are those of the one image made of all tiles (udim_mosaic), cut back
// into tiles, so a minified set shows no seam the whole image would not have. The wrap mode
// applies at the set's outer edges only; a missing tile inside the set's bounding box is
// filled by repeating the texels beside it (the nearest tile along its row, else its column),
// as clamp would. Levels stop at each tile's 1×1 (or o.coarsest).
// Pitfalls: every tile must have the same size, a power of two on each axis, and the same
// channels and storage (an Error names the first that differs); the mosaic holds the whole
// set at once (about the set's bytes, plus its levels).
#pragma once
#include <parvo/pyramid.h>

#include <string>
#include <vector>

namespace parvo {

struct UdimTile {
    int u = 0, v = 0;  // 0-based: UDIM 1001 + u + 10 v
    const Image* image = nullptr;
    std::string name;  // for errors (the tile's file)
};

// The one image of all tiles (the bounding box of their (u, v), holes filled as above).
Image udim_mosaic(const std::vector<UdimTile>& tiles);

std::vector<Pyramid> build_udim_mips(const std::vector<UdimTile>& tiles, const PyramidOptions& o);

// The w×h window at (x, y) of `img` (same storage, spec and metadata).
Image crop(const Image& img, int x, int y, int w, int h);

}  // namespace parvo
