// maketx's source rewrites and hints (mkmip.h prepare_source, texfile.h pixel_fingerprint) and
// the lat-long row weights, against answers computed apart (Python's hashlib, the integral).
#include <catch2/catch.hpp>

#include <parvo/color.h>
#include <parvo/mkmip.h>
#include <parvo/texfile.h>

#include "../../lib/jobs/src/mkmip_internal.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <vector>

using namespace parvo;

namespace {

Image filled(int w, int h, const std::vector<float>& px, DataType t = DataType::float32) {
    Image img(w, h, int(px.size()), t);
    std::vector<float> row;
    for (int x = 0; x < w; ++x) row.insert(row.end(), px.begin(), px.end());
    for (int y = 0; y < h; ++y) img.set_row(y, row.data());
    return img;
}

}  // namespace

TEST_CASE("fingerprint: maketx's SHA-1 of the pixels as float, whole or by blocks of 256 rows", "[texfile][fingerprint]") {
    // 8-bit: v * (1/255.0f), one block; digests from Python's hashlib over the same bytes.
    Image u8(37, 29, 3, DataType::uint8);
    for (int y = 0; y < 29; ++y)
        for (int i = 0; i < 37 * 3; ++i) u8.row<uint8_t>(y)[i] = uint8_t(((y * 37 * 3 + i) * 37 + 11) % 256);
    CHECK(pixel_fingerprint(u8, "box ") == "92231DEFB810CD429D5763BB4E44B852039D5A60");
    // 300 rows: blocks of 256 and 44 hashed apart, their hex digests hashed with the extra words.
    Image f(5, 300, 2, DataType::float32);
    for (int y = 0; y < 300; ++y)
        for (int i = 0; i < 10; ++i) f.row<float>(y)[i] = float(((y * 10 + i) * 7919 % 1000) / 997.0);
    CHECK(pixel_fingerprint(f, "lanczos3 ") == "1419BA636B69324770A2B98E34A0AFEAB49C47C5");
    CHECK(pixel_fingerprint(f, "box ") != pixel_fingerprint(f, "lanczos3 "));
}

TEST_CASE("prepare_source: constant, opaque and monochrome detection, channels, hints", "[mkmip][detect]") {
    MakeTextureOptions o;
    o.write.tile = 16;
    SECTION("a constant image becomes one tile of its colour, and says so") {
        Image img = filled(100, 40, {0.25f, 0.5f, 0.75f});
        o.shape.constant = true;
        const Json j = prepare_source(img, o);
        CHECK(j["constant"] == true);
        CHECK(img.width() == 16);
        CHECK(img.height() == 16);
        CHECK(img.spec().metadata.at("oiio:ConstantColor") == "0.25,0.5,0.75");
        CHECK(img.spec().metadata.at("oiio:AverageColor") == "0.25,0.5,0.75");
        CHECK(img.spec().metadata.at("Software").rfind("maketx", 0) == 0);  // OIIO trusts the hints then
    }
    SECTION("without --detect constant the size stays, the hint is written") {
        Image img = filled(100, 40, {0.25f, 0.5f, 0.75f});
        prepare_source(img, o);
        CHECK(img.width() == 100);
        CHECK(img.spec().metadata.count("oiio:ConstantColor") == 1);
    }
    SECTION("an alpha of 1 everywhere is dropped; one below 1 is kept") {
        Image img = filled(8, 8, {0.1f, 0.2f, 0.3f, 1.0f});
        img.spec().alpha_channel = 3;
        img.set(3, 3, 0, 0.9f);  // not constant
        o.shape.opaque = true;
        CHECK(prepare_source(img, o)["opaque"] == true);
        CHECK(img.channels() == 3);
        CHECK(img.spec().alpha_channel == -1);
        Image half_alpha = filled(8, 8, {0.1f, 0.2f, 0.3f, 0.5f});
        half_alpha.spec().alpha_channel = 3;
        prepare_source(half_alpha, o);
        CHECK(half_alpha.channels() == 4);
    }
    SECTION("R = G = B everywhere becomes Y; one differing texel keeps RGB") {
        Image img = filled(8, 8, {0.4f, 0.4f, 0.4f});
        img.set(2, 5, 0, 0.6f), img.set(2, 5, 1, 0.6f), img.set(2, 5, 2, 0.6f);
        o.shape.monochrome = true;
        CHECK(prepare_source(img, o)["monochrome"] == true);
        CHECK(img.channels() == 1);
        CHECK(img.spec().channel_names == std::vector<std::string>{"Y"});
        CHECK(img.get(2, 5, 0) == Approx(0.6f));
        Image rgb = filled(8, 8, {0.4f, 0.4f, 0.4f});
        rgb.set(1, 1, 2, 0.5f);
        prepare_source(rgb, o);
        CHECK(rgb.channels() == 3);
    }
    SECTION("channels: the first N, new ones 0; names rename, A becomes the alpha") {
        Image img = filled(4, 4, {0.1f, 0.2f});
        img.set(0, 0, 0, 0.3f);
        o.shape.channels = 3;
        o.shape.names = {"", "Z", "A"};
        const Json j = prepare_source(img, o);
        CHECK(img.channels() == 3);
        CHECK(img.get(1, 1, 2) == 0.0f);
        CHECK(img.spec().channel_names == std::vector<std::string>{"Y", "Z", "A"});  // YA grew a third
        CHECK(img.spec().alpha_channel == 2);
        CHECK(j["channels"] == 3);
        CHECK(img.spec().metadata.count("oiio:ConstantColor") == 0);
    }
    SECTION("the source's old hints go, attributes come last") {
        Image img = filled(4, 4, {0.5f});
        img.set(0, 0, 0, 0.0f);
        img.spec().metadata["oiio:SHA-1"] = "stale";
        img.spec().metadata["oiio:ConstantColor"] = "1";
        o.attributes["Software"] = "mine";
        prepare_source(img, o);
        CHECK(img.spec().metadata.at("oiio:SHA-1") != "stale");
        CHECK(img.spec().metadata.count("oiio:ConstantColor") == 0);
        CHECK(img.spec().metadata.at("Software") == "mine");
    }
}

TEST_CASE("lat-long rows: the mean of sin(pi t) over each band, halving exactly", "[mkmip][latlong]") {
    for (int h : {2, 8, 64, 1000}) {
        const auto w = latlong_row_weights(h), half = latlong_row_weights(h / 2);
        double mean = 0;
        for (double x : w) mean += x / h;
        CHECK(mean == Approx(2 / std::numbers::pi).epsilon(1e-12));  // the mean of sin over [0, 1]
        for (int j = 0; j < h / 2; ++j) CHECK(half[j] == Approx((w[2 * j] + w[2 * j + 1]) / 2).epsilon(1e-12));
        // Proportional to sin at the row centres (maketx's weights), by sinc of half a row.
        const double k = std::sin(std::numbers::pi / (2 * h)) / (std::numbers::pi / (2 * h));
        CHECK(w[h / 3] == Approx(k * std::sin(std::numbers::pi * (h / 3 + 0.5) / h)).epsilon(1e-12));
    }
    Image lv = filled(6, 4, {1.0f, 2.0f});
    lv.set(0, 0, 0, 4.0f), lv.set(5, 2, 1, 0.0f);
    latlong_border(lv);
    CHECK(lv.get(3, 0, 0) == Approx(1.5f));  // the pole row: its mean
    CHECK(lv.get(0, 2, 1) == lv.get(5, 2, 1));  // the meridian columns: equal
    CHECK(lv.get(0, 2, 1) == Approx(1.0f));
}

TEST_CASE("highlight compression: identity to 0.18, continuous, inverted by range_expand", "[color][hicomp]") {
    CHECK(range_compress(0.1) == 0.1);
    CHECK(range_compress(-0.18) == -0.18);
    CHECK(range_compress(0.18 + 1e-9) == Approx(0.18).margin(1e-6));  // continuous at the knee
    CHECK(range_compress(1000.0) < 2.0);                              // a logarithm beyond
    for (double x : {-50.0, -1.0, 0.2, 1.0, 7.5, 1e4})
        CHECK(range_expand(range_compress(x)) == Approx(x).epsilon(1e-9));
    // A pyramid step on compressed values: a single bright texel no longer rules the average.
    Image img(4, 4, 1, DataType::float32);
    img.set(1, 1, 0, 100.f);
    PyramidOptions o;
    o.filter = Filter::box;
    o.highlight_compress = true;
    const Image half = resample(img, 2, 2, o);
    CHECK(half.get(0, 0, 0) == Approx(range_expand(range_compress(100.0) / 4)).epsilon(1e-5));
    CHECK(half.get(0, 0, 0) < 1.0f);  // plain: 25
    const auto ref = resample_reference(img, 2, 2, o);
    CHECK(ref[0] == Approx(half.get(0, 0, 0)).epsilon(1e-5));
}

TEST_CASE("highlight compression: a half source's table gives range_row's floats, direct and cascade", "[pyramid][hicomp]") {
    // Every half value class (negatives, denormals, the knee at 0.18) in the colour channels, an
    // alpha of 1 left as it is: the builds from half and from the same values in float (which
    // compresses row by row) must match bit for bit, for each channel layout.
    for (const auto& [nc, alpha] : std::vector<std::pair<int, int>>{{4, 3}, {1, -1}, {2, 0}, {3, -1}, {5, 4}})
    for (const ColorSpace cs : {ColorSpace::linear, ColorSpace::raw}) {  // raw: alpha unassociated, as stored
        Image h(61, 37, nc, DataType::half);
        uint32_t bits = 12345;
        for (int y = 0; y < 37; ++y)
            for (int i = 0; i < 61 * nc; ++i) {
                bits = bits * 1103515245u + 12345u;
                const uint16_t v = uint16_t(bits >> 16);
                h.row<uint16_t>(y)[i] = i % nc == alpha ? uint16_t(0x3c00) : (v & 0x7c00) == 0x7c00 ? uint16_t(v & 0x83ff) : v;
            }
        h.spec().alpha_channel = alpha;
        h.spec().alpha_premultiplied = cs == ColorSpace::linear;
        h.spec().colorspace = cs;
        h.spec().original_type = DataType::half;
        Image f = h.converted(DataType::float32);
        for (const Filter filter : {Filter::lanczos3, Filter::box}) {
            PyramidOptions o;
            o.filter = filter;
            o.highlight_compress = true;
            o.allow_negative = true;
            o.storage = DataType::float32;
            const Pyramid a = build_mip(h, o), b = build_mip(f, o);
            REQUIRE(a.levels.size() == b.levels.size());
            for (std::size_t k = 1; k < a.levels.size(); ++k) {
                CAPTURE(nc, alpha, to_string(cs), to_string(filter), k);
                CHECK(std::memcmp(a.levels[k].raw(), b.levels[k].raw(), a.levels[k].bytes()) == 0);
            }
        }
    }
}
