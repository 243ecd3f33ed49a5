// A UDIM set's pyramids as the cut-up pyramid of the one image of all tiles (parvo/udim.h).
#include <parvo/udim.h>

#include <parvo/error.h>

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <map>

namespace parvo {

namespace {

bool power_of_two(int n) { return n > 0 && (n & (n - 1)) == 0; }

int log2i(int n) {
    int k = 0;
    while ((1 << (k + 1)) <= n) ++k;
    return k;
}

unsigned char* at(Image& img, int x, int y) {
    return static_cast<unsigned char*>(img.raw()) + std::size_t(y) * img.row_bytes() +
           std::size_t(x) * img.channels() * type_size(img.storage());
}

struct Grid {
    int u0 = 0, v0 = 0, cols = 0, rows = 0, w = 0, h = 0;
    int x(int u) const { return (u - u0) * w; }
    int y(int v) const { return (v0 + rows - 1 - v) * h; }  // larger v higher up
};

Grid grid_of(const std::vector<UdimTile>& tiles) {
    if (tiles.empty()) throw Error("a UDIM set needs at least one tile");
    const Image& first = *tiles[0].image;
    Grid g;
    g.w = first.width(), g.h = first.height();
    int u1 = tiles[0].u, v1 = tiles[0].v;
    g.u0 = u1, g.v0 = v1;
    for (const UdimTile& t : tiles) {
        const Image& im = *t.image;
        if (im.width() != g.w || im.height() != g.h || im.channels() != first.channels() ||
            im.storage() != first.storage())
            throw Error(t.name, fmt::format("a {}x{} tile of {} channels ({}) in a set of {}x{} tiles of {} ({})",
                                            im.width(), im.height(), im.channels(), to_string(im.storage()), g.w, g.h,
                                            first.channels(), to_string(first.storage())));
        if (!power_of_two(im.width()) || !power_of_two(im.height()))
            throw Error(t.name, fmt::format("{}x{}: filtering across tile borders needs power-of-two tiles", im.width(),
                                            im.height()));
        g.u0 = std::min(g.u0, t.u), g.v0 = std::min(g.v0, t.v), u1 = std::max(u1, t.u), v1 = std::max(v1, t.v);
    }
    g.cols = u1 - g.u0 + 1, g.rows = v1 - g.v0 + 1;
    return g;
}

// Holes: each row of a missing cell repeats the nearest texel of its grid row (left first on a
// tie); cells of rows without any tile then repeat the nearest filled row of their column.
void fill_holes(Image& m, const Grid& g, std::vector<char> have) {
    const std::size_t px = std::size_t(m.channels()) * type_size(m.storage());
    auto cell = [&](int c, int r) -> char& { return have[std::size_t(r) * g.cols + c]; };
    for (int r = 0; r < g.rows; ++r)
        for (int c = 0; c < g.cols; ++c) {
            if (cell(c, r) != 1) continue;
            for (int dir : {-1, 1})  // fill the run of holes on each side of this tile
                for (int k = c + dir; k >= 0 && k < g.cols && cell(k, r) != 1; k += dir) {
                    int left = k - 1, right = k + 1;
                    while (left >= 0 && cell(left, r) != 1) --left;
                    while (right < g.cols && cell(right, r) != 1) ++right;
                    const bool from_left = left >= 0 && (right >= g.cols || k - left <= right - k);
                    if ((from_left ? left : right) != c) continue;
                    for (int y = r * g.h; y < (r + 1) * g.h; ++y) {
                        const unsigned char* src = at(m, from_left ? (c + 1) * g.w - 1 : c * g.w, y);
                        for (int x = k * g.w; x < (k + 1) * g.w; ++x) std::memcpy(at(m, x, y), src, px);
                    }
                    cell(k, r) = 2;
                }
        }
    for (int r = 0; r < g.rows; ++r) {
        if (cell(0, r) != 0) continue;  // rows with a tile are full now
        int up = r - 1, down = r + 1;
        while (up >= 0 && cell(0, up) == 0) --up;
        while (down < g.rows && cell(0, down) == 0) ++down;
        const bool from_up = up >= 0 && (down >= g.rows || r - up <= down - r);
        const int src_y = from_up ? (up + 1) * g.h - 1 : down * g.h;
        for (int y = r * g.h; y < (r + 1) * g.h; ++y) std::memcpy(at(m, 0, y), at(m, 0, src_y), m.row_bytes());
    }
}

}  // namespace

Image crop(const Image& img, int x, int y, int w, int h) {
    ImageSpec s = img.spec();
    s.width = w, s.height = h;
    s.data_window = s.display_window = Window{0, 0, w, h};
    Image out(s, img.storage(), Uninitialized{});
    const std::size_t px = std::size_t(img.channels()) * type_size(img.storage());
    for (int r = 0; r < h; ++r)
        std::memcpy(at(out, 0, r), static_cast<const unsigned char*>(img.raw()) + std::size_t(y + r) * img.row_bytes() + x * px,
                    std::size_t(w) * px);
    return out;
}

Image udim_mosaic(const std::vector<UdimTile>& tiles) {
    const Grid g = grid_of(tiles);
    ImageSpec s = tiles[0].image->spec();
    s.width = g.cols * g.w, s.height = g.rows * g.h;
    s.data_window = s.display_window = Window{0, 0, s.width, s.height};
    Image m(s, tiles[0].image->storage());
    std::vector<char> have(std::size_t(g.cols) * g.rows, 0);
    for (const UdimTile& t : tiles) {
        have[std::size_t(g.y(t.v) / g.h) * g.cols + (t.u - g.u0)] = 1;
        for (int r = 0; r < g.h; ++r)
            std::memcpy(at(m, g.x(t.u), g.y(t.v) + r), static_cast<const unsigned char*>(t.image->raw()) + r * t.image->row_bytes(),
                        t.image->row_bytes());
    }
    fill_holes(m, g, std::move(have));
    return m;
}

std::vector<Pyramid> build_udim_mips(const std::vector<UdimTile>& tiles, const PyramidOptions& o) {
    const Grid g = grid_of(tiles);
    PyramidOptions po = o;
    po.progress = nullptr;
    const int last = std::min(log2i(g.w), log2i(g.h));  // deeper, the mosaic's levels no longer split into tiles
    po.coarsest = o.coarsest < 0 ? last : std::min(o.coarsest, last);
    if (po.finest > po.coarsest) throw UsageError(fmt::format("level {} is past the tiles' last level {}", po.finest, last));
    const Pyramid whole = build_mip(udim_mosaic(tiles), po);
    std::vector<Pyramid> out;
    for (const UdimTile& t : tiles) {
        Pyramid p;
        p.first_level = whole.first_level, p.filter = whole.filter, p.rounding = whole.rounding, p.wrap = whole.wrap;
        p.full_width = g.w, p.full_height = g.h;
        p.seconds = whole.seconds;
        for (const Image& lv : whole.levels) {
            const int w = lv.width() / g.cols, h = lv.height() / g.rows;
            p.levels.push_back(crop(lv, (t.u - g.u0) * w, (g.y(t.v) / g.h) * h, w, h));
        }
        p.levels[0].spec().metadata = t.image->spec().metadata;  // the tile's own attributes
        out.push_back(std::move(p));
    }
    return out;
}

}  // namespace parvo
