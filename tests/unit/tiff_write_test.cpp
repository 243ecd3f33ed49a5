// The direct libtiff writers (io_tiff_write.cpp), MIP and plain, checked through OIIO's reader: the file must
// read back as one OIIO's own TIFF writer made (levels, types, tiles, alpha, maketx metadata).
#include <parvo/io.h>
#include <parvo/texfile.h>

#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>

using namespace parvo;

namespace {

OIIO::TypeDesc oiio_of(DataType t) {
    switch (t) {
        case DataType::uint8: return OIIO::TypeDesc::UINT8;
        case DataType::uint16: return OIIO::TypeDesc::UINT16;
        case DataType::uint32: return OIIO::TypeDesc::UINT32;
        case DataType::float64: return OIIO::TypeDesc::DOUBLE;
        case DataType::half: return OIIO::TypeDesc::HALF;  // asked for: 16-bit IEEE floats
        default: return OIIO::TypeDesc::FLOAT;
    }
}

// Every level as OIIO reads it: size, tiles, type and the very bytes of the level in `type`.
void check_with_oiio(const std::string& path, const Pyramid& p, DataType type, int tile) {
    INFO(path);
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // the stored values, not premultiplied on reading
    auto in = OIIO::ImageInput::open(path, &config);
    REQUIRE(in);
    CHECK(!in->seek_subimage(1, 0));  // one subimage, its MIP levels
    for (std::size_t k = 0; k < p.levels.size(); ++k) {
        INFO("level " << k);
        REQUIRE(in->seek_subimage(0, int(k)));
        const OIIO::ImageSpec& s = in->spec();
        const Image& lv = p.levels[k];
        CHECK(s.width == lv.width());
        CHECK(s.height == lv.height());
        CHECK(s.nchannels == lv.channels());
        CHECK(s.tile_width == tile);
        CHECK(s.tile_height == tile);
        CHECK(s.format == oiio_of(type));
        CHECK(s.channelnames == lv.spec().channel_names);
        CHECK(s.alpha_channel == lv.spec().alpha_channel);
        const bool unassociated = lv.spec().alpha_channel >= 0 && !lv.spec().alpha_premultiplied;
        CHECK(s.get_int_attribute("oiio:UnassociatedAlpha", 0) == int(unassociated));
        CHECK(s.get_string_attribute("textureformat") == "Plain Texture");
        CHECK(s.get_string_attribute("wrapmodes") == to_string(p.wrap));
        CHECK(s.get_string_attribute("planarconfig") == "contig");
        // maketx's "oiio:AverageColor=..." ImageDescription becomes the attribute on reading.
        CHECK(std::count(s.get_string_attribute("oiio:AverageColor").begin(),
                         s.get_string_attribute("oiio:AverageColor").end(), ',') == lv.channels() - 1);
        // OIIO 2.4.7 reads tiled double TIFFs as zeros, its own included (libtiff decodes them right).
        if (type == DataType::float64) continue;
        const Image want = lv.converted(type);
        std::vector<unsigned char> got(want.bytes());
        REQUIRE(in->read_image(0, int(k), 0, s.nchannels, s.format, got.data()));
        CHECK(std::memcmp(got.data(), want.raw(), got.size()) == 0);
    }
    CHECK(!in->seek_subimage(0, int(p.levels.size())));
}

// OIIO's view of every level of `ours` and of `theirs` (OIIO's own TIFF writer, reached through
// the .sm extension) agrees: every attribute but the time stamp, and the pixels.
void check_same_as_oiio(const std::string& ours, const std::string& theirs) {
    auto a = OIIO::ImageInput::open(ours), b = OIIO::ImageInput::open(theirs);
    REQUIRE(a);
    REQUIRE(b);
    int k = 0;
    for (; b->seek_subimage(0, k); ++k) {
        INFO("level " << k);
        REQUIRE(a->seek_subimage(0, k));
        OIIO::ImageSpec sa = a->spec(), sb = b->spec();
        sa.erase_attribute("DateTime");
        sb.erase_attribute("DateTime");
        CHECK(sa.serialize(OIIO::ImageSpec::SerialText, OIIO::ImageSpec::SerialDetailedHuman) ==
              sb.serialize(OIIO::ImageSpec::SerialText, OIIO::ImageSpec::SerialDetailedHuman));
        std::vector<unsigned char> pa(sa.image_bytes()), pb(sb.image_bytes());
        REQUIRE(pa.size() == pb.size());
        REQUIRE(a->read_image(0, k, 0, sa.nchannels, sa.format, pa.data()));
        REQUIRE(b->read_image(0, k, 0, sb.nchannels, sb.format, pb.data()));
        CHECK(pa == pb);
    }
    CHECK(k > 0);
    CHECK(!a->seek_subimage(0, k));
}

struct Case {
    int w, h, c;
    DataType t;
    std::string compression;
    bool unassociated = false;
};

// The case's random source: raw values, alpha (associated unless asked) when it has 4 channels.
Image case_image(const Case& c, unsigned seed) {
    Image img = test::random_image(c.w, c.h, c.c, c.t == DataType::half ? DataType::float32 : c.t, seed);
    img.spec().original_type = c.t;
    img.spec().colorspace = ColorSpace::raw;
    if (c.c == 4) {
        img.spec().alpha_channel = 3;
        img.spec().alpha_premultiplied = !c.unassociated;
    }
    return img;
}

}  // namespace

TEST_CASE("MIP TIFFs read back through OIIO as OIIO writes them", "[tiff]") {
    const auto dir = test::temp_dir("tiff-write");
    const Case cases[] = {{64, 48, 4, DataType::uint8, "", true}, {70, 33, 4, DataType::uint8, "zip", false},
                          {129, 65, 3, DataType::uint16, "zip"},  {40, 40, 3, DataType::uint16, "lzw"},
                          {37, 20, 3, DataType::float32, ""},     {90, 17, 2, DataType::float32, "zip"},
                          {1, 1, 3, DataType::float32, "zip"},    {5, 3, 1, DataType::uint8, "none"},
                          {1, 37, 4, DataType::uint16, "deflate", true}, {33, 9, 3, DataType::uint32, "zip"},
                          {20, 20, 3, DataType::half, "zip"}};
    int n = 0;
    for (const Case& c : cases) {
        INFO(c.w << "x" << c.h << "x" << c.c << " " << to_string(c.t) << " '" << c.compression << "'");
        Image img = case_image(c, 7 + n);
        const Pyramid p = build_mip(img, {});
        TextureWriteOptions o;
        o.compression = c.compression;
        o.tile = n % 2 ? 16 : 64;
        const std::string path = (dir / ("t" + std::to_string(n++) + ".tx")).string();
        write_pyramid(path, p, o);
        check_with_oiio(path, p, c.t == DataType::half ? DataType::float32 : c.t, o.tile);  // half widens unless asked
        write_pyramid(path + ".sm", p, o);
        check_same_as_oiio(path, path + ".sm");
        const Pyramid back = read_pyramid(path);
        REQUIRE(back.levels.size() == p.levels.size());
        CHECK(to_string(back.wrap) == to_string(p.wrap));
        for (std::size_t k = 0; k < p.levels.size(); ++k) {
            const Image want = p.levels[k].converted(back.levels[k].storage());
            CHECK(std::memcmp(want.raw(), back.levels[k].raw(), want.bytes()) == 0);
        }
    }
}

TEST_CASE("MIP TIFFs in separate planes (PRMan's): OIIO's tags and pixels, a tile per channel", "[tiff]") {
    const auto dir = test::temp_dir("tiff-separate");
    const Case cases[] = {{100, 70, 4, DataType::uint8, "zip", true}, {64, 64, 3, DataType::uint16, "zip"},
                          {37, 20, 4, DataType::float32, ""},          {33, 50, 2, DataType::half, "zip"},
                          {40, 40, 3, DataType::uint16, "lzw"},        {9, 5, 4, DataType::uint8, "none"}};
    int n = 0;
    for (const Case& c : cases) {
        INFO(c.w << "x" << c.h << "x" << c.c << " " << to_string(c.t) << " '" << c.compression << "'");
        Image img = case_image(c, 40 + n);
        img.spec().metadata["planarconfig"] = "separate";  // what mkmip --prman sets
        const Pyramid p = build_mip(img, {});
        TextureWriteOptions o;
        o.compression = c.compression;
        o.type = c.t;
        o.tile = n % 2 ? 16 : 32, o.tile_h = n % 3 ? 32 : 16;  // PRMan's tiles are often unequal
        const std::string path = (dir / ("s" + std::to_string(n++) + ".tx")).string();
        write_pyramid(path, p, o);
        auto in = OIIO::ImageInput::open(path);
        REQUIRE(in);
        CHECK(in->spec().get_string_attribute("planarconfig") == "separate");
        write_pyramid(path + ".sm", p, o);  // OIIO's writer, as --prman files were written before
        check_same_as_oiio(path, path + ".sm");
        const Pyramid back = read_pyramid(path);
        REQUIRE(back.levels.size() == p.levels.size());
        for (std::size_t k = 0; k < p.levels.size(); ++k) {
            const Image want = p.levels[k].converted(back.levels[k].storage());
            CHECK(std::memcmp(want.raw(), back.levels[k].raw(), want.bytes()) == 0);
        }
    }
}

TEST_CASE("MIP TIFFs: doubles, partial chains, windows and refusals", "[tiff]") {
    const auto dir = test::temp_dir("tiff-write-more");
    Image img = test::random_image(50, 30, 3, DataType::float32, 3);
    img.spec().colorspace = ColorSpace::srgb;
    img.spec().metadata["Software"] = "parvo test";
    img.spec().metadata["parvo:unknown"] = "dropped, as OIIO drops it";
    img.spec().data_window = {7, 5, 50, 30};
    img.spec().display_window = {0, 0, 64, 40};
    Pyramid p = build_mip(img, {});

    TextureWriteOptions o;
    o.type = DataType::float64;
    o.compression = "zip";
    const std::string dbl = (dir / "double.tif").string();
    write_pyramid(dbl, p, o);
    check_with_oiio(dbl, p, DataType::float64, 64);
    write_pyramid(dbl + ".sm", p, o);
    check_same_as_oiio(dbl, dbl + ".sm");
    auto in = OIIO::ImageInput::open(dbl);
    REQUIRE(in);
    const OIIO::ImageSpec& s = in->spec();
    CHECK(s.x == 7);
    CHECK(s.y == 5);
    CHECK(s.full_width == 64);
    CHECK(s.full_height == 40);
    CHECK(s.get_string_attribute("Software") == "parvo test");
    CHECK(s.get_string_attribute("oiio:ColorSpace") == "sRGB");  // through Exif ColorSpace 1
    CHECK(s.find_attribute("parvo:unknown") == nullptr);
    in.reset();

    Pyramid part = p;  // levels 1..3 (--finest 1 --coarsest 3)
    part.levels.erase(part.levels.begin());
    part.levels.resize(3);
    part.first_level = 1;
    const std::string partial = (dir / "partial.tx").string();
    write_pyramid(partial, part, {});
    check_with_oiio(partial, part, DataType::float32, 64);
    write_pyramid(partial + ".sm", part, {});
    check_same_as_oiio(partial, partial + ".sm");

    TextureWriteOptions bad;
    bad.compression = "jpeg";
    CHECK_THROWS_AS(write_pyramid((dir / "bad.tx").string(), p, bad), UsageError);
    bad.compression = "";
    bad.tile = 24;
    CHECK_THROWS_AS(write_pyramid((dir / "bad.tx").string(), p, bad), UsageError);
    CHECK(!std::filesystem::exists(dir / "bad.tx"));
}

namespace {
// write_image through parvo's strip/tile writer and through OIIO's (PARVO_TIFF_OIIO).
void write_both(const std::string& path, const Image& img, const WriteOptions& wo) {
    write_image(path, img, wo);
    const test::ScopedEnv env("PARVO_TIFF_OIIO", "1");
    write_image(path + ".oiio.tif", img, wo);
}
}  // namespace

TEST_CASE("plain TIFFs are the files OIIO's writer makes: strips, tiles, every type", "[tiff]") {
    const auto dir = test::temp_dir("tiff-plain");
    struct Plain {
        int w, h, c;
        DataType t;
        std::string compression;
        int tile = 0;
        bool unassociated = false;
    };
    const Plain cases[] = {{300, 70, 3, DataType::uint8, ""},      {1, 1, 1, DataType::uint8, "zip"},
                           {1, 97, 4, DataType::uint16, "", 0, true}, {97, 1, 2, DataType::float32, "zip:1"},
                           {65, 33, 3, DataType::uint16, "lzw"},  {40, 64, 5, DataType::uint8, "none"},
                           {33, 40, 4, DataType::half, ""},        {20, 9, 3, DataType::uint32, "zip"},
                           {17, 65, 1, DataType::float64, "zip:9"}, {50, 50, 4, DataType::uint8, "", 32},
                           {70, 20, 3, DataType::float32, "none", 16}, {2000, 3, 3, DataType::uint16, "deflate"}};
    int n = 0;
    for (const Plain& c : cases) {
        INFO(c.w << "x" << c.h << "x" << c.c << " " << to_string(c.t) << " '" << c.compression << "' tile " << c.tile);
        Image img = test::random_image(c.w, c.h, c.c, c.t == DataType::half ? DataType::float32 : c.t, 40 + n);
        if (c.t == DataType::half) img = img.converted(DataType::half);
        img.spec().original_type = c.t;
        img.spec().colorspace = n % 3 ? ColorSpace::raw : ColorSpace::srgb;
        if (c.c == 4 || c.c == 2) {
            img.spec().alpha_channel = c.c - 1;
            img.spec().alpha_premultiplied = !c.unassociated;
        }
        if (n % 4 == 1) {
            img.spec().data_window = {3, 4, c.w, c.h};
            img.spec().display_window = {0, 0, c.w + 5, c.h + 9};
        }
        img.spec().metadata["Software"] = "parvo test";
        img.spec().metadata["compression"] = "lzw";  // the input's: never carried over
        img.spec().metadata["parvo:unknown"] = "dropped by both writers";
        WriteOptions wo;
        wo.compression = c.compression;
        wo.tile_width = wo.tile_height = c.tile;
        const std::string path = (dir / ("p" + std::to_string(n++) + ".tif")).string();
        write_both(path, img, wo);
        check_same_as_oiio(path, path + ".oiio.tif");
        const Image back = read_image(path);
        const Image want = img.converted(back.storage());
        REQUIRE(back.bytes() == want.bytes());
        CHECK(std::memcmp(back.raw(), want.raw(), want.bytes()) == 0);
    }
}

TEST_CASE("plain TIFFs: what only OIIO writes goes to OIIO", "[tiff]") {
    const auto dir = test::temp_dir("tiff-plain-oiio");
    Image img = test::random_image(40, 30, 3, DataType::uint8, 5);
    img.spec().metadata["planarconfig"] = "separate";  // OIIO's writer splits the channels
    const std::string path = (dir / "separate.tif").string();
    write_image(path, img);
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    CHECK(in->spec().get_string_attribute("planarconfig") == "separate");
    const Image back = read_image(path);
    CHECK(std::memcmp(back.raw(), img.raw(), img.bytes()) == 0);
    WriteOptions wo;
    wo.compression = "packbits";
    write_image(path, test::random_image(40, 30, 3, DataType::uint8, 6), wo);
    in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    CHECK(in->spec().get_string_attribute("compression") == "packbits");
}

TEST_CASE("half TIFFs (-d half) keep all 65536 half values, as OIIO reads them and as OIIO's tiff:half files", "[tiff]") {
    const auto dir = test::temp_dir("tiff-half");
    Image img(256, 256, 1, DataType::half);  // every bit pattern once: NaNs, infinities, subnormals, -0
    auto* bits = static_cast<uint16_t*>(img.raw());
    for (uint32_t i = 0; i < 65536; ++i) bits[i] = uint16_t(i * 40503u);  // odd: a permutation, neighbours differ
    img.spec().original_type = DataType::half;
    img.spec().colorspace = ColorSpace::raw;
    int n = 0;
    for (const std::string comp : {"", "zip:6", "none", "lzw"})
        for (int tile : {0, 32}) {
            INFO("'" << comp << "' tile " << tile);
            WriteOptions wo;
            wo.type = DataType::half;  // asked for (-d half); inherited, half widens to float as in OIIO
            wo.compression = comp;
            wo.tile_width = wo.tile_height = tile;
            const std::string path = (dir / ("h" + std::to_string(n++) + ".tif")).string();
            write_both(path, img, wo);
            check_same_as_oiio(path, path + ".oiio.tif");
            auto in = OIIO::ImageInput::open(path);
            REQUIRE(in);
            CHECK(in->spec().format == OIIO::TypeDesc::HALF);
            CHECK(in->spec().get_int_attribute("oiio:BitsPerSample") == 16);
            std::vector<uint16_t> got(65536);
            REQUIRE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::HALF, got.data()));
            CHECK(std::memcmp(got.data(), bits, got.size() * 2) == 0);
            const Image back = read_image(path);
            REQUIRE(back.storage() == DataType::half);
            CHECK(std::memcmp(back.raw(), bits, img.bytes()) == 0);
        }
    // A pyramid of half levels with -d half: half tiles OIIO reads bit for bit, and as OIIO writes them.
    Image src = test::random_image(70, 45, 3, DataType::float32, 9).converted(DataType::half);
    src.spec().original_type = DataType::half;
    src.spec().colorspace = ColorSpace::raw;
    const Pyramid p = build_mip(src, {});
    TextureWriteOptions o;
    o.type = DataType::half;
    o.tile = 32;
    const std::string path = (dir / "m.tx").string();
    write_pyramid(path, p, o);
    check_with_oiio(path, p, DataType::half, o.tile);
    write_pyramid(path + ".sm", p, o);
    check_same_as_oiio(path, path + ".sm");
}
