// OpenColorIO colour spaces (parvo/ocio.h) on the test config tests/data/ocio/config.ocio.
#include <parvo/error.h>
#include <parvo/ocio.h>

#include "test_util.h"

#include <array>
#include <cmath>
#include <fstream>

using namespace parvo;

namespace {

const std::string config_path = std::string(PARVO_SOURCE_DIR) + "/tests/data/ocio/config.ocio";

using M3 = std::array<std::array<double, 3>, 3>;

M3 mul(const M3& a, const M3& b) {
    M3 r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
    return r;
}

M3 inverse(const M3& m) {
    const double a = m[0][0], b = m[0][1], c = m[0][2], d = m[1][0], e = m[1][1], f = m[1][2], g = m[2][0],
                 h = m[2][1], i = m[2][2];
    const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    return {{{(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det},
             {(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det},
             {(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det}}};
}

std::array<double, 3> xyz(double x, double y) { return {x / y, 1.0, (1 - x - y) / y}; }

// RGB -> XYZ from chromaticities (SMPTE RP 177).
M3 npm(const std::array<std::array<double, 2>, 3>& p, std::array<double, 2> w) {
    M3 P;
    for (int c = 0; c < 3; ++c) {
        const auto v = xyz(p[c][0], p[c][1]);
        for (int r = 0; r < 3; ++r) P[r][c] = v[r];
    }
    const M3 Pi = inverse(P);
    const auto W = xyz(w[0], w[1]);
    for (int c = 0; c < 3; ++c) {
        const double s = Pi[c][0] * W[0] + Pi[c][1] * W[1] + Pi[c][2] * W[2];
        for (int r = 0; r < 3; ++r) P[r][c] *= s;
    }
    return P;
}

// Linear Rec.709 -> ACEScg in double from the ACES documents' primaries and the ACES white,
// D65 adapted by Bradford: the reference the config's two matrices must reproduce.
M3 rec709_to_acescg() {
    const std::array<double, 2> aces_white{0.32168, 0.33767}, d65{0.3127, 0.3290};
    const M3 ap1 = npm({{{0.713, 0.293}, {0.165, 0.830}, {0.128, 0.044}}}, aces_white);
    const M3 r709 = npm({{{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}}}, d65);
    const M3 br{{{0.8951, 0.2664, -0.1614}, {-0.7502, 1.7135, 0.0367}, {0.0389, -0.0685, 1.0296}}};
    const auto s = xyz(d65[0], d65[1]), d = xyz(aces_white[0], aces_white[1]);
    M3 scale{};
    for (int r = 0; r < 3; ++r) {
        const double bs = br[r][0] * s[0] + br[r][1] * s[1] + br[r][2] * s[2];
        const double bd = br[r][0] * d[0] + br[r][1] * d[1] + br[r][2] * d[2];
        scale[r][r] = bd / bs;
    }
    return mul(inverse(ap1), mul(mul(inverse(br), mul(scale, br)), r709));
}

double srgb_decode(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

// The 24 ColorChecker patches in 8-bit sRGB (X-Rite's published values).
const int checker[24][3] = {{115, 82, 68},   {194, 150, 130}, {98, 122, 157},  {87, 108, 67},   {133, 128, 177},
                            {103, 189, 170}, {214, 126, 44},  {80, 91, 166},   {193, 90, 99},   {94, 60, 108},
                            {157, 188, 64},  {224, 163, 46},  {56, 61, 150},   {70, 148, 73},   {175, 54, 60},
                            {231, 199, 31},  {187, 86, 149},  {8, 133, 161},   {243, 243, 242}, {200, 200, 200},
                            {160, 160, 160}, {122, 122, 121}, {85, 85, 85},    {52, 52, 52}};

}  // namespace

TEST_CASE("ocio: sRGB texture to ACEScg on the ColorChecker matches the ACES matrices", "[ocio]") {
    if (!ColorConfig::available()) return;  // the case below checks that build
    const auto cfg = ColorConfig::open(config_path);
    const M3 m = rec709_to_acescg();
    std::vector<float> px;
    for (const auto& p : checker)
        for (int c = 0; c < 3; ++c) px.push_back(float(p[c] / 255.0));
    cfg->convert("sRGB - Texture", "ACEScg", px.data(), 24, 3);
    double worst = 0;
    for (int i = 0; i < 24; ++i) {
        double lin[3];
        for (int c = 0; c < 3; ++c) lin[c] = srgb_decode(checker[i][c] / 255.0);
        for (int r = 0; r < 3; ++r) {
            const double want = m[r][0] * lin[0] + m[r][1] * lin[1] + m[r][2] * lin[2];
            worst = std::max(worst, std::abs(double(px[std::size_t(i) * 3 + r]) - want));
        }
    }
    INFO("largest difference " << worst);
    CHECK(worst < 1e-5);
}

TEST_CASE("ocio: round trips stay within float rounding", "[ocio]") {
    if (!ColorConfig::available()) return;
    const auto cfg = ColorConfig::open(config_path);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<float> px(4 * 1000);
    for (float& v : px) v = u(rng);
    const std::vector<std::array<std::string, 2>> pairs = {
        {"sRGB - Texture", "ACEScg"}, {"ACEScg", "ACES2065-1"}, {"Linear Rec.709 (sRGB)", "ACEScg"}};
    for (const auto& [a, b] : pairs) {
        std::vector<float> t = px;
        cfg->convert(a, b, t.data(), 1000, 4);
        cfg->convert(b, a, t.data(), 1000, 4);
        double worst = 0;
        for (std::size_t i = 0; i < px.size(); ++i) worst = std::max(worst, double(std::abs(t[i] - px[i])));
        INFO(a << " -> " << b << " -> " << a << ": " << worst);
        CHECK(worst < 4e-6);
        for (std::size_t i = 3; i < px.size(); i += 4) CHECK(t[i] == px[i]);  // alpha untouched
    }
}

TEST_CASE("ocio: names aliases and roles resolve and unknown names list close ones", "[ocio]") {
    if (!ColorConfig::available()) return;
    const auto cfg = ColorConfig::open(config_path);
    CHECK(cfg->resolve("ACEScg") == "ACEScg");
    CHECK(cfg->resolve("acescg") == "ACEScg");
    CHECK(cfg->resolve("srgb_tx") == "sRGB - Texture");
    CHECK(cfg->resolve("scene_linear") == "ACEScg");
    CHECK(cfg->resolve("data") == "Raw");
    CHECK(cfg->scene_linear() == "ACEScg");
    CHECK(cfg->is_data("Raw"));
    CHECK_FALSE(cfg->is_data("ACEScg"));
    CHECK(cfg->is_linear("ACES2065-1"));
    CHECK_FALSE(cfg->is_linear("sRGB - Texture"));
    try {
        cfg->resolve("ACEScgg");
        FAIL("an unknown name resolved");
    } catch (const UsageError& e) {
        const std::string m = e.what();
        CHECK(m.find(config_path) != std::string::npos);
        CHECK(m.find("close: 'ACEScg'") != std::string::npos);
    }
    std::vector<float> px = {0.5f, 0.5f, 0.5f};
    CHECK_THROWS_AS(cfg->convert("Raw", "ACEScg", px.data(), 1, 3), UsageError);
}

TEST_CASE("ocio: a missing or broken config is one error naming the file", "[ocio]") {
    if (!ColorConfig::available()) return;
    const auto dir = test::temp_dir("ocio_broken");
    const std::string broken = (dir / "broken.ocio").string();
    std::ofstream(broken) << "ocio_profile_version: 2\ncolorspaces:\n"
                             "  - !<ColorSpace> {name: a, to_scene_reference: !<MatrixTransform> {matrix: [1]}}\n";
    for (const std::string& f : {broken, (dir / "absent.ocio").string()}) {
        try {
            ColorConfig::open(f);
            FAIL("opened " << f);
        } catch (const Error& e) {
            CHECK(std::string(e.what()).find(f) != std::string::npos);
        }
    }
    test::ScopedEnv no_env("OCIO", nullptr);
    CHECK_THROWS_AS(ColorConfig::open(""), UsageError);
    test::ScopedEnv env("OCIO", config_path.c_str());
    CHECK(ColorConfig::open("")->path() == config_path);
}

TEST_CASE("ocio: images go to scene_linear float and back to the same 8-bit codes", "[ocio]") {
    if (!ColorConfig::available()) return;
    const auto cfg = ColorConfig::open(config_path);
    Image img(16, 16, 4, DataType::uint8);
    img.spec().alpha_channel = 3;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x)
            for (int c = 0; c < 4; ++c) img.set(x, y, c, float((x * 16 + y + c * 37) % 256) / 255.f);
    const ColorConversion cc{cfg, "sRGB - Texture", "sRGB - Texture"};
    Image lin = to_working(cc, img);
    CHECK(lin.storage() == DataType::float32);
    CHECK(lin.spec().colorspace == ColorSpace::linear);
    float px[3] = {img.get(3, 5, 0), img.get(3, 5, 1), img.get(3, 5, 2)};
    cfg->convert("sRGB - Texture", "ACEScg", px, 1, 3);
    CHECK(lin.get(3, 5, 1) == px[1]);
    CHECK(lin.get(3, 5, 3) == img.get(3, 5, 3));
    from_working(cc, lin, DataType::uint8);
    CHECK(test::same_pixels(lin, img));
    CHECK(lin.spec().metadata.at("parvo:colorspace") == "sRGB - Texture");
    CHECK(lin.spec().colorspace == ColorSpace::raw);  // encoded, not linear
    Image grey(4, 1, 1, DataType::float32);
    for (int x = 0; x < 4; ++x) grey.set(x, 0, 0, 0.25f * float(x));
    Image g = to_working(cc, grey);
    CHECK(std::abs(g.get(2, 0, 0) - std::pow((0.5 + 0.055) / 1.055, 2.4)) < 1e-6);  // neutral stays neutral
    const ColorConversion data{cfg, "Raw", "Raw"};
    Image d = to_working(data, img);
    CHECK(test::same_pixels(d, img));
    CHECK(d.spec().colorspace == ColorSpace::raw);
}

TEST_CASE("ocio: a build without OpenColorIO says so", "[ocio]") {
    if (ColorConfig::available()) return;  // the cases above check that build
    try {
        ColorConfig::open(config_path);
        FAIL("opened a config without OpenColorIO");
    } catch (const UsageError& e) {
        CHECK(std::string(e.what()).find("without OpenColorIO") != std::string::npos);
    }
}
