// The TIFF reader without OIIO (io_tiff_read.cpp) against OIIO's (PARVO_TIFF_OIIO=1): the same
// pixels, spec and metadata for every sample type, channel count, strip and tile layout, codec
// and predictor it takes; files it declines still read (through OIIO), and damaged ones give a
// one-line error or OIIO's own result.
#include <parvo/io.h>
#include <parvo/tiled.h>

#include "craft.h"
#include "io_internal.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>
#include <tiffio.h>

#include <cstdlib>
#include <cstring>
#include <random>

namespace {

using namespace parvo;

// A TIFF written with libtiff: interleaved host-order samples `pixels`, stored as asked.
struct Tiff {
    int w = 17, h = 33, nc = 3, bits = 8;
    uint16_t format = SAMPLEFORMAT_UINT, compression = COMPRESSION_NONE, predictor = PREDICTOR_NONE;
    uint16_t planar = PLANARCONFIG_CONTIG, orientation = ORIENTATION_TOPLEFT;
    int photometric = -1;                // -1: MINISBLACK below 3 channels, else RGB
    int rows = 5, tile = 0;              // rows per strip; tile size (0: strips)
    std::string mode = "w";              // "wb": big-endian, "w8": BigTIFF
    std::vector<uint16_t> extra;         // ExtraSamples; empty: none written
    std::vector<std::pair<ttag_t, std::string>> strings;
    float xpos = 0, ypos = 0, xres = 0;
    uint32_t full_w = 0, full_h = 0;
    std::function<void(TIFF*)> more;     // extra tags, for declined kinds
    std::string pixels;
    int es() const { return (bits + 7) / 8; }
};

std::string random_samples(const Tiff& t, unsigned seed) {
    std::mt19937 rng(seed);
    const std::size_t n = std::size_t(t.w) * t.h * t.nc;
    std::string s(n * t.es(), '\0');
    for (std::size_t i = 0; i < n; ++i) {
        if (t.format == SAMPLEFORMAT_IEEEFP && t.bits == 16) {
            const uint16_t v = uint16_t(rng() % 0x7800 | (rng() & 1) << 15);  // finite halves
            std::memcpy(&s[i * 2], &v, 2);
        } else if (t.format == SAMPLEFORMAT_IEEEFP && t.bits == 32) {
            const float v = std::uniform_real_distribution<float>(-2, 2)(rng);
            std::memcpy(&s[i * 4], &v, 4);
        } else if (t.format == SAMPLEFORMAT_IEEEFP) {
            const double v = std::uniform_real_distribution<double>(-2, 2)(rng);
            std::memcpy(&s[i * 8], &v, 8);
        } else {
            for (int b = 0; b < t.es(); ++b) s[i * t.es() + b] = char(rng() & 0xff);
        }
    }
    return s;
}

// Samples of rows [y0, y0+rows) and columns [x0, x0+cols) of channel c (or all, c < 0), packed,
// zero-padded to `pw` columns.
std::string block(const Tiff& t, int x0, int y0, int cols, int rows, int pw, int c) {
    const int es = t.es(), spp = c < 0 ? t.nc : 1;
    std::string out(std::size_t(pw) * rows * spp * es, '\0');
    for (int y = 0; y < rows && y0 + y < t.h; ++y)
        for (int x = 0; x < cols && x0 + x < t.w; ++x)
            for (int k = 0; k < spp; ++k) {
                const std::size_t from = ((std::size_t(y0 + y) * t.w + x0 + x) * t.nc + (c < 0 ? k : c)) * es;
                std::memcpy(&out[((std::size_t(y) * pw + x) * spp + k) * es], &t.pixels[from], es);
            }
    return out;
}

// One directory into `tif` (TIFFWriteDirectory or TIFFClose finishes it).
void write_dir(TIFF* tif, const Tiff& t) {
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(t.w));
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(t.h));
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, uint16_t(t.nc));
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, uint16_t(t.bits));
    TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, t.format);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, uint16_t(t.photometric >= 0 ? t.photometric : t.nc >= 3 ? 2 : 1));
    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, t.planar);
    TIFFSetField(tif, TIFFTAG_ORIENTATION, t.orientation);
    TIFFSetField(tif, TIFFTAG_COMPRESSION, t.compression);
    if (t.predictor != PREDICTOR_NONE) TIFFSetField(tif, TIFFTAG_PREDICTOR, t.predictor);
    if (!t.extra.empty()) TIFFSetField(tif, TIFFTAG_EXTRASAMPLES, uint16_t(t.extra.size()), t.extra.data());
    for (const auto& [tag, v] : t.strings) TIFFSetField(tif, tag, v.c_str());
    if (t.xpos || t.ypos) TIFFSetField(tif, TIFFTAG_XPOSITION, t.xpos), TIFFSetField(tif, TIFFTAG_YPOSITION, t.ypos);
    if (t.xres) TIFFSetField(tif, TIFFTAG_XRESOLUTION, t.xres), TIFFSetField(tif, TIFFTAG_YRESOLUTION, t.xres);
    if (t.full_w)
        TIFFSetField(tif, TIFFTAG_PIXAR_IMAGEFULLWIDTH, t.full_w), TIFFSetField(tif, TIFFTAG_PIXAR_IMAGEFULLLENGTH, t.full_h);
    if (t.more) t.more(tif);
    const bool sep = t.planar == PLANARCONFIG_SEPARATE;
    const int planes = sep ? t.nc : 1;
    if (t.tile) {
        TIFFSetField(tif, TIFFTAG_TILEWIDTH, uint32_t(t.tile));
        TIFFSetField(tif, TIFFTAG_TILELENGTH, uint32_t(t.tile));
        const int across = (t.w + t.tile - 1) / t.tile, down = (t.h + t.tile - 1) / t.tile;
        for (int c = 0; c < planes; ++c)
            for (int ty = 0; ty < down; ++ty)
                for (int tx = 0; tx < across; ++tx) {
                    std::string b = block(t, tx * t.tile, ty * t.tile, t.tile, t.tile, t.tile, sep ? c : -1);
                    const uint32_t i = uint32_t((c * down + ty) * across + tx);
                    REQUIRE(TIFFWriteEncodedTile(tif, i, b.data(), tmsize_t(b.size())) >= 0);
                }
    } else {
        TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, uint32_t(t.rows));
        const int strips = (t.h + t.rows - 1) / t.rows;
        for (int c = 0; c < planes; ++c)
            for (int s = 0; s < strips; ++s) {
                const int rows = std::min(t.rows, t.h - s * t.rows);
                std::string b = block(t, 0, s * t.rows, t.w, rows, t.w, sep ? c : -1);
                REQUIRE(TIFFWriteEncodedStrip(tif, uint32_t(c * strips + s), b.data(), tmsize_t(b.size())) >= 0);
            }
    }
}

void write_tiff(const std::string& path, const Tiff& t) {
    TIFF* tif = TIFFOpen(path.c_str(), t.mode.c_str());
    REQUIRE(tif);
    write_dir(tif, t);
    TIFFClose(tif);
}

void check_same_spec(const ImageSpec& a, const ImageSpec& b) {
    CHECK(a.width == b.width);
    CHECK(a.height == b.height);
    CHECK(a.channels == b.channels);
    CHECK(a.channel_names == b.channel_names);
    CHECK(a.alpha_channel == b.alpha_channel);
    CHECK(a.alpha_premultiplied == b.alpha_premultiplied);
    CHECK(a.colorspace == b.colorspace);
    CHECK(a.original_type == b.original_type);
    CHECK(a.data_window == b.data_window);
    CHECK(a.display_window == b.display_window);
    CHECK(a.metadata == b.metadata);
}

// Reads `path` both ways: the same spec and bytes, or the same error. OIIO 2.4.7 reads tiled
// 64-bit float TIFFs as zeros (tiff_write_test.cpp), so for those only the specs are compared.
Image require_same_as_oiio(const std::string& path, ReadOptions o = {}, bool oiio_pixels = true) {
    std::string ours_error, oiio_error;
    Image ours, oiio;
    try {
        ours = read_image(path, o);
    } catch (const Error& e) {
        ours_error = e.what();
    }
    try {
        const test::ScopedEnv forced("PARVO_TIFF_OIIO", "1");
        oiio = read_image(path, o);
    } catch (const Error& e) {
        oiio_error = e.what();
    }
    REQUIRE(ours_error == oiio_error);
    if (!oiio_error.empty()) return ours;
    check_same_spec(ours.spec(), oiio.spec());
    REQUIRE(ours.storage() == oiio.storage());
    REQUIRE(ours.bytes() == oiio.bytes());
    if (oiio_pixels) CHECK(std::memcmp(ours.raw(), oiio.raw(), ours.bytes()) == 0);
    return ours;
}

void require_same_probe(const std::string& path, ReadOptions o = {}) {
    const ImageInfo ours = probe_image(path, o);
    ImageInfo oiio;
    {
        const test::ScopedEnv forced("PARVO_TIFF_OIIO", "1");
        oiio = probe_image(path, o);
    }
    check_same_spec(ours.spec, oiio.spec);
    CHECK(ours.format == oiio.format);
    CHECK(ours.subimages == oiio.subimages);
    CHECK(ours.levels == oiio.levels);
    CHECK(ours.tiled == oiio.tiled);
}

// Taken by our reader, with the samples as written, and as OIIO reads it. libtiff 4.5 writes
// big-endian files with the floating-point predictor so that it (and so OIIO) reads other
// samples back: for those, OIIO's pixels are the reference.
void require_taken(const std::string& path, const Tiff& t) {
    const auto fast = detail::read_tiff(path, path, ReadOptions{});
    REQUIRE(fast);
    REQUIRE(detail::probe_tiff(path, path, ReadOptions{}));
    REQUIRE(fast->bytes() == t.pixels.size());
    if (!(t.mode == "wb" && t.predictor == PREDICTOR_FLOATINGPOINT))
        CHECK(std::memcmp(fast->raw(), t.pixels.data(), t.pixels.size()) == 0);
    require_same_as_oiio(path, {}, !(t.tile && t.bits == 64));
    require_same_probe(path);
}

struct Kind { int bits; uint16_t format; };
const Kind kinds[] = {{8, SAMPLEFORMAT_UINT},    {16, SAMPLEFORMAT_UINT},   {32, SAMPLEFORMAT_UINT},
                      {16, SAMPLEFORMAT_IEEEFP}, {32, SAMPLEFORMAT_IEEEFP}, {64, SAMPLEFORMAT_IEEEFP}};

}  // namespace

TEST_CASE("TIFF: every type, channel count, layout, codec and predictor reads as OIIO reads it", "[io][tiff]") {
    const auto dir = test::temp_dir("tiff_read");
    const std::string path = (dir / "a.tif").string();
    unsigned seed = 1;
    for (const Kind k : kinds)
        for (int nc = 1; nc <= 5; ++nc)
            for (int tile : {0, 16})
                for (uint16_t comp : {COMPRESSION_NONE, COMPRESSION_LZW, COMPRESSION_ADOBE_DEFLATE, COMPRESSION_PACKBITS})
                    for (bool predict : {false, true}) {
                        if (predict && (comp == COMPRESSION_NONE || comp == COMPRESSION_PACKBITS)) continue;
                        CAPTURE(k.bits, k.format, nc, tile, comp, predict);
                        Tiff t;
                        t.bits = k.bits, t.format = k.format, t.nc = nc, t.tile = tile, t.compression = comp;
                        if (predict) t.predictor = k.format == SAMPLEFORMAT_IEEEFP ? PREDICTOR_FLOATINGPOINT : PREDICTOR_HORIZONTAL;
                        t.pixels = random_samples(t, seed++);
                        write_tiff(path, t);
                        require_taken(path, t);
                        if (seed % 5 == 0) {  // float storage, as OIIO converts
                            ReadOptions o;
                            o.keep_storage = false;
                            require_same_as_oiio(path, o, !(tile && k.bits == 64));
                        }
                    }
}

TEST_CASE("TIFF: odd sizes, separate planes, byte orders and BigTIFF", "[io][tiff]") {
    const auto dir = test::temp_dir("tiff_read_odd");
    const std::string path = (dir / "o.tif").string();
    unsigned seed = 100;
    for (auto [w, h] : {std::pair{1, 1}, {1, 9}, {9, 1}, {17, 33}, {40, 16}})
        for (int tile : {0, 16, 32})
            for (uint16_t planar : {PLANARCONFIG_CONTIG, PLANARCONFIG_SEPARATE})
                for (const std::string mode : {"w", "wb", "w8"})
                    for (int ki : {0, 1, 4}) {
                        CAPTURE(w, h, tile, planar, mode, ki);
                        Tiff t;
                        t.w = w, t.h = h, t.tile = tile, t.planar = planar, t.mode = mode, t.nc = 3 + (seed & 1);
                        t.bits = kinds[ki].bits, t.format = kinds[ki].format;
                        t.rows = seed % 5 ? int(seed % 7) + 1 : 1000;  // or one strip taller than the image
                        t.compression = seed % 3 ? COMPRESSION_ADOBE_DEFLATE : COMPRESSION_LZW;
                        t.predictor = ki == 4 ? PREDICTOR_FLOATINGPOINT : PREDICTOR_HORIZONTAL;
                        t.pixels = random_samples(t, seed++);
                        write_tiff(path, t);
                        require_taken(path, t);
                    }
}

TEST_CASE("TIFF: alpha, windows and string tags give OIIO's spec and metadata", "[io][tiff]") {
    const auto dir = test::temp_dir("tiff_read_spec");
    const std::string path = (dir / "s.tif").string();
    using E = std::vector<uint16_t>;
    const std::pair<int, E> alphas[] = {{2, {}}, {2, {EXTRASAMPLE_ASSOCALPHA}}, {2, {EXTRASAMPLE_UNASSALPHA}},
                                        {2, {EXTRASAMPLE_UNSPECIFIED}}, {4, {}}, {4, {EXTRASAMPLE_UNASSALPHA}},
                                        {4, {EXTRASAMPLE_UNSPECIFIED}}, {5, {EXTRASAMPLE_ASSOCALPHA, 0}},
                                        {5, {0, EXTRASAMPLE_UNASSALPHA}}, {3, {0, EXTRASAMPLE_ASSOCALPHA}}};
    for (const auto& [nc, extra] : alphas) {
        CAPTURE(nc, extra.size());
        Tiff t;
        t.nc = nc, t.extra = extra;
        if (nc == 3) t.photometric = PHOTOMETRIC_MINISBLACK;
        t.pixels = random_samples(t, unsigned(nc));
        write_tiff(path, t);
        require_taken(path, t);
    }
    const std::vector<std::pair<ttag_t, std::string>> tags = {
        {TIFFTAG_SOFTWARE, "OpenImageIO 2.4.7 : test"}, {TIFFTAG_DATETIME, "2026:12:24 10:00:00"},
        {TIFFTAG_ARTIST, "a"}, {TIFFTAG_COPYRIGHT, "c"}, {TIFFTAG_MAKE, "m"}, {TIFFTAG_MODEL, "n"},
        {TIFFTAG_DOCUMENTNAME, "d"}, {TIFFTAG_PAGENAME, "p"}, {TIFFTAG_HOSTCOMPUTER, "h"},
        {TIFFTAG_PIXAR_WRAPMODES, "periodic,clamp"}};
    for (const std::string desc : {"plain words", "oiio:AverageColor=0.5,0.25,1 ", "x oiio:SHA-1=abc oiio:handed=left",
                                   "oiio:ConstantColor=1,2,3 SHA-1=ff", ""})
        for (bool texture : {false, true}) {
            CAPTURE(desc, texture);
            Tiff t;
            t.tile = texture ? 16 : 0;
            t.strings = tags;
            if (!desc.empty()) t.strings.emplace_back(TIFFTAG_IMAGEDESCRIPTION, desc);
            if (texture) t.strings.emplace_back(TIFFTAG_PIXAR_TEXTUREFORMAT, "Plain Texture");
            t.xpos = 3, t.ypos = 4, t.xres = texture ? 2.f : 0.f, t.full_w = 64, t.full_h = 80;
            t.more = [](TIFF* tif) { TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, uint16_t(RESUNIT_CENTIMETER)); };
            t.pixels = random_samples(t, 3);
            write_tiff(path, t);
            require_taken(path, t);
        }
    SECTION("a colour-space override") {
        Tiff t;
        t.pixels = random_samples(t, 4);
        write_tiff(path, t);
        ReadOptions o;
        o.colorspace = ColorSpace::raw;
        CHECK(require_same_as_oiio(path, o).spec().colorspace == ColorSpace::raw);
        require_same_probe(path, o);
    }
}

TEST_CASE("TIFF: MIP files from write_tiled_tiff read level by level", "[io][tiff]") {
    const auto dir = test::temp_dir("tiff_read_mip");
    const std::string path = (dir / "m.tx").string();
    for (DataType type : {DataType::uint8, DataType::uint16, DataType::half, DataType::float32})
        for (int nc : {1, 3, 4})
            for (const std::string comp : {"zip", "none", "lzw"}) {
                CAPTURE(int(type), nc, comp);
                std::vector<Image> chain;
                for (int s = 37; s >= 1; s /= 2) chain.push_back(test::random_image(s, std::max(1, s * 2 / 3), nc, type, unsigned(s)));
                chain[0].spec().alpha_channel = nc == 4 ? 3 : -1;
                chain[0].spec().alpha_premultiplied = comp != "lzw";
                std::vector<const Image*> levels;
                for (const Image& i : chain) levels.push_back(&i);
                Attributes attrs{{"textureformat", "Plain Texture"}, {"wrapmodes", "black,black"},
                                 {"ImageDescription", "oiio:AverageColor=0.5,0.5,0.5"},
                                 {"Software", "OpenImageIO 2.4.7 : maketx"}, {"oiio:ColorSpace", nc == 3 ? "sRGB" : "linear"}};
                TiledOptions o;
                o.tile = 16, o.compression = comp;
                write_tiled_tiff(path, path, levels, attrs, o, true);
                REQUIRE(detail::read_tiff(path, path, ReadOptions{}));
                require_same_probe(path);
                for (int m = 0; m < int(chain.size()); ++m) {
                    CAPTURE(m);
                    ReadOptions r;
                    r.miplevel = m;
                    require_same_as_oiio(path, r);
                    require_same_probe(path, r);
                }
                ReadOptions past;
                past.miplevel = int(chain.size());
                CHECK_FALSE(detail::read_tiff(path, path, past));  // OIIO's "has no MIP level"
                require_same_as_oiio(path, past);
            }
}

TEST_CASE("TIFF: MIP files OIIO writes (as maketx does) read level by level", "[io][tiff]") {
    const auto dir = test::temp_dir("tiff_read_oiio_mip");
    const std::string path = (dir / "o.tx").string();
    using OIIO::TypeDesc;
    for (TypeDesc t : {TypeDesc::UINT8, TypeDesc::UINT16, TypeDesc::FLOAT})
        for (int c : {1, 2, 4}) {
            CAPTURE(t.c_str(), c);
            auto out = OIIO::ImageOutput::create(path);
            REQUIRE(out);
            int levels = 0;  // subimages of a "textureformat" file, which OIIO reads as MIP levels
            for (int s = 45; s >= 1; s /= 2, ++levels) {
                OIIO::ImageSpec spec(s, std::max(1, s / 3), c, t);
                spec.tile_width = spec.tile_height = 16;
                spec.attribute("textureformat", "Plain Texture");
                spec.attribute("compression", "zip");
                spec.attribute("oiio:AverageColor", "0.5,0.5");
                spec.attribute("oiio:ColorSpace", c == 4 ? "sRGB" : "Linear");
                std::vector<unsigned char> px(spec.image_bytes());
                std::mt19937 rng(unsigned(s + c));
                for (auto& b : px) b = (unsigned char)(rng() & 0x3f);
                const bool opened = out->open(path, spec, levels ? OIIO::ImageOutput::AppendSubimage : OIIO::ImageOutput::Create);
                CAPTURE(out->geterror());
                REQUIRE(opened);
                REQUIRE(out->write_image(t, px.data()));
            }
            REQUIRE(out->close());
            require_same_probe(path);
            for (int m = 0; m <= levels; ++m) {  // and one past the last: OIIO's error
                CAPTURE(m);
                ReadOptions r;
                r.miplevel = m;
                CHECK(bool(detail::read_tiff(path, path, r)) == (m < levels));
                require_same_as_oiio(path, r);
            }
        }
}

TEST_CASE("TIFF: files OIIO writes are read on the fast path", "[io][tiff]") {
    const auto dir = test::temp_dir("tiff_read_oiio_written");
    const std::string path = (dir / "w.tif").string();
    using OIIO::TypeDesc;
    for (TypeDesc t : {TypeDesc::UINT8, TypeDesc::UINT16, TypeDesc::UINT32, TypeDesc::HALF, TypeDesc::FLOAT})
        for (int c : {1, 2, 3, 4, 5})
            for (int tile : {0, 16}) {
                CAPTURE(t.c_str(), c, tile);
                // OIIO's writer itself (write_image goes through parvo's writers where they take it).
                OIIO::ImageSpec spec(29, 11, c, t);
                spec.tile_width = spec.tile_height = tile;
                spec.attribute("compression", c % 2 ? "zip" : "lzw");
                spec.attribute("Artist", "someone");
                spec.attribute("oiio:ColorSpace", c == 3 ? "sRGB" : "Linear");
                if (c == 4) spec.attribute("oiio:UnassociatedAlpha", 1);
                if (c == 2) spec.x = 5, spec.y = 7, spec.full_width = 50, spec.full_height = 40;
                std::vector<unsigned char> px(spec.image_bytes());
                std::mt19937 rng(unsigned(c + tile));
                for (auto& b : px) b = (unsigned char)(rng() & 0x3f);  // finite floats and halves
                auto out = OIIO::ImageOutput::create(path);
                REQUIRE(out);
                REQUIRE(out->open(path, spec));
                REQUIRE(out->write_image(t, px.data()));
                REQUIRE(out->close());
                REQUIRE(detail::read_tiff(path, path, ReadOptions{}));
                require_same_as_oiio(path);
                require_same_probe(path);
            }
}

TEST_CASE("TIFF: files parvo's own writer makes are read on the fast path", "[io][tiff]") {
    const auto dir = test::temp_dir("tiff_read_parvo_written");
    const std::string path = (dir / "p.tif").string();
    for (DataType t : {DataType::uint8, DataType::uint16, DataType::uint32, DataType::half, DataType::float32})
        for (int c : {1, 2, 3, 4, 5})
            for (int tile : {0, 16}) {
                CAPTURE(int(t), c, tile);
                Image img = test::random_image(31, 13, c, t, unsigned(c + tile));
                img.spec().colorspace = c == 3 ? ColorSpace::srgb : ColorSpace::linear;
                img.spec().metadata["Artist"] = "someone";
                if (c == 2) img.spec().data_window = Window{4, 6, 31, 13}, img.spec().display_window = Window{0, 0, 60, 30};
                if (c >= 4) img.spec().alpha_channel = 3, img.spec().alpha_premultiplied = c == 5;
                WriteOptions wo;
                wo.tile_width = wo.tile_height = tile;
                wo.compression = c % 3 == 0 ? "none" : c % 3 == 1 ? "zip" : "lzw";
                write_image(path, img, wo);
                REQUIRE(detail::read_tiff(path, path, ReadOptions{}));
                require_same_as_oiio(path);
                require_same_probe(path);
            }
}

TEST_CASE("TIFF: kinds only OIIO reads are declined and still read", "[io][tiff]") {
    const auto dir = test::temp_dir("tiff_read_declined");
    const std::string path = (dir / "d.tif").string();
    static uint16_t map[3 * 256];
    std::vector<std::pair<std::string, std::function<void(Tiff&)>>> cases = {
        {"palette", [](Tiff& t) {
             t.nc = 1, t.photometric = PHOTOMETRIC_PALETTE;
             t.more = [](TIFF* tif) { TIFFSetField(tif, TIFFTAG_COLORMAP, map, map + 256, map + 512); };
         }},
        {"min-is-white", [](Tiff& t) { t.nc = 1, t.photometric = PHOTOMETRIC_MINISWHITE; }},
        {"signed 16-bit", [](Tiff& t) { t.bits = 16, t.format = SAMPLEFORMAT_INT; }},
        {"signed 8-bit", [](Tiff& t) { t.format = SAMPLEFORMAT_INT; }},
        {"CMYK", [](Tiff& t) { t.nc = 4, t.photometric = PHOTOMETRIC_SEPARATED; }},
        {"bottom-up", [](Tiff& t) { t.orientation = ORIENTATION_BOTLEFT; }},
        {"12-bit", [](Tiff& t) { t.nc = 1, t.bits = 12, t.w = 16; }},
        {"an ICC profile", [](Tiff& t) {
             t.more = [](TIFF* tif) { TIFFSetField(tif, TIFFTAG_ICCPROFILE, uint32_t(4), "abcd"); };
         }},
        {"XMP", [](Tiff& t) { t.more = [](TIFF* tif) { TIFFSetField(tif, TIFFTAG_XMLPACKET, uint32_t(3), "<a>"); }; }},
        {"a shadow map", [](Tiff& t) { t.tile = 16, t.strings = {{TIFFTAG_PIXAR_TEXTUREFORMAT, "Shadow"}}; }},
        {"positions from OIIO before 1.8.3", [](Tiff& t) {
             t.xpos = 3, t.xres = 2, t.strings = {{TIFFTAG_SOFTWARE, "OpenImageIO 1.7.2 : old"}};
         }},
    };
    for (auto& [name, make] : cases) {
        CAPTURE(name);
        Tiff t;
        make(t);
        if (t.bits == 12) t.pixels = std::string(std::size_t(t.w) * t.h * 3 / 2, '\x5a');
        else t.pixels = random_samples(t, 9);
        write_tiff(path, t);
        CHECK_FALSE(detail::read_tiff(path, path, ReadOptions{}));
        CHECK_FALSE(detail::probe_tiff(path, path, ReadOptions{}));
        require_same_as_oiio(path);
    }
    SECTION("Exif entries beyond ColorSpace are OIIO's metadata") {
        const Image img = test::random_image(20, 20, 3, DataType::uint8, 3);
        TiledOptions o;
        o.tile = 16;
        write_tiled_tiff(path, path, {&img}, {{"oiio:ColorSpace", "sRGB"}, {"Exif:ImageUniqueID", "abc"}}, o, true);
        CHECK_FALSE(detail::read_tiff(path, path, ReadOptions{}));
        require_same_as_oiio(path);
        write_tiled_tiff(path, path, {&img}, {{"oiio:ColorSpace", "sRGB"}}, o, true);
        REQUIRE(detail::read_tiff(path, path, ReadOptions{}));
        CHECK(require_same_as_oiio(path).spec().colorspace == ColorSpace::srgb);
    }
    SECTION("a second page: read as OIIO reads it; the count is OIIO's to probe") {
        Tiff t, u;
        t.pixels = random_samples(t, 11);
        u.w = 5, u.h = 6, u.nc = 1, u.compression = COMPRESSION_LZW;
        u.pixels = random_samples(u, 12);
        TIFF* tif = TIFFOpen(path.c_str(), "w");
        REQUIRE(tif);
        write_dir(tif, t);
        TIFFWriteDirectory(tif);
        write_dir(tif, u);
        TIFFClose(tif);
        CHECK(detail::read_tiff(path, path, ReadOptions{}));
        CHECK_FALSE(detail::probe_tiff(path, path, ReadOptions{}));
        require_same_as_oiio(path);
        require_same_probe(path);
        ReadOptions second;
        second.subimage = 1;
        const auto fast = detail::read_tiff(path, path, second);
        REQUIRE(fast);
        CHECK(std::memcmp(fast->raw(), u.pixels.data(), u.pixels.size()) == 0);
        require_same_as_oiio(path, second);
        second.subimage = 2;
        require_same_as_oiio(path, second);
    }
}

// What our reader did with the damaged files: threw, declined, read.
struct Outcomes { int threw = 0, declined = 0, read = 0; };

// Our error, one line naming the file, or OIIO's result exactly.
void require_error_or_oiio(const std::string& path, Outcomes& seen) {
    try {
        (detail::read_tiff(path, path, ReadOptions{}) ? seen.read : seen.declined)++;
    } catch (const Error&) {
        ++seen.threw;
    }
    std::string ours_error;
    try {
        const Image ours = read_image(path);
        const test::ScopedEnv forced("PARVO_TIFF_OIIO", "1");
        const Image oiio = read_image(path);  // OIIO must read it too, to the same pixels
        check_same_spec(ours.spec(), oiio.spec());
        REQUIRE(ours.bytes() == oiio.bytes());
        CHECK(std::memcmp(ours.raw(), oiio.raw(), ours.bytes()) == 0);
        return;
    } catch (const Error& e) {
        ours_error = e.what();
    }
    CAPTURE(ours_error);
    CHECK(ours_error.rfind(path + ": ", 0) == 0);
    CHECK(ours_error.find('\n') == std::string::npos);
    try {
        probe_image(path);
    } catch (const Error& e) {
        CHECK(std::string(e.what()).find('\n') == std::string::npos);
    }
}

TEST_CASE("TIFF: damaged files give a one-line error or OIIO's result", "[io][tiff]") {
    const auto dir = test::temp_dir("tiff_read_damaged");
    const std::string path = (dir / "x.tif").string();
    Outcomes seen;
    for (uint16_t comp : {COMPRESSION_ADOBE_DEFLATE, COMPRESSION_LZW, COMPRESSION_PACKBITS, COMPRESSION_NONE})
        for (int tile : {0, 16}) {
            CAPTURE(comp, tile);
            Tiff t;
            t.w = 40, t.h = 30, t.bits = 16, t.tile = tile, t.compression = comp, t.rows = 8;
            t.predictor = comp == COMPRESSION_ADOBE_DEFLATE ? PREDICTOR_HORIZONTAL : PREDICTOR_NONE;
            t.pixels = random_samples(t, 5);
            write_tiff(path, t);
            const std::string good = test::slurp(path);
            for (std::size_t cut : {std::size_t(8), std::size_t(100), good.size() / 2, good.size() - 1}) {
                CAPTURE(cut);
                test::spit(path, good.substr(0, cut));
                require_error_or_oiio(path, seen);
            }
            std::mt19937 rng(unsigned(comp + tile));
            for (int k = 0; k < 40; ++k) {
                std::string b = good;
                const std::size_t at = rng() % b.size();
                b[at] = char(b[at] ^ (1 << (rng() % 8)));
                CAPTURE(at);
                test::spit(path, b);
                require_error_or_oiio(path, seen);
            }
        }
    // Both readers were exercised: damage our reader caught, and damage it passed to OIIO.
    CAPTURE(seen.threw, seen.declined, seen.read);
    CHECK(seen.threw > 10);
    CHECK(seen.declined > 10);
    CHECK(seen.read > 10);
    SECTION("a strip claiming bytes past the end of the file") {
        Tiff t;
        t.rows = 4, t.compression = COMPRESSION_ADOBE_DEFLATE;
        t.pixels = random_samples(t, 6);
        write_tiff(path, t);
        std::string b = test::slurp(path);
        // StripByteCounts (279, out of line): the last strip claims more bytes than the file has.
        const uint32_t ifd = test::get_le32(b, 4);
        const uint16_t n = test::get_le16(b, ifd);
        bool patched = false;
        for (uint16_t i = 0; i < n; ++i) {
            const std::size_t e = ifd + 2 + 12 * std::size_t(i);
            if (test::get_le16(b, e) != 279) continue;
            const uint32_t count = test::get_le32(b, e + 4), at = test::get_le32(b, e + 8);
            if (test::get_le16(b, e + 2) == TIFF_LONG) test::put_le32(b, at + 4 * (count - 1), 1u << 20);
            else b[at + 2 * (count - 1)] = b[at + 2 * (count - 1) + 1] = '\xff';  // SHORT: 65535
            REQUIRE(b.size() < 65535);
            patched = true;
        }
        REQUIRE(patched);
        test::spit(path, b);
        try {
            read_image(path);
            FAIL("read a strip past the end of the file");
        } catch (const Error& e) {
            CHECK_THAT(e.what(), Catch::Contains("past the end of the file"));
        }
        require_error_or_oiio(path, seen);
    }
    SECTION("the memory cap refuses before allocating, with OIIO's message") {
        Tiff t;
        t.pixels = random_samples(t, 8);
        write_tiff(path, t);
        ReadOptions o;
        o.max_memory = 100;
        require_same_as_oiio(path, o);
    }
}
