// Bump, normal and displacement mapping in the renderer.
#include <catch2/catch.hpp>

#include <parvo/compare.h>
#include <parvo/render.h>

#include <cmath>
#include <numbers>

using namespace parvo;

namespace {

constexpr double kPi = std::numbers::pi;

// Heights h(x, y) on a w×h raw float image, texel centres.
template <class F>
Image height_image(int w, int h, F f) {
    Image img(w, h, 1, DataType::float32);
    img.spec().colorspace = ColorSpace::raw;
    img.spec().metadata["wrapmodes"] = "periodic,periodic";
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.row<float>(y)[x] = float(f((x + 0.5) / w, (y + 0.5) / h));
    return img;
}

// Bumps that repeat 8 times across the texture, heights 0..1.
double egg_crate(double u, double v) { return 0.5 + 0.5 * std::sin(2 * kPi * 8 * u) * std::sin(2 * kPi * 8 * v); }

std::vector<char> coverage(const GBuffer& g) {
    std::vector<char> m(g.px.size());
    for (std::size_t i = 0; i < m.size(); ++i) m[i] = g.px[i].w > 0;
    return m;
}

double angle_deg(const Vec3& a, const Vec3& b) {
    return std::atan2(length(cross(a, b)), dot(a, b)) * 180 / kPi;
}

}  // namespace

TEST_CASE("bump mapping keeps the silhouette, displacement moves it", "[bump]") {
    const Texture slopes = bump_texture(height_image(64, 64, egg_crate));
    for (Shape shape : {Shape::sphere, Shape::cylinder, Shape::vase}) {
        SceneOptions so;
        so.shape = shape;
        so.angle = 20;
        so.distance = shape == Shape::sphere ? 3 : 5;
        so.material.bump.scale = 0.05;
        const Scene plain = make_scene(so);
        const GBuffer g = rasterize_scene(plain, 96, 72);
        const Image smooth = render(plain, 96, 72, {}, {});
        Maps bumped;
        bumped.bump = &slopes;
        const Image bumpy = render(plain, 96, 72, bumped, {});
        // Same pixels are background, and bumps changed the shading inside.
        std::size_t covered = 0, changed = 0, silhouette_differs = 0;
        for (int y = 0; y < 72; ++y)
            for (int x = 0; x < 96; ++x) {
                float a[3], b[3];
                for (int c = 0; c < 3; ++c) a[c] = smooth.get(x, y, c), b[c] = bumpy.get(x, y, c);
                const bool bg_a = a[0] == float(so.background.x) && a[2] == float(so.background.z);
                const bool bg_b = b[0] == float(so.background.x) && b[2] == float(so.background.z);
                silhouette_differs += bg_a != bg_b;
                covered += g.at(x, y).w > 0;
                changed += std::fabs(a[0] - b[0]) > 1e-3f;
            }
        CHECK(silhouette_differs == 0);
        CHECK(changed > covered / 3);

        so.displace.scale = 0.15;
        so.displace.tessellation = 192;
        const Scene moved = make_scene(so, &slopes);
        const std::vector<char> m0 = coverage(g), m1 = coverage(rasterize_scene(moved, 96, 72));
        std::size_t grew = 0, shrank = 0;
        for (std::size_t i = 0; i < m0.size(); ++i) grew += m1[i] && !m0[i], shrank += m0[i] && !m1[i];
        INFO(to_string(shape));
        CHECK(grew > 20);      // heights ≥ 0 push the outline outwards
        CHECK(shrank <= grew / 10);
        for (const MeshVertex& v : moved.vertices) REQUIRE(std::fabs(length(v.n) - 1) < 1e-9);
    }
}

TEST_CASE("bump normals of a Gaussian bump match the analytic surface normal", "[bump]") {
    // h = exp(−d²/2σ²) around uv (0, 0) (periodic), on a plane facing the camera.
    const double sigma = 0.08, scale = 0.6, tiles = 0.1;
    auto bump = [&](double u, double v) {
        const double du = u - std::round(u), dv = v - std::round(v);
        return std::exp(-(du * du + dv * dv) / (2 * sigma * sigma));
    };
    const Texture slopes = bump_texture(height_image(128, 128, bump));
    SceneOptions so;
    so.angle = 0;
    so.tiles = tiles;
    so.material.bump.scale = scale;
    const Scene scene = make_scene(so);
    const GBuffer g = rasterize_scene(scene, 128, 96);
    Maps maps;
    maps.bump = &slopes;
    const std::vector<Vec3> n = shading_normals(g, scene, maps, {});
    const Vec3 n0{0, 0, -1}, e1{1, 0, 0}, e2{0, 1, 0};
    double worst = 0, steepest = 0;
    for (std::size_t i = 0; i < g.px.size(); ++i) {
        const GSample& p = g.px[i];
        REQUIRE(p.w > 0);
        const double du = p.u - std::round(p.u), dv = p.v - std::round(p.v), h = bump(p.u, p.v);
        const double hu = -h * du / (sigma * sigma), hv = -h * dv / (sigma * sigma);
        // World slopes: x = u / tiles, up = −v / tiles.
        const Vec3 exact = normalize(n0 - (e1 * hu - e2 * hv) * (scale * tiles));
        worst = std::max(worst, angle_deg(n[i], exact));
        steepest = std::max(steepest, angle_deg(n0, exact));
    }
    INFO("steepest tilt " << steepest << "°, worst error " << worst << "°");
    CHECK(steepest > 20);  // a real bump
    CHECK(worst < 0.3);
}

TEST_CASE("Blinn's formula is exact for a height field over a plane, either orientation", "[bump]") {
    const Vec3 pu{2, 0, 0}, pv{0, 0, 3};  // pu × pv = (0, −6, 0)
    const Vec3 up{0, 1, 0};
    const Vec3 a = normalize(bump_normal(up, pu, pv, 0.5, -0.25));
    // Height F along +y over (x, z) = (2u, 3v): ∂F/∂x = 0.25, ∂F/∂z = −1/12; n ∝ (−Fx, 1, −Fz).
    CHECK(angle_deg(a, normalize(Vec3{-0.25, 1, 1.0 / 12})) < 1e-9);
    CHECK(angle_deg(normalize(bump_normal(up, pv, pu, -0.25, 0.5)), a) < 1e-9);  // swapped roles
    const Vec3 pole = bump_normal(up, {0, 0, 0}, pv, 1, 1);  // a pole: dP/du vanishes
    CHECK(std::isfinite(pole.x));
    CHECK(std::isfinite(pole.y));
    CHECK(std::isfinite(pole.z));
}

TEST_CASE("specular filtering: Toksvig and vMF exponents from the average normal's length", "[bump]") {
    CHECK(filtered_shininess(64, 1, SpecularFilter::toksvig).shininess == 64);
    CHECK(filtered_shininess(64, 0.9, SpecularFilter::none).shininess == 64);
    const double r = 0.95, s = 4 * 64;
    const Lobe t = filtered_shininess(64, r, SpecularFilter::toksvig);
    CHECK(t.shininess == Approx(64 * r / (r + s * (1 - r))));
    CHECK(t.ks_scale == Approx((1 + t.shininess) / 65));
    const double k = (3 * r - r * r * r) / (1 - r * r);
    CHECK(filtered_shininess(64, r, SpecularFilter::vmf).shininess == Approx(64 * k / (k + s)));
    for (NormalRoughness m : {NormalRoughness::toksvig, NormalRoughness::vmf, NormalRoughness::length})
        for (double x : {0.0, 0.3, 0.9, 0.999})
            CHECK(length_from_roughness(roughness_from_length(x, m, 32), m, 32) == Approx(x).margin(1e-9));
}

TEST_CASE("normal-map roughness from the pyramid reduces specular sparkle on a receding plane", "[bump]") {
    NormalOptions no;
    no.encoding = NormalEncoding::float32;
    no.scale = 8;
    const Image normals = height_to_normal(height_image(64, 64, egg_crate), no).image;
    const NormalMap nm = normal_map(normals);
    SceneOptions so;
    so.angle = 70;
    so.tiles = 2;
    so.material.kd = {0.05, 0.05, 0.05};
    so.material.ka = 0;
    so.material.ks = 1;
    so.material.shininess = 64;
    so.lights = {Light{{0, 30, 60}, {1, 1, 1}}};  // its mirror image lies ~12° above the view axis
    Maps maps;
    maps.normal = &nm;
    CompareOptions co;
    co.methods = {Method::trilinear};
    co.reference.strata = 8;
    co.repeat = 1;
    co.sweep_frames = 4;
    co.sweep_step = 0.5;
    co.sweep_strata = 8;
    double popping[3], rmse[3];
    const SpecularFilter filters[3] = {SpecularFilter::none, SpecularFilter::toksvig, SpecularFilter::vmf};
    for (int k = 0; k < 3; ++k) {
        so.material.bump.specular = filters[k];
        const Comparison c = compare_methods(so, 128, 96, maps, co);
        popping[k] = c.methods[0].popping, rmse[k] = c.methods[0].error.rmse;
    }
    INFO("popping plain " << popping[0] << ", toksvig " << popping[1] << ", vmf " << popping[2] << "; rmse plain "
                          << rmse[0] << ", toksvig " << rmse[1] << ", vmf " << rmse[2]);
    CHECK(popping[1] < 0.5 * popping[0]);
    CHECK(rmse[1] < 0.5 * rmse[0]);
    CHECK(popping[2] < 0.5 * popping[0]);
    CHECK(rmse[2] < 0.5 * rmse[0]);
}
