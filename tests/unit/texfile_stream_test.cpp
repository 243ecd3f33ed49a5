#include <parvo/pyramid_stream.h>
#include <parvo/texfile.h>

#include "craft.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <random>

using namespace parvo;

namespace {

Image source(int w, int h, int nc, DataType t, unsigned seed) {
    Image img = test::uniform_noise(w, h, nc, seed);
    for (int y = 0; y < h; ++y)  // blocks under the noise, so the tiles compress
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) img.set(x, y, c, (x / 7 + y / 5) % 3 * 0.3f + 0.1f * img.get(x, y, c));
    if (nc == 4) img.spec().alpha_channel = 3;
    img.spec().metadata["oiio:AverageColor"] = "0.5,0.5,0.5";
    img.spec().metadata["Software"] = "parvo test";
    Image out = t == DataType::float32 ? img : img.converted(t);
    out.spec().original_type = t;
    return out;
}

// The file write_pyramid writes for build_mip's levels, and the one stream_mip_file writes.
void same_file(const Image& src, const PyramidOptions& po, const TextureWriteOptions& o, const std::string& name,
               const std::string& ext = "tx") {
    const auto dir = test::temp_dir("texfile_stream_" + name);
    const std::string a = (dir / (name + "_memory." + ext)).string(), b = (dir / (name + "_stream." + ext)).string();
    write_pyramid(a, build_mip(src, po), o);
    REQUIRE(mip_file_stream_blocker(b, src.spec(), po, o).empty());
    stream_mip_file(
        b, src.spec(), src.storage(),
        [&](int y0, Image& band) {
            std::memcpy(band.raw(), src.row<unsigned char>(y0), band.bytes());
        },
        po, po.wrap, o);
    const std::string x = test::slurp(a), y = test::slurp(b);
    CHECK(x.size() > 500);
    CHECK(x.size() == y.size());
    CHECK(x == y);
}

}  // namespace

TEST_CASE("stream_mip_file writes write_pyramid's bytes", "[texfile][stream]") {
    PyramidOptions po;
    TextureWriteOptions o;
    po.storage = DataType::uint8;
    same_file(source(300, 200, 3, DataType::uint8, 1), po, o, "box");
    Image srgb = source(129, 77, 4, DataType::uint8, 2);
    srgb.spec().colorspace = ColorSpace::srgb;
    po.filter = Filter::lanczos3;
    po.wrap = {WrapMode::periodic, WrapMode::periodic};
    o.tile = 32, o.tile_h = 16;
    same_file(srgb, po, o, "lanczos_periodic");
    po.storage = DataType::float32;  // a half source in a float TIFF: level 0 widened tile by tile
    po.keep_level0 = true;
    po.wrap = {WrapMode::mirror, WrapMode::black};
    po.rounding = Rounding::up;
    o.compression = "none";
    same_file(source(70, 90, 1, DataType::half, 3), po, o, "half");
    po = {};
    po.storage = DataType::uint16;  // -d uint16 from float
    o = {};
    o.type = DataType::uint16;
    same_file(source(65, 33, 2, DataType::float32, 4), po, o, "uint16");
}

TEST_CASE("stream_mip_file writes write_pyramid's OpenEXR bytes", "[texfile][stream]") {
    PyramidOptions po;
    TextureWriteOptions o;
    po.storage = DataType::half;
    same_file(source(300, 200, 4, DataType::half, 6), po, o, "exr_box", "exr");
    po.filter = Filter::lanczos3;
    po.wrap = {WrapMode::periodic, WrapMode::mirror};
    po.rounding = Rounding::up;
    o.tile = 32, o.tile_h = 16;
    o.compression = "zips";
    same_file(source(129, 77, 3, DataType::half, 7), po, o, "exr_lanczos", "exr");
    po = {};
    po.storage = DataType::uint8;  // 8-bit levels stored as half
    o = {};
    o.compression = "none";
    same_file(source(70, 90, 1, DataType::uint8, 8), po, o, "exr_uint8", "exr");
    po.storage = DataType::float32;
    o.type = DataType::float32;
    o.compression = "zip";
    same_file(source(65, 33, 2, DataType::float32, 9), po, o, "exr_float", "exr");
}

TEST_CASE("stream_mip_file refuses what it does not stream", "[texfile][stream]") {
    const Image src = source(16, 16, 3, DataType::uint8, 5);
    PyramidOptions po;
    TextureWriteOptions o;
    CHECK(mip_file_stream_blocker("a.png", src.spec(), po, o) == "an output other than a .tx/.tif/.exr file");
    o.compression = "piz";
    CHECK(mip_file_stream_blocker("a.exr", src.spec(), po, o) == "OpenEXR compression other than zip, zips or none");
    po.coarsest = 2;
    o.compression = "";
    CHECK(mip_file_stream_blocker("a.exr", src.spec(), po, o) == "an OpenEXR MIP file stopping before 1x1");
    po.coarsest = -1;
    o.compression = "lzw";
    CHECK(mip_file_stream_blocker("a.tx", src.spec(), po, o) == "LZW compression");
    o.compression = "";
    po.highlight_compress = true;
    CHECK(mip_file_stream_blocker("a.tx", src.spec(), po, o) == "highlight compression");
    CHECK(mip_file_stream_bytes(src.spec(), DataType::uint8, PyramidOptions{}, o) > 0);
}

TEST_CASE("stream_mip_file takes late metadata: the file of the stamped spec", "[texfile][stream]") {
    const auto dir = test::temp_dir("texfile_stream_late");
    PyramidOptions po;
    po.storage = DataType::uint16;
    for (const bool srgb : {false, true}) {  // sRGB: an Exif directory, directory 0 rewritten at the end
        Image src = source(150, 97, 3, DataType::uint16, 5);
        if (srgb) src.spec().colorspace = ColorSpace::srgb;
        ImageSpec early = src.spec();
        early.metadata["oiio:AverageColor"] = "";  // the keys, values to come
        src.spec().metadata["oiio:AverageColor"] = "0.123456,0.5,0.987654321";  // longer: the description grows
        src.spec().metadata["oiio:SHA-1"] = "0123456789ABCDEF0123456789ABCDEF01234567";
        const std::string a = (dir / "memory.tx").string(), b = (dir / "stream.tx").string();
        write_pyramid(a, build_mip(src, po), {});
        stream_mip_file(
            b, early, src.storage(),
            [&](int y0, Image& band) { std::memcpy(band.raw(), src.row<unsigned char>(y0), band.bytes()); }, po,
            po.wrap, {}, 0, [&](ImageSpec& s) { s.metadata = src.spec().metadata; });
        CHECK(test::slurp(a) == test::slurp(b));
        const Pyramid back = read_pyramid(b);
        CHECK(back.levels[0].spec().metadata.at("oiio:AverageColor") == "0.123456,0.5,0.987654321");
        CHECK(test::same_pixels(back.levels[0], src));
    }
}
