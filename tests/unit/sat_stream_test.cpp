// Streamed summed-area tables (parvo/sat_stream.h) against write_sat(build_sat(read_image)):
// the same file bytes in every storage, order and kind of values.
#include <parvo/io.h>
#include <parvo/sat_stream.h>

#include "craft.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <limits>
#include <random>

using namespace parvo;

namespace {

// Noise with a per-channel level (mean offsets differ), scaled by `scale`, as type t.
Image source(int w, int h, int nc, DataType t, double scale, unsigned seed) {
    Image img(w, h, nc, DataType::float32);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<float> row(std::size_t(w) * nc);
    for (int y = 0; y < h; ++y) {
        for (std::size_t i = 0; i < row.size(); ++i) row[i] = float(scale * (0.2 * double(i % nc) + u(rng)));
        img.set_row(y, row.data());
    }
    Image out = t == DataType::float32 ? img : img.converted(t);
    out.spec().original_type = t;
    return out;
}

// Writes `src` as `ext`, then the table both ways; returns the streamed plan.
StreamedSat same_table(const Image& src, const SatOptions& opt, const std::string& name, const std::string& ext = "exr") {
    const auto dir = test::temp_dir("sat_stream_" + name);
    const std::string in = (dir / ("in." + ext)).string(), a = (dir / "memory.exr").string(),
                      b = (dir / "stream.exr").string();
    write_image(in, src);
    const Image img = read_image(in);
    write_sat(a, build_sat(img, opt), {{"key", "k"}});
    const auto plan = plan_streamed_sat(in, {}, opt, b);
    REQUIRE(plan);
    write_streamed_sat(in, {}, *plan, b, {{"key", "k"}});
    const std::string x = test::slurp(a), y = test::slurp(b);
    INFO(name);
    CHECK(x.size() > 300);
    CHECK(x.size() == y.size());
    CHECK(x == y);
    const Sat back = read_sat(b);
    CHECK(back.storage() == plan->storage);
    for (int c = 0; c < back.channels(); ++c) CHECK(back.entry_error(c) == plan->entry_error[std::size_t(c)]);
    return *plan;
}

const int kSizes[][3] = {{1, 1, 1}, {1, 37, 2}, {37, 1, 3}, {17, 33, 4}, {31, 45, 5}, {300, 200, 4}, {129, 70, 1}};

}  // namespace

TEST_CASE("streamed float32 and float64 tables are build_sat's bytes", "[sat][stream]") {
    unsigned seed = 1;
    for (const auto& s : kSizes) {
        const std::string tag = std::to_string(s[0]) + "x" + std::to_string(s[1]) + "x" + std::to_string(s[2]);
        SatOptions o;
        const Image f = source(s[0], s[1], s[2], DataType::float32, 3.0, seed++);
        CHECK(same_table(f, o, "auto_" + tag).storage == SatStorage::float32);
        o.storage = SatStorage::float64;
        same_table(f, o, "f64_" + tag);
        same_table(source(s[0], s[1], s[2], DataType::half, 1.0, seed++), o, "half_f64_" + tag);
        o.storage = SatStorage::float32;
        same_table(source(s[0], s[1], s[2], DataType::uint16, 1.0, seed++), o, "u16_f32_" + tag, "tif");
    }
}

TEST_CASE("streamed float tables: mixed magnitudes, and float32 widened to float64", "[sat][stream]") {
    Image img = source(23, 41, 2, DataType::float32, 1.0, 7);
    for (int y = 0; y < img.height(); y += 3)
        for (int x = 0; x < img.width(); x += 5) img.set(x, y, 0, 1e38f), img.set(x, y, 1, x % 2 ? 1e38f : -1e38f);
    img.set(3, 4, 0, 1e-30f);
    SatOptions o;
    const StreamedSat p = same_table(img, o, "widened");
    CHECK(p.storage == SatStorage::float64);
    CHECK(p.widened);
    o.storage = SatStorage::float32;  // asked for: the in-memory path refuses it
    const auto dir = test::temp_dir("sat_stream_refuse");
    write_image((dir / "in.exr").string(), img);
    CHECK_FALSE(plan_streamed_sat((dir / "in.exr").string(), {}, o, (dir / "t.exr").string()));
    img.set(5, 6, 1, std::numeric_limits<float>::quiet_NaN());  // non-finite: repaired or refused in memory
    write_image((dir / "nan.exr").string(), img);
    CHECK_FALSE(plan_streamed_sat((dir / "nan.exr").string(), {}, {}, (dir / "t.exr").string()));
}

TEST_CASE("streamed order 2 and 3 tables are build_sat's bytes", "[sat][stream]") {
    unsigned seed = 20;
    for (const auto& s : kSizes) {
        const std::string tag = std::to_string(s[0]) + "x" + std::to_string(s[1]) + "x" + std::to_string(s[2]);
        for (int order : {2, 3}) {
            SatOptions o;
            o.order = order;
            const std::string t = std::to_string(order) + "_" + tag;
            same_table(source(s[0], s[1], s[2], DataType::uint8, 1.0, seed++), o, "u8_order" + t, "tif");
            same_table(source(s[0], s[1], s[2], DataType::half, 1.0, seed++), o, "half_order" + t);
            o.storage = SatStorage::exact64;
            same_table(source(s[0], s[1], s[2], DataType::float32, 5.0, seed++), o, "f32_exact64_order" + t);
        }
    }
    SatOptions o;  // an exact word too narrow for order 3: the in-memory usage error
    o.order = 3;
    o.storage = SatStorage::exact64;
    const auto dir = test::temp_dir("sat_stream_narrow");
    write_image((dir / "in.tif").string(), source(200, 200, 1, DataType::uint16, 1.0, 3));
    CHECK_THROWS_AS(build_sat(read_image((dir / "in.tif").string()), o), UsageError);
    CHECK_FALSE(plan_streamed_sat((dir / "in.tif").string(), {}, o, (dir / "t.exr").string()));
}

TEST_CASE("streamed texture-value tables are build_sat's bytes", "[sat][stream]") {
    for (int nc : {1, 3, 4}) {
        Image img = source(45, 38, nc, DataType::uint8, 1.0, unsigned(nc));
        img.spec().colorspace = ColorSpace::srgb;
        if (nc == 4) img.spec().alpha_channel = 3;
        SatOptions o;
        o.texture_values = true;
        const StreamedSat p = same_table(img, o, "texture" + std::to_string(nc), "png");
        CHECK(p.texture);
        CHECK(p.storage == SatStorage::float32);
        o.order = 2;
        same_table(img, o, "texture_order2_" + std::to_string(nc), "png");
    }
}
