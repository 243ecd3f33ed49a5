// parvo's PNG writer (io_png_write.cpp) against OIIO's (PARVO_PNG_OIIO=1): the same samples for
// every storage type and alpha rule, the same chunks before the pixels and so the same spec
// through both readers; every file a valid PNG whose one zlib stream, joined from parallel
// bands, inflates to the filtered rows with the right Adler-32.
#include <parvo/io.h>

#include "craft.h"
#include "test_util.h"

#include <catch2/catch.hpp>
#include <zlib.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <iterator>
#include <limits>
#include <unistd.h>

namespace {

using namespace parvo;

Image read_with(const std::string& path, bool oiio) {
    if (!oiio) return read_image(path);
    const test::ScopedEnv env("PARVO_PNG_OIIO", "1");
    return read_image(path);
}

void write_with(const std::string& path, const Image& img, bool oiio, const WriteOptions& o = {}) {
    if (!oiio) return write_image(path, img, o);
    const test::ScopedEnv env("PARVO_PNG_OIIO", "1");
    write_image(path, img, o);
}

uint32_t be32(const std::string& s, std::size_t at) {
    return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 | uint32_t(uint8_t(s[at + 2])) << 8 |
           uint8_t(s[at + 3]);
}

struct Chunk {
    std::string type, data;
};

// The chunks of a PNG, every CRC checked, ending with IEND.
std::vector<Chunk> chunks(const std::string& file) {
    REQUIRE(file.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
    std::vector<Chunk> out;
    for (std::size_t at = 8;;) {
        REQUIRE(at + 12 <= file.size());
        const uint32_t len = be32(file, at);
        REQUIRE(at + 12 + len <= file.size());
        out.push_back({file.substr(at + 4, 4), file.substr(at + 8, len)});
        REQUIRE(be32(file, at + 8 + len) == test::crc32(file.data() + at + 4, len + 4));
        at += 12 + len;
        if (out.back().type == "IEND") {
            CHECK(at == file.size());
            return out;
        }
    }
}

// The IDATs' zlib stream inflated with zlib: exactly `expected` bytes, its Adler-32 matching.
std::string inflated(const std::vector<Chunk>& cs, std::size_t expected, int* idats) {
    std::string z;
    *idats = 0;
    for (const Chunk& c : cs)
        if (c.type == "IDAT") z += c.data, ++*idats;
    REQUIRE(z.size() >= 6);
    REQUIRE((uint8_t(z[0]) * 256 + uint8_t(z[1])) % 31 == 0);
    std::string raw(expected + 1, '\0');
    z_stream s{};
    REQUIRE(inflateInit(&s) == Z_OK);
    s.next_in = reinterpret_cast<Bytef*>(z.data());
    s.avail_in = uInt(z.size());
    s.next_out = reinterpret_cast<Bytef*>(raw.data());
    s.avail_out = uInt(raw.size());
    const int r = inflate(&s, Z_FINISH);
    const std::size_t got = raw.size() - s.avail_out;
    inflateEnd(&s);
    REQUIRE(r == Z_STREAM_END);  // zlib checked the Adler-32 too
    CHECK(s.avail_in == 0);
    REQUIRE(got == expected);
    raw.resize(got);
    const uint32_t adler = uint32_t(adler32(1, reinterpret_cast<const Bytef*>(raw.data()), uInt(raw.size())));
    CHECK(be32(z, z.size() - 4) == adler);
    return raw;
}

// A file's structure: chunks, one zlib stream of the filtered rows with valid filter types.
int check_structure(const std::string& path, const Image& img, int bytes_per_sample) {
    const std::string file = test::slurp(path);
    const auto cs = chunks(file);
    REQUIRE(cs.front().type == "IHDR");
    CHECK(be32(cs.front().data, 0) == uint32_t(img.width()));
    CHECK(be32(cs.front().data, 4) == uint32_t(img.height()));
    CHECK(int(uint8_t(cs.front().data[8])) == 8 * bytes_per_sample);
    const std::size_t rb = std::size_t(img.width()) * img.channels() * bytes_per_sample;
    int idats = 0;
    const std::string raw = inflated(cs, (rb + 1) * img.height(), &idats);
    for (int y = 0; y < img.height(); ++y) CHECK(uint8_t(raw[y * (rb + 1)]) <= 4);
    return idats;
}

using test::same_pixels;

void check_same_spec(const ImageSpec& a, const ImageSpec& b) {
    CHECK(a.width == b.width);
    CHECK(a.height == b.height);
    CHECK(a.channel_names == b.channel_names);
    CHECK(a.alpha_channel == b.alpha_channel);
    CHECK(a.alpha_premultiplied == b.alpha_premultiplied);
    CHECK(a.colorspace == b.colorspace);
    CHECK(a.original_type == b.original_type);
    CHECK(a.data_window == b.data_window);
    CHECK(a.metadata == b.metadata);
}

// Alpha as stored (unassociated): neither writer divides by it.
Image plain_image(int w, int h, int c, DataType t, unsigned seed) {
    Image img = test::random_image(w, h, c, t, seed);
    img.spec().alpha_channel = c == 2 || c == 4 ? c - 1 : -1;
    img.spec().original_type = t;
    return img;
}

// Values v whose v × max is the float just below 0.5: OIIO's runs of four round them to 0, the
// rest of a conversion task to 1.
float just_below_half(float max) {
    float v = 0.49999997f / max;
    while (v * max < 0.49999997f) v = std::nextafter(v, 1.f);
    while (v * max > 0.49999997f) v = std::nextafter(v, 0.f);
    return v;
}

}  // namespace

TEST_CASE("png writer: both readers read back the pixels written, from one valid zlib stream", "[io][png_write][oiio]") {
    const auto dir = test::temp_dir("png_write_round");
    const std::string path = (dir / "r.png").string();
    for (DataType t : {DataType::uint8, DataType::uint16})
        for (int c = 1; c <= 4; ++c)
            for (auto [w, h] : {std::pair{1, 1}, {1, 300}, {300, 1}, {37, 5}, {300, 2000}}) {
                CAPTURE(int(t), c, w, h);
                const Image img = plain_image(w, h, c, t, unsigned(w * 7 + h + c));
                write_image(path, img);
                const int idats = check_structure(path, img, int(type_size(t)));
                if (h == 2000) CHECK(idats >= 3);  // many bands, one stream
                for (bool oiio : {false, true}) {
                    CAPTURE(oiio);
                    const Image back = read_with(path, oiio);
                    CHECK(back.spec().original_type == t);
                    CHECK(same_pixels(back, img));
                }
            }
}

TEST_CASE("png writer: every storage type becomes the samples OIIO's writer makes", "[io][png_write][oiio]") {
    const auto dir = test::temp_dir("png_write_convert");
    const std::string ours = (dir / "ours.png").string(), theirs = (dir / "oiio.png").string();
    const float specials[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity(), -0.f, -0.3f, 1.f, 1.7f, 0.5f / 255.f,
                              just_below_half(255.f), just_below_half(65535.f), 2.5f / 255.f, 0.5f / 65535.f};
    for (DataType storage : {DataType::float32, DataType::half, DataType::float64, DataType::uint32, DataType::uint8,
                             DataType::uint16})
        for (DataType file : {DataType::uint8, DataType::uint16, DataType::float32})
            for (int c = 1; c <= 4; ++c)
                for (int w : {1, 3, 5, 37, 301}) {
                    CAPTURE(int(storage), int(file), c, w);
                    Image img(w, 9, c, storage);
                    std::vector<float> row(std::size_t(w) * c);
                    for (int y = 0; y < 9; ++y) {
                        for (std::size_t i = 0; i < row.size(); ++i)
                            row[i] = (i + y) % 3 ? specials[(i * 7 + y) % std::size(specials)] : float(i % 97) / 96.f;
                        img.set_row(y, row.data());
                    }
                    img.spec().original_type = file;  // float: OIIO writes uint8
                    img.spec().alpha_channel = c == 4 ? 3 : -1;
                    img.spec().alpha_premultiplied = (w % 2) == 1;  // both ways OIIO may divide
                    write_with(ours, img, false);
                    write_with(theirs, img, true);
                    const Image a = read_with(ours, true), b = read_with(theirs, true);
                    CHECK(a.spec().original_type == b.spec().original_type);
                    CHECK(same_pixels(a, b));
                }
}

TEST_CASE("png writer: the chunks before the pixels are OIIO's, so both readers see its spec", "[io][png_write][oiio]") {
    const auto dir = test::temp_dir("png_write_chunks");
    const std::string ours = (dir / "ours.png").string(), theirs = (dir / "oiio.png").string();
    const std::vector<std::map<std::string, std::string>> metas = {
        {},
        {{"Software", "parvo"}, {"wrapmodes", "periodic,clamp"}, {"parvo:normal_encoding", "unsigned"}},
        {{"Artist", "me"}, {"DateTime", "2024:01:02 03:04:05"}, {"ResolutionUnit", "inch"}, {"description", "d"}},
        {{"DocumentName", "n"}, {"DateTime", "yesterday"}, {"ResolutionUnit", "cm"}, {"compression", "zip"}},
        {{"ImageDescription", "x\ny"}, {"DateTime", " 1999-12-31 23:59:59"}, {"ResolutionUnit", "none"}},
        {{"planarconfig", "contig"}, {"oiio:Gamma", "2.2"}, {"ResolutionUnit", ""}, {"Comment", std::string("a\0b", 3)}},
    };
    int k = 0;
    for (const auto& meta : metas)
        for (ColorSpace cs : {ColorSpace::srgb, ColorSpace::linear, ColorSpace::raw}) {
            CAPTURE(k, int(cs));
            Image img = plain_image(19, 7, 1 + k % 4, k % 2 ? DataType::uint16 : DataType::uint8, unsigned(k));
            ++k;
            img.spec().colorspace = cs;
            img.spec().metadata = meta;
            img.spec().data_window = Window{k % 3 ? -5 : 0, 3 * k, 19, 7};
            write_with(ours, img, false);
            write_with(theirs, img, true);
            auto head = [](const std::string& path) {
                std::vector<std::string> out;
                for (const Chunk& c : chunks(test::slurp(path)))
                    if (c.type != "IDAT") out.push_back(c.type + c.data);
                return out;
            };
            CHECK(head(ours) == head(theirs));
            for (bool oiio : {false, true}) {
                CAPTURE(oiio);
                const Image a = read_with(ours, oiio), b = read_with(theirs, oiio);
                check_same_spec(a.spec(), b.spec());
                CHECK(same_pixels(a, b));
            }
        }
}

TEST_CASE("png writer: what only OIIO maps is written by OIIO, byte for byte", "[io][png_write][oiio]") {
    const auto dir = test::temp_dir("png_write_fallback");
    const std::string ours = (dir / "ours.png").string(), theirs = (dir / "oiio.png").string();
    for (const auto& [k, v] : std::map<std::string, std::string>{{"XResolution", "72"},
                                                                {"PixelAspectRatio", "2"},
                                                                {"YResolution", "72"},
                                                                {"png:compressionLevel", "9"},
                                                                {"OIIO:ColorSpace", "sRGB"},
                                                                {"bad  key", "two spaces"},
                                                                {" lead", "space"}}) {
        CAPTURE(k);
        Image img = plain_image(23, 11, 3, DataType::uint8, 3);
        img.spec().metadata[k] = v;
        write_with(ours, img, false);
        write_with(theirs, img, true);
        CHECK(test::slurp(ours) == test::slurp(theirs));
    }
    Image img = plain_image(23, 11, 3, DataType::uint8, 3);  // keys equal but for case
    img.spec().metadata = {{"Key", "1"}, {"key", "2"}};
    write_with(ours, img, false);
    write_with(theirs, img, true);
    CHECK(test::slurp(ours) == test::slurp(theirs));
}

TEST_CASE("png writer: compression levels, stored blocks and unknown names", "[io][png_write]") {
    const auto dir = test::temp_dir("png_write_levels");
    const std::string path = (dir / "l.png").string();
    Image img = plain_image(200, 300, 3, DataType::uint16, 5);
    std::vector<float> row(600);
    for (int y = 0; y < 300; ++y) {  // smooth, so that levels differ
        for (int i = 0; i < 600; ++i) row[i] = 0.5f + 0.4f * std::sin(0.01f * float(i * y % 997)) + 0.001f * float(i % 7);
        img.set_row(y, row.data());
    }
    std::map<std::string, std::size_t> size;
    for (const char* name : {"", "zip", "rle", "none", "zip:1", "zip:6", "zip:9", "default", "filtered", "huffman",
                             "fixed"}) {
        CAPTURE(name);
        WriteOptions o;
        o.compression = name;
        write_image(path, img, o);
        check_structure(path, img, 2);
        CHECK(same_pixels(read_with(path, false), img));
        size[name] = test::slurp(path).size();
    }
    CHECK(size["none"] > img.bytes());
    CHECK(size["zip:9"] <= size["zip:1"]);
    CHECK(size[""] == size["zip"]);
    WriteOptions bad;
    bad.compression = "lzw";
    CHECK_THROWS_AS(write_image(path, img, bad), UsageError);
}

TEST_CASE("png writer: standard output gets the file", "[io][png_write][oiio]") {
    const auto dir = test::temp_dir("png_write_stdout");
    const std::string path = (dir / "out.png").string();
    const Image img = plain_image(45, 33, 4, DataType::uint8, 9);
    WriteOptions o;
    o.format = "png";
    test::stdout_to(path, [&] { write_image("-", img, o); });
    check_structure(path, img, 1);
    CHECK(same_pixels(read_with(path, true), img));
}
