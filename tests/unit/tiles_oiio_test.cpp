// Unequal tile sizes (mkmip --tile WxH) through every tiled writer, read back by OIIO: in the
// unit files a build without OpenImageIO leaves out (tests/CMakeLists.txt).
#include <catch2/catch.hpp>

#include <parvo/pyramid.h>
#include <parvo/texfile.h>

#include <OpenImageIO/imageio.h>

#include <filesystem>

using namespace parvo;

TEST_CASE("unequal tiles: every tiled writer keeps width and height apart", "[texfile][tiles]") {
    const auto dir = std::filesystem::temp_directory_path() / "parvo_unequal_tiles";
    std::filesystem::create_directories(dir);
    Image img(100, 70, 3, DataType::half);
    for (int y = 0; y < 70; ++y)
        for (int x = 0; x < 100; ++x)
            for (int c = 0; c < 3; ++c) img.set(x, y, c, float((x * 3 + y * 7 + c) % 17) / 16);
    const Pyramid p = build_mip(img);
    for (const char* name : {"t.tx", "t.exr", "z.exr"}) {
        TextureWriteOptions o;
        o.tile = 16, o.tile_h = 48;
        if (std::string(name) == "z.exr") o.compression = "piz";  // OpenEXR's own writer
        const std::string path = (dir / name).string();
        write_pyramid(path, p, o);
        auto in = OIIO::ImageInput::open(path);
        REQUIRE(in);
        CHECK(in->spec().tile_width == 16);
        CHECK(in->spec().tile_height == 48);
        const Pyramid back = read_pyramid(path);
        REQUIRE(back.levels.size() == p.levels.size());
        for (std::size_t k = 0; k < p.levels.size(); ++k)
            for (int y = 0; y < p.levels[k].height(); ++y)
                for (int x = 0; x < p.levels[k].width(); ++x) CHECK(back.levels[k].get(x, y, 1) == p.levels[k].get(x, y, 1));
    }
}
