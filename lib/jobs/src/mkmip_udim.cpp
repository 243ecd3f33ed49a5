// mkmip on a UDIM set with its tiles filtered across their borders (parvo/batch_tools.h).
#include <parvo/batch_tools.h>

#include <parvo/build_key.h>
#include <parvo/udim.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace parvo {

namespace {

// A tile's (u, v) from its number.
std::pair<int, int> tile_uv(int udim) { return {(udim - 1001) % 10, (udim - 1001) / 10}; }

// The largest channel difference between texel (ax, ay) of `a` and (bx, by) of `b`, signed by
// the channel where it is largest (b minus a).
double jump(const Image& a, int ax, int ay, const Image& b, int bx, int by) {
    double best = 0;
    for (int c = 0; c < a.channels(); ++c) {
        const double d = double(b.get(bx, by, c)) - double(a.get(ax, ay, c));
        if (std::abs(d) > std::abs(best)) best = d;
    }
    return best;
}

struct BorderStats {
    double jump = 0, error = 0;  // largest |jump|; largest |jump - the whole image's jump|
};

// Every border between neighbouring tiles at level k: the jump across it in `tiles` against
// the jump at the same place in `whole` (the one image of all tiles, `cols` × `rows` of them).
BorderStats borders(const std::vector<UdimTile>& set, const std::vector<const Image*>& tiles, const Image& whole,
                    int u0, int v1) {
    BorderStats s;
    const int w = tiles[0]->width(), h = tiles[0]->height();
    auto at = [&](int u, int v) -> const Image* {
        for (std::size_t i = 0; i < set.size(); ++i)
            if (set[i].u == u && set[i].v == v) return tiles[i];
        return nullptr;
    };
    auto add = [&](double got, double want) {
        s.jump = std::max(s.jump, std::abs(got)), s.error = std::max(s.error, std::abs(got - want));
    };
    for (const UdimTile& t : set) {
        const Image* a = at(t.u, t.v);
        const int x = (t.u - u0) * w, y = (v1 - t.v) * h;
        if (const Image* b = at(t.u + 1, t.v))  // right neighbour: a's last column, b's first
            for (int r = 0; r < h; ++r) add(jump(*a, w - 1, r, *b, 0, r), jump(whole, x + w - 1, y + r, whole, x + w, y + r));
        if (const Image* b = at(t.u, t.v + 1))  // the tile above: a's first row, b's last
            for (int c = 0; c < w; ++c) add(jump(*a, c, 0, *b, c, h - 1), jump(whole, x + c, y, whole, x + c, y - 1));
    }
    return s;
}

// Per level: the border jumps with seams handled, without (each tile alone, its wrap mode at
// its edges) and of the one image of all tiles, and how far each is from the latter.
Json seam_report(const std::vector<UdimTile>& set, const std::vector<Pyramid>& with, const PyramidOptions& po) {
    int u0 = set[0].u, v1 = set[0].v;
    for (const UdimTile& t : set) u0 = std::min(u0, t.u), v1 = std::max(v1, t.v);
    PyramidOptions q = po;
    q.coarsest = with[0].first_level + int(with[0].levels.size()) - 1;
    const Pyramid whole = build_mip(udim_mosaic(set), q);
    std::vector<Pyramid> alone;
    for (const UdimTile& t : set) alone.push_back(build_mip(*t.image, q));
    Json levels = Json::array();
    for (std::size_t k = 0; k < with[0].levels.size(); ++k) {
        std::vector<const Image*> a, b;
        for (std::size_t i = 0; i < set.size(); ++i) a.push_back(&with[i].levels[k]), b.push_back(&alone[i].levels[k]);
        const BorderStats sw = borders(set, a, whole.levels[k], u0, v1), sa = borders(set, b, whole.levels[k], u0, v1);
        levels.push_back({{"level", with[0].first_level + int(k)},
                          {"width", a[0]->width()},
                          {"height", a[0]->height()},
                          {"max_jump_with", sw.jump},
                          {"max_jump_without", sa.jump},
                          {"max_error_with", sw.error},
                          {"max_error_without", sa.error}});
    }
    return {{"tiles", set.size()}, {"levels", levels}};
}

}  // namespace

std::vector<JobResult> run_mkmip_udim(const std::vector<FileJob>& tiles, const MakeTextureOptions& o,
                                      const std::vector<std::string>& keys) {
    if (o.normal_map || o.bumpslopes || o.write.layout != Layout::mip || o.full_size)
        throw UsageError("filtering across UDIM tiles makes plain MIP pyramids (no normal maps, bump slopes, RIP or "
                         "partial-chain placement)");
    Stopwatch total, sw;
    std::vector<Image> images;
    std::vector<UdimTile> set;
    for (const FileJob& j : tiles) {
        refuse_overwriting_input({j.input}, j.output);
        images.push_back(read_image(j.input, o.read));
        erase_build_key(images.back().spec());
    }
    for (std::size_t i = 0; i < tiles.size(); ++i) {
        const auto [u, v] = tile_uv(tiles[i].udim);
        set.push_back({u, v, &images[i], tiles[i].input});
    }
    const double read_s = sw.seconds();
    sw.reset();
    PyramidOptions po = o.pyramid;
    po.progress = nullptr;
    if (!po.storage) po.storage = images[0].storage() == DataType::half && file_extension(tiles[0].output) != "exr"
                                      ? DataType::float32 : images[0].storage();
    std::vector<Pyramid> p = build_udim_mips(set, po);
    const double build_s = sw.seconds();
    const Json seams = o.measure ? seam_report(set, p, po) : Json();
    std::vector<JobResult> out(tiles.size());
    for (std::size_t i = 0; i < tiles.size(); ++i) {
        if (o.region)
            for (Image& level : p[i].levels) zero_outside(level, *o.region, po.wrap);
        sw.reset();
        stamp_build_key(p[i].levels[0].spec(), keys[i], tiles[i].output);
        write_pyramid(tiles[i].output, p[i], o.write);
        Json& rep = out[i].report;
        const Image& src = images[i];
        rep["input"] = {{"path", tiles[i].input}, {"width", src.width()}, {"height", src.height()},
                        {"channels", src.channels()}, {"type", to_string(src.spec().original_type)},
                        {"colorspace", to_string(src.spec().colorspace)}};
        rep["settings"] = {{"filter", to_string(po.filter)}, {"rounding", to_string(po.rounding)},
                           {"wrap", to_string(po.wrap)}, {"construction", cascades(po) ? "cascade" : "direct"},
                           {"layout", "mip"}, {"fixnan", to_string(po.fix_nan)}, {"udim_seams", true}};
        Json levels = Json::array();
        for (std::size_t k = 0; k < p[i].levels.size(); ++k)
            levels.push_back({{"level", p[i].first_level + int(k)}, {"width", p[i].levels[k].width()},
                              {"height", p[i].levels[k].height()}, {"seconds", p[i].seconds[k]}});
        rep["levels"] = levels;
        if (o.measure) rep["udim_seams"] = seams;
        rep["output"] = tiles[i].output;
        rep["seconds"] = {{"read", read_s}, {"build", build_s}, {"write", sw.seconds()}, {"total", total.seconds()}};
        rep["peak_mib"] = peak_memory_mib();
    }
    return out;
}

}  // namespace parvo
