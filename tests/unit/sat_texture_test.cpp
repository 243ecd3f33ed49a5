// Texture::use_sat: a table of texture values (mksat --texture) serves the sat lookups as the
// table the texture builds itself would; a table that does not match the texture is refused.
#include <parvo/error.h>
#include <parvo/sample.h>
#include <parvo/sat.h>

#include "test_util.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace parvo;

namespace {

// 8-bit sRGB with unassociated alpha: decoding and premultiplying both change the sums.
Image srgb_rgba(int w, int h, unsigned seed) {
    Image img = test::random_image(w, h, 4, DataType::uint8, seed);
    img.spec().colorspace = ColorSpace::srgb;
    img.spec().alpha_channel = 3;
    return img;
}

Texture texture_of(const Image& img) {
    PyramidOptions po;
    po.storage = DataType::float32;  // as Texture::load builds a plain image's levels
    po.wrap = {WrapMode::periodic, WrapMode::clamp};
    return Texture(build_mip(img, po));
}

// Lookups of both textures at random places and footprints; the largest difference.
double largest_difference(const Texture& a, const Texture& b, Method m) {
    SampleOptions so;
    so.method = m;
    const Sampler sa(a, so), sb(b, so);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uv(-0.5f, 1.5f), d(-0.3f, 0.3f);
    double worst = 0;
    for (int i = 0; i < 2000; ++i) {
        const float u = uv(rng), v = uv(rng);
        const Derivs dd{d(rng), d(rng), d(rng), d(rng)};
        float x[4], y[4];
        sa(u, v, dd, x);
        sb(u, v, dd, y);
        for (int c = 0; c < 4; ++c) worst = std::max(worst, double(std::abs(x[c] - y[c])));
    }
    return worst;
}

Sat texture_table(const Image& img, int order) {
    SatOptions o;
    o.order = order;
    o.texture_values = true;
    return build_sat(img, o);
}

}  // namespace

TEST_CASE("a texture-values table file serves sat lookups like the texture's own table", "[sat]") {
    const Image img = srgb_rgba(61, 47, 3);
    const Texture own = texture_of(img);
    const auto dir = test::temp_dir("sat_texture");
    for (int order : {1, 2}) {
        const std::string path = (dir / ("t" + std::to_string(order) + ".exr")).string();
        write_sat(path, texture_table(img, order));
        const Sat back = read_sat(path);
        CHECK(back.texture_values());
        CHECK(back.source_colorspace() == ColorSpace::srgb);
        Texture t = texture_of(img);
        t.use_sat(back, path);
        CHECK(t.sat_from_file());
        CHECK_FALSE(own.sat_from_file());
        if (order == 1) {  // the same float32 mean-offset table, bit for bit
            CHECK(largest_difference(own, t, Method::sat) == 0.0);
        } else {  // both exact fixed point, each with its own unit: rounding of the last step
            CHECK(largest_difference(own, t, Method::sat) <= 1e-6);
            CHECK(largest_difference(own, t, Method::sat_tent) <= 1e-6);
        }
    }
}

TEST_CASE("tables that do not match the texture are refused with the reason", "[sat]") {
    const Image img = srgb_rgba(16, 12, 5);
    Texture t = texture_of(img);
    auto refused = [&](const Sat& s, const std::string& why, Remedy remedy = Remedy::none) {
        try {
            t.use_sat(s, "bad.sat.exr");
            FAIL("accepted");
        } catch (const Error& e) {
            CHECK_THAT(e.what(), Catch::Contains("bad.sat.exr") && Catch::Contains(why));
            CHECK(e.remedy() == remedy);
        }
    };
    refused(texture_table(srgb_rgba(15, 12, 5), 1), "15x12");
    refused(texture_table(test::random_image(16, 12, 3, DataType::uint8), 1), "channels");
    refused(build_sat(img), "stored values", Remedy::texture_table);
    Image linear = img;
    linear.spec().colorspace = ColorSpace::linear;
    refused(texture_table(linear, 1), "linear", Remedy::table_colorspace);
    CHECK_FALSE(t.sat_from_file());
    // An order-1 table cannot give tents: the sampler says which order is needed.
    t.use_sat(texture_table(img, 1), "box.sat.exr");
    SampleOptions so;
    so.method = Method::sat_tent;
    CHECK_THROWS_WITH(Sampler(t, so), Catch::Contains("box.sat.exr") && Catch::Contains("order 2"));
    so.method = Method::sat;
    CHECK_NOTHROW(Sampler(t, so));
}
