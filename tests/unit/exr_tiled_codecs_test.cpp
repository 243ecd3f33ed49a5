// Tiled MIP OpenEXR in every codec beyond ZIP (write_tiled_exr) against OIIO's writer for the same
// levels: read back through OIIO and through parvo's reader, tile by tile. DWAA is written with
// DWAB's tile coder and labelled DWAA (io_exr_write.cpp): the same quantized pixels, except where
// a coded tile would not be smaller than its raw texels and is stored raw (then it is the source).
#include <parvo/pyramid.h>
#include <parvo/texfile.h>
#include <parvo/tiled.h>

#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

namespace {

using namespace parvo;

// Smooth colour with film grain and a ramped alpha: DCT and B44 have something to lose.
Image grainy(int w, int h) {
    Image img(w, h, 4, DataType::half);
    std::mt19937 rng(7);
    std::normal_distribution<float> grain(0.f, 0.02f);
    std::vector<float> row(std::size_t(w) * 4);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 4; ++c)
                row[std::size_t(x) * 4 + c] = c == 3 ? 0.25f + 0.75f * float(x) / float(w)
                                                     : 0.5f + 0.4f * std::sin(0.05f * float(x + 3 * c) + 0.03f * float(y)) + grain(rng);
        img.set_row(y, row.data());
    }
    img.spec().original_type = DataType::half;
    return img;
}

// OIIO's tiled MIP writer (OpenEXR's C++ library behind it) for the same levels.
void write_oiio(const std::string& path, const Pyramid& p, const std::string& comp) {
    auto out = OIIO::ImageOutput::create(path);
    REQUIRE(out);
    for (std::size_t k = 0; k < p.levels.size(); ++k) {
        const Image& lv = p.levels[k];
        OIIO::ImageSpec spec(lv.width(), lv.height(), 4, OIIO::TypeDesc::HALF);
        spec.tile_width = spec.tile_height = 64;
        spec.attribute("compression", comp);
        spec.attribute("textureformat", "Plain Texture");  // OIIO writes MIP levels only for a texture
        const bool opened = out->open(path, spec, k ? OIIO::ImageOutput::AppendMIPLevel : OIIO::ImageOutput::Create);
        INFO(out->geterror());
        REQUIRE(opened);
        std::vector<float> px(std::size_t(lv.width()) * lv.height() * 4);
        for (int y = 0; y < lv.height(); ++y) lv.get_row(y, px.data() + std::size_t(y) * lv.width() * 4);
        REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    }
    REQUIRE(out->close());
}

std::vector<float> oiio_level(const std::string& path, int k, int& w, int& h) {
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    REQUIRE(in->seek_subimage(0, k));
    w = in->spec().width, h = in->spec().height;
    std::vector<float> px(std::size_t(w) * h * 4);
    REQUIRE(in->read_image(0, k, 0, 4, OIIO::TypeDesc::FLOAT, px.data()));
    return px;
}

// Tile (tx, ty) of a level: equal in a and b.
bool same_tile(const std::vector<float>& a, const std::vector<float>& b, int w, int h, int tx, int ty) {
    for (int y = ty * 64; y < std::min(h, ty * 64 + 64); ++y)
        for (int x = tx * 64; x < std::min(w, tx * 64 + 64); ++x)
            for (int c = 0; c < 4; ++c) {
                const std::size_t i = (std::size_t(y) * w + x) * 4 + c;
                if (a[i] != b[i]) return false;
            }
    return true;
}

}  // namespace

TEST_CASE("tiled EXR codecs: OIIO's pixels for the same levels, through both readers", "[io][exr_tiled_codecs]") {
    const auto dir = test::temp_dir("exr_tiled_codecs");
    Pyramid p = build_mip(grainy(300, 200));
    for (auto& lv : p.levels) lv = lv.converted(DataType::half);  // the source texels as half
    std::vector<const Image*> levels;
    for (const auto& lv : p.levels) levels.push_back(&lv);
    const int n = int(levels.size());
    for (const std::string comp : {"piz", "pxr24", "b44", "b44a", "rle", "dwaa", "dwab", "dwaa:200"}) {
        CAPTURE(comp);
        const std::string ours = (dir / "ours.exr").string(), theirs = (dir / "oiio.exr").string();
        TiledOptions o;
        o.compression = comp;
        o.type = DataType::half;
        write_tiled_exr(ours, ours, levels, n, n, false, Rounding::down, {}, o);
        write_oiio(theirs, p, comp);
        auto in = OIIO::ImageInput::open(ours);
        REQUIRE(in);
        CHECK(in->spec().get_string_attribute("compression") == comp.substr(0, comp.find(':')));
        const Pyramid back = read_pyramid(ours);  // parvo's reader (OIIO's plugin for DWA)
        REQUIRE(int(back.levels.size()) == n);
        int lossy = 0, raw = 0;
        for (int k = 0; k < n; ++k) {
            CAPTURE(k);
            int w = 0, h = 0;
            const auto a = oiio_level(ours, k, w, h), b = oiio_level(theirs, k, w, h);
            std::vector<float> src(a.size()), mine(a.size());
            for (int y = 0; y < h; ++y) {
                p.levels[k].get_row(y, src.data() + std::size_t(y) * w * 4);
                back.levels[k].get_row(y, mine.data() + std::size_t(y) * w * 4);
            }
            CHECK(mine == a);
            for (int ty = 0; ty * 64 < h; ++ty)
                for (int tx = 0; tx * 64 < w; ++tx) {
                    const bool same = same_tile(a, b, w, h, tx, ty), exact = same_tile(a, src, w, h, tx, ty);
                    // Only DWAA's stored-raw tiles may differ from OIIO's, and then they are the source.
                    CHECK((same || (comp.rfind("dwaa", 0) == 0 && exact)));
                    lossy += !exact;
                    raw += !same;
                }
        }
        const bool lossless = comp == "piz" || comp == "rle" || comp == "pxr24";  // pxr24 keeps half exactly
        CHECK((lossy == 0) == lossless);
        CHECK(raw <= 2);  // at most the few small levels
    }
}
