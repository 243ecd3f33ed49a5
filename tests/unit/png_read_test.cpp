// The PNG reader without OIIO (io_png.cpp) against OIIO's: the same pixels, spec and metadata for
// every colour type, bit depth, row filter and chunk it takes; files it does not take, and damaged
// ones, go to OIIO (same result or same error).
#include <parvo/io.h>

#include "craft.h"
#include "io_internal.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <cstring>
#include <random>

namespace {

using namespace parvo;

std::string be32(uint32_t v) {
    std::string s(4, '\0');
    test::put_be32(s, 0, v);
    return s;
}

std::string chunk(const std::string& type, const std::string& data) {
    const std::string td = type + data;
    return be32(uint32_t(data.size())) + td + be32(test::crc32(td.data(), td.size()));
}

// A zlib stream of stored (uncompressed) blocks: no encoder needed, and libdeflate still parses it.
std::string zlib_stored(const std::string& raw) {
    std::string z = "\x78\x01";
    std::size_t at = 0;
    do {
        const std::size_t n = std::min<std::size_t>(65535, raw.size() - at);
        const bool last = at + n == raw.size();
        z += char(last ? 1 : 0);
        z += char(n & 0xff), z += char(n >> 8), z += char(~n & 0xff), z += char((~n >> 8) & 0xff);
        z += raw.substr(at, n);
        at += n;
    } while (at < raw.size());
    uint32_t a = 1, b = 0;
    for (unsigned char c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
    return z + be32(b << 16 | a);
}

int paeth(int a, int b, int c) {
    const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
    return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

struct Png {
    int w = 1, h = 1, channels = 4, depth = 8, interlace = 0;
    std::string before, after;  // extra chunks before and after the IDATs
    std::string pixels;         // as stored: big-endian samples, rows one after another
    std::string bytes() const {
        const int bpp = channels * depth / 8;
        const std::size_t rb = std::size_t(w) * bpp;
        std::string raw;
        for (int y = 0; y < h; ++y) {
            const int f = (y + channels + depth) % 5;  // every filter on every layout
            raw += char(f);
            for (std::size_t i = 0; i < rb; ++i) {
                const auto px = [&](int yy, std::ptrdiff_t ii) -> int {
                    return yy < 0 || ii < 0 ? 0 : (unsigned char)pixels[std::size_t(yy) * rb + std::size_t(ii)];
                };
                const int x = px(y, std::ptrdiff_t(i)), a = px(y, std::ptrdiff_t(i) - bpp), b = px(y - 1, std::ptrdiff_t(i)),
                          c = px(y - 1, std::ptrdiff_t(i) - bpp);
                const int pred = f == 0 ? 0 : f == 1 ? a : f == 2 ? b : f == 3 ? (a + b) / 2 : paeth(a, b, c);
                raw += char((x - pred) & 0xff);
            }
        }
        const int colour = channels == 1 ? 0 : channels == 2 ? 4 : channels == 3 ? 2 : 6;
        std::string ihdr = be32(uint32_t(w)) + be32(uint32_t(h));
        ihdr += char(depth), ihdr += char(colour), ihdr += '\0', ihdr += '\0', ihdr += char(interlace);
        const std::string z = zlib_stored(raw);
        std::string png = "\x89PNG\r\n\x1a\n" + chunk("IHDR", ihdr) + before;
        const std::size_t third = z.size() / 3 + 1;  // split across IDATs
        for (std::size_t at = 0; at < z.size(); at += third) png += chunk("IDAT", z.substr(at, third));
        return png + after + chunk("IEND", "");
    }
};

Png random_png(int w, int h, int channels, int depth, unsigned seed) {
    Png p;
    p.w = w, p.h = h, p.channels = channels, p.depth = depth;
    std::mt19937 rng(seed);
    p.pixels.resize(std::size_t(w) * h * channels * depth / 8);
    for (auto& c : p.pixels) c = char(rng() & 0xff);
    return p;
}

// Reads `path` both ways; requires the same spec and bytes, or the same error.
void require_same_as_oiio(const std::string& path, bool keep_storage = true) {
    ReadOptions o;
    o.keep_storage = keep_storage;
    std::string ours_error, oiio_error;
    Image ours, oiio;
    try {
        ours = read_image(path, o);
    } catch (const Error& e) {
        ours_error = e.what();
    }
    ::setenv("PARVO_PNG_OIIO", "1", 1);
    try {
        oiio = read_image(path, o);
    } catch (const Error& e) {
        oiio_error = e.what();
    }
    ::unsetenv("PARVO_PNG_OIIO");
    REQUIRE(ours_error == oiio_error);
    if (!oiio_error.empty()) return;
    const ImageSpec &a = ours.spec(), &b = oiio.spec();
    CHECK(a.width == b.width);
    CHECK(a.height == b.height);
    CHECK(a.channel_names == b.channel_names);
    CHECK(a.alpha_channel == b.alpha_channel);
    CHECK(a.alpha_premultiplied == b.alpha_premultiplied);
    CHECK(a.colorspace == b.colorspace);
    CHECK(a.original_type == b.original_type);
    CHECK(a.data_window.x == b.data_window.x);
    CHECK(a.data_window.y == b.data_window.y);
    CHECK(a.display_window.x == b.display_window.x);
    CHECK(a.display_window.y == b.display_window.y);
    CHECK(a.display_window.width == b.display_window.width);
    CHECK(a.display_window.height == b.display_window.height);
    CHECK(a.metadata == b.metadata);
    REQUIRE(ours.storage() == oiio.storage());
    REQUIRE(ours.bytes() == oiio.bytes());
    CHECK(std::memcmp(ours.raw(), oiio.raw(), ours.bytes()) == 0);
}

}  // namespace

TEST_CASE("PNG: plain files are read without OIIO, exactly as OIIO reads them", "[io][png][oiio]") {
    const auto dir = test::temp_dir("png_read");
    for (int depth : {8, 16})
        for (int channels = 1; channels <= 4; ++channels)
            for (auto [w, h] : {std::pair{1, 1}, {1, 9}, {9, 1}, {37, 23}}) {
                CAPTURE(depth, channels, w, h);
                Png p = random_png(w, h, channels, depth, unsigned(depth * 100 + channels * 10 + w));
                const std::string path = (dir / "a.png").string();
                test::spit(path, p.bytes());
                const auto fast = detail::read_png(path, path, ReadOptions{});
                REQUIRE(fast);
                // The samples as written, host order.
                const int bps = depth / 8;
                REQUIRE(fast->bytes() == p.pixels.size());
                const auto* got = static_cast<const unsigned char*>(fast->raw());
                bool same = true;
                for (std::size_t i = 0; i < p.pixels.size(); i += bps)
                    for (int k = 0; k < bps; ++k)
                        same = same && got[i + k] == (unsigned char)p.pixels[i + (bps == 2 ? 1 - k : k)];
                CHECK(same);
                require_same_as_oiio(path);
                require_same_as_oiio(path, false);
            }
}

TEST_CASE("PNG: sRGB, oFFs and text chunks give OIIO's spec and metadata", "[io][png][oiio]") {
    const auto dir = test::temp_dir("png_chunks");
    const std::string path = (dir / "c.png").string();
    Png p = random_png(13, 5, 4, 8, 7);
    p.before = chunk("sRGB", std::string(1, '\0')) + chunk("oFFs", be32(10) + be32(uint32_t(-5)) + std::string(1, '\0')) +
               chunk("tEXt", std::string("Software\0parvo test", 19)) + chunk("tEXt", std::string("Comment\0", 8));
    p.after = chunk("tEXt", std::string("Late\0not kept", 13));
    test::spit(path, p.bytes());
    REQUIRE(detail::read_png(path, path, ReadOptions{}));
    REQUIRE(detail::probe_png(path, path, ReadOptions{}));
    require_same_as_oiio(path);
    const ImageInfo fast = probe_image(path);
    ::setenv("PARVO_PNG_OIIO", "1", 1);
    const ImageInfo oiio = probe_image(path);
    ::unsetenv("PARVO_PNG_OIIO");
    CHECK(fast.spec.metadata == oiio.spec.metadata);
    CHECK(fast.spec.data_window.x == oiio.spec.data_window.x);
    CHECK(fast.spec.data_window.y == oiio.spec.data_window.y);
    CHECK(fast.levels == oiio.levels);
    CHECK(fast.format == oiio.format);
    CHECK(fast.subimages == oiio.subimages);
    CHECK(fast.tiled == oiio.tiled);

    SECTION("what OIIO reads differently goes to OIIO") {
        for (const std::string& extra : {chunk("gAMA", be32(45455)), chunk("gAMA", be32(100000)),
                                         chunk("pHYs", be32(2835) + be32(2835) + std::string(1, '\0')),
                                         chunk("tEXt", std::string("Title\0t", 7))}) {
            Png q = random_png(6, 4, 3, 8, 9);
            q.before = extra;
            test::spit(path, q.bytes());
            CHECK_FALSE(detail::read_png(path, path, ReadOptions{}));
            CHECK_FALSE(detail::probe_png(path, path, ReadOptions{}));
            require_same_as_oiio(path);
        }
    }
}

TEST_CASE("PNG: gamma and resolution chunks read as OIIO reads them", "[io][png][oiio]") {
    const auto dir = test::temp_dir("png_gamma");
    const std::string path = (dir / "g.png").string();
    const std::string srgb = chunk("sRGB", std::string(1, '\3')), chrm = chunk("cHRM", std::string(32, '\1'));
    const std::string phys = chunk("pHYs", be32(2835) + be32(2835) + std::string(1, '\1'));
    const auto text = [](const std::string& cs) { return chunk("tEXt", "oiio:ColorSpace" + std::string(1, '\0') + cs); };
    // What OIIO's writer puts in: sRGB with gAMA and cHRM, or gAMA 1 for linear, then the name.
    for (const std::string& extra : {chunk("gAMA", be32(45455)) + srgb + chrm + text("sRGB"),
                                     chunk("gAMA", be32(100000)) + text("Linear"), chrm, phys, srgb + phys,
                                     chunk("gAMA", be32(100000)) + text("sRGB"), text("lin_srgb")})
        for (int depth : {8, 16}) {
            CAPTURE(depth);
            Png p = random_png(7, 3, 3, depth, 11);
            p.before = extra;
            test::spit(path, p.bytes());
            REQUIRE(detail::read_png(path, path, ReadOptions{}));
            require_same_as_oiio(path);
        }
}

TEST_CASE("PNG: damaged files get OIIO's error", "[io][png]") {
    const auto dir = test::temp_dir("png_damaged");
    const std::string path = (dir / "d.png").string();
    const std::string good = random_png(16, 8, 3, 8, 3).bytes();
    const std::size_t idat = good.find("IDAT");
    SECTION("a flipped bit in the pixels' data (CRC wrong)") {
        std::string b = good;
        b[idat + 40] = char(b[idat + 40] ^ 4);
        test::spit(path, b);
        CHECK_FALSE(detail::read_png(path, path, ReadOptions{}));
        require_same_as_oiio(path);
    }
    SECTION("a row filter that does not exist, CRC fixed") {
        Png p = random_png(16, 8, 3, 8, 3);
        std::string b = p.bytes();
        // The first row's filter byte is the first byte of the first stored block's data.
        const std::size_t at = b.find("IDAT") + 4 + 2 + 5;
        b[at] = 9;
        const uint32_t len = uint32_t((unsigned char)b[idat - 4]) << 24 | uint32_t((unsigned char)b[idat - 3]) << 16 |
                             uint32_t((unsigned char)b[idat - 2]) << 8 | (unsigned char)b[idat - 1];
        test::put_be32(b, idat + 4 + len, test::crc32(b.data() + idat, len + 4));
        test::spit(path, b);
        CHECK_FALSE(detail::read_png(path, path, ReadOptions{}));
        require_same_as_oiio(path);
    }
    SECTION("an interlaced file is OIIO's to read") {
        Png p = random_png(5, 5, 1, 8, 3);
        p.interlace = 1;
        test::spit(path, p.bytes());
        CHECK_FALSE(detail::read_png(path, path, ReadOptions{}));
    }
}

TEST_CASE("PNG: files OIIO writes are read on the fast path", "[io][png][oiio]") {
    const auto dir = test::temp_dir("png_oiio_written");
    for (int c : {1, 2, 3, 4})
        for (DataType t : {DataType::uint8, DataType::uint16}) {
            CAPTURE(c, int(t));
            for (ColorSpace cs : {ColorSpace::srgb, ColorSpace::linear, ColorSpace::raw}) {
                Image img = test::random_image(61, 17, c, t, unsigned(c));
                img.spec().colorspace = cs;
                const std::string path = (dir / "w.png").string();
                ::setenv("PARVO_PNG_OIIO", "1", 1);  // OIIO's writer, not parvo's (png_write_test has that)
                write_image(path, img);
                ::unsetenv("PARVO_PNG_OIIO");
                REQUIRE(detail::read_png(path, path, ReadOptions{}));
                require_same_as_oiio(path);
            }
        }
}
