#include <parvo/bake.h>
#include <parvo/color.h>
#include <parvo/io.h>
#include <parvo/ramp.h>
#include <parvo/solid.h>
#include <parvo/volume.h>

#include "test_util.h"

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <vector>

using namespace parvo;

namespace {

// Fraction of the (non-DC) energy of an n×n grid of samples that lies outside the band a
// `keep`×`keep` grid of the same region can hold (|kx| or |ky| above keep/2 cycles).
double energy_above(const std::vector<float>& v, int n, int keep) {
    const std::size_t N = std::size_t(n);
    std::vector<std::complex<double>> a(v.begin(), v.end()), tw(N);
    double mean = 0;
    for (float f : v) mean += f;
    mean /= double(v.size());
    for (auto& c : a) c -= mean;
    for (int k = 0; k < n; ++k) tw[std::size_t(k)] = std::polar(1.0, -2 * M_PI * k / n);
    std::vector<std::complex<double>> line(N), out(N);
    for (int pass = 0; pass < 2; ++pass)
        for (int r = 0; r < n; ++r) {
            for (int i = 0; i < n; ++i) line[std::size_t(i)] = pass ? a[std::size_t(i) * n + r] : a[std::size_t(r) * n + i];
            for (int k = 0; k < n; ++k) {
                std::complex<double> s = 0;
                for (int i = 0; i < n; ++i) s += line[std::size_t(i)] * tw[std::size_t((std::size_t(k) * i) % n)];
                out[std::size_t(k)] = s;
            }
            for (int i = 0; i < n; ++i) (pass ? a[std::size_t(i) * n + r] : a[std::size_t(r) * n + i]) = out[std::size_t(i)];
        }
    double total = 0, above = 0;
    for (int ky = 0; ky < n; ++ky)
        for (int kx = 0; kx < n; ++kx) {
            const int fx = std::min(kx, n - kx), fy = std::min(ky, n - ky);
            const double e = std::norm(a[std::size_t(ky) * n + kx]);
            total += e;
            if (fx > keep / 2 || fy > keep / 2) above += e;
        }
    return above / total;
}

// The pattern on an n×n grid of [0,1]² at z, band-limited to `footprint`.
std::vector<float> grid(const SolidSampler& s, int n, double footprint, double z = 0.37) {
    const std::size_t N = std::size_t(n);
    std::vector<float> v(N * N);
    std::vector<double> x(N), y(N), zz(N, z);
    for (int r = 0; r < n; ++r) {
        for (int i = 0; i < n; ++i) x[std::size_t(i)] = (i + 0.5) / n, y[std::size_t(i)] = (r + 0.5) / n;
        s.values(x.data(), y.data(), zz.data(), std::size_t(n), footprint, v.data() + std::size_t(r) * n);
    }
    return v;
}

Solid fbm(int octaves) {
    Solid s;
    s.pattern = Pattern::fbm;
    s.frequency = 4;
    s.octaves = octaves;
    s.seed = 3;
    return s;
}

}  // namespace

TEST_CASE("a 64² bake leaves out the octaves a 4096² bake keeps", "[solid][bandlimit]") {
    Solid s = fbm(8);
    const SolidSampler m(s);
    CHECK(m.bands(1.0 / 4096).used == 8);
    CHECK(m.bands(1.0 / 4096).below_nyquist == 8);
    CHECK(m.bands(1.0 / 64).used == 3);
    BakeOptions o;
    o.width = o.height = 64;
    BakeReport r;
    bake_image(s, Surface{}, o, &r);
    CHECK(r.octaves_max == 3);
    CHECK(r.octaves_min == 3);
    CHECK(r.bands.requested == 8);
    CHECK(r.error.max_abs < 1e-5);
    // --no-clamp keeps all eight.
    s.clamp = false;
    bake_image(s, Surface{}, o, &r);
    CHECK(r.octaves_max == 8);
    // Automatic: as many as the grid holds.
    s.clamp = true;
    s.octaves = 0;
    bake_image(s, Surface{}, o, &r);
    CHECK(r.octaves_max == 3);
    CHECK(SolidSampler(s).bands(1.0 / 4096).used == 9);
}

TEST_CASE("the band-limited 64² pattern has almost no energy above the 64² Nyquist", "[solid][bandlimit]") {
    // Sampled 4× finer than the bake it is limited for, so energy above its Nyquist shows up;
    // tiled over the unit square so the DFT sees no seam.
    const int n = 256, keep = 64;
    for (NoiseType t : {NoiseType::gradient, NoiseType::tricubic, NoiseType::trilinear}) {
        Solid s = fbm(8);
        s.noise = t;
        s.tile.size = {1, 1, 0};
        const double limited = energy_above(grid(SolidSampler(s), n, 1.0 / keep), n, keep);
        s.clamp = false;
        const double full = energy_above(grid(SolidSampler(s), n, 1.0 / keep), n, keep);
        INFO(to_string(t) << ": energy above Nyquist " << limited << " band-limited, " << full << " all octaves");
        CHECK(limited < (t == NoiseType::trilinear ? 2e-3 : 5e-4));
        CHECK(full > 5e-4);
        CHECK(full > 8 * limited);
    }
}

TEST_CASE("sin_turns matches sin(2πt) to 1e-15", "[solid]") {
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> u(-3, 3);
    double worst = 0;
    for (int i = 0; i < 100000; ++i) {
        const double t = u(rng);
        const long double ref = sinl(2 * 3.14159265358979323846264338327950288L * (long double)t);
        worst = std::max(worst, double(fabsl(sin_turns(t) - ref)));
    }
    CHECK(worst < 1e-15);
    CHECK(sin_turns(0) == 0.0);
    CHECK(sin_turns(0.25) == Approx(1.0).margin(1e-15));
    CHECK(cos_turns(0.5) == Approx(-1.0).margin(1e-15));
    CHECK(std::isnan(sin_turns(std::numeric_limits<double>::infinity())));
}

TEST_CASE("marble and wood follow their formulas", "[solid]") {
    Solid s;
    s.pattern = Pattern::marble;
    s.stripes = 3;
    s.amplitude = 0;  // no turbulence: plain stripes across the axis
    s.axis = {0, 2, 0};
    const SolidSampler m(s);
    for (double y : {0.0, 0.1, 0.37, -5.2})
        CHECK(m.value({0.3, y, 0.9}, 0) == Approx(0.5 + 0.5 * std::sin(2 * M_PI * 3 * y)).margin(1e-7));
    // With turbulence: the lecture's sin(f·(x + A·turb)), turb = Σ|n(f_i p)|·gain^i.
    s.amplitude = 0.4;
    s.axis = {1, 0, 0};
    const SolidSampler m2(s);
    const Vec3 p{0.21, 0.73, 0.5};
    double turb = 0;
    for (const auto& o : m2.plan())
        turb += o.amp * std::fabs(noise_reference(s.noise, o.lattice, p.x * o.f[0] + o.offset[0],
                                                   p.y * o.f[1] + o.offset[1], p.z * o.f[2] + o.offset[2]));
    CHECK(m2.reference(p, 0) == Approx(0.5 + 0.5 * std::sin(2 * M_PI * 3 * (p.x + 0.4 * turb))).margin(1e-12));
    CHECK(m2.value(p, 0) == Approx(m2.reference(p, 0)).margin(2e-6));

    Solid w;
    w.pattern = Pattern::wood;
    w.stripes = 5;
    w.amplitude = 0;
    w.axis = {0, 0, 1};
    w.center = {0.5, 0.5, 0};
    const SolidSampler wood(w);
    for (double r : {0.05, 0.1, 0.33}) {
        CHECK(wood.value({0.5 + r, 0.5, 7}, 0) == Approx(0.5 + 0.5 * std::sin(2 * M_PI * 5 * r)).margin(1e-7));
        CHECK(wood.value({0.5, 0.5 - r, -3}, 0) == Approx(0.5 + 0.5 * std::sin(2 * M_PI * 5 * r)).margin(1e-7));
    }
}

TEST_CASE("dropped turbulence octaves keep their mean - band-limiting is continuous", "[solid][bandlimit]") {
    Solid s;
    s.pattern = Pattern::turbulence;
    s.octaves = 6;
    const SolidSampler t(s);
    // A footprint wider than every octave: only the means remain, which average to E|n|.
    CHECK(t.value({0.3, 0.2, 0.1}, 10.0) == Approx(noise_range(s.noise).mean_abs).margin(1e-6));
    CHECK(t.bands(10.0).used == 0);
    // Brightness is kept when octaves drop out: the mean over a region hardly moves.
    auto mean_at = [&](double fp) {
        double m = 0;
        for (int i = 0; i < 4000; ++i) m += t.value({i * 0.0137, i * 0.0071, 0.5}, fp);
        return m / 4000;
    };
    CHECK(mean_at(1.0 / 1024) == Approx(mean_at(1.0 / 16)).epsilon(0.05));
    // No popping: values change continuously with the footprint.
    const Vec3 p{0.4, 0.6, 0.2};
    for (double fp = 1.0 / 512; fp < 0.5; fp *= 1.05)
        CHECK(std::fabs(t.value(p, fp) - t.value(p, fp * 1.0001)) < 1e-3);
}

TEST_CASE("tiled solids repeat with the tile - tileable bakes wrap seamlessly", "[solid]") {
    for (Pattern pat : {Pattern::noise, Pattern::fbm, Pattern::turbulence, Pattern::marble}) {
        Solid s;
        s.pattern = pat;
        s.frequency = 3.3;  // rounded to whole cells per tile
        s.stripes = 1.7;
        s.lacunarity = 2.1;
        s.octaves = 5;
        s.tile = {{0.1, -0.2, 0}, {2.0, 1.5, 0}};
        const SolidSampler m(s);
        std::mt19937_64 rng(4);
        std::uniform_real_distribution<double> u(-3, 3);
        for (int i = 0; i < 200; ++i) {
            const Vec3 p{u(rng), u(rng), u(rng)};
            CHECK(m.value(p, 0) == Approx(m.value(p + Vec3{2.0, 0, 0}, 0)).margin(1e-5));
            CHECK(m.value(p, 0) == Approx(m.value(p + Vec3{0, -3.0, 0}, 0)).margin(1e-5));
        }
    }
    Solid w;
    w.pattern = Pattern::wood;
    w.tile.size = {1, 1, 0};
    CHECK_THROWS_AS(SolidSampler(w), UsageError);
    Surface tilted;
    tilted.u_axis = {1, 1, 0};
    CHECK_THROWS_AS(bake_tile(tilted), UsageError);
    // A tileable 96×64 bake: the column after the last equals the first.
    Solid s;
    s.pattern = Pattern::marble;
    Surface plane;
    plane.u_axis = {1.5, 0, 0};
    BakeOptions o;
    o.width = 96, o.height = 64, o.tileable = true, o.type = DataType::float32;
    const Image img = bake_image(s, plane, o);
    Solid tiled = s;
    tiled.tile = bake_tile(plane);
    const SolidSampler m(tiled);
    for (int y = 0; y < 64; y += 7) {
        const double v = (y + 0.5) / 64;
        CHECK(img.get(0, y, 0) == Approx(m.value({1.5 * (96.5 / 96), v, 0}, 1.5 / 96)).margin(1e-5));
    }
}

TEST_CASE("bakes are bit-identical across thread counts and SIMD paths", "[solid]") {
    Solid s;
    s.pattern = Pattern::marble;
    s.octaves = 6;
    BakeOptions o;
    o.width = 160, o.height = 120;
    o.ramp = parse_ramp("marble");
    Surface sphere;
    sphere.kind = SurfaceKind::sphere;
    std::vector<unsigned char> first;
    for (int threads : {1, 2, 4}) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
        for (bool simd : {true, false}) {
            noise_simd(simd);
            const Image img = bake_image(s, sphere, o);
            std::vector<unsigned char> bytes(static_cast<const unsigned char*>(img.raw()),
                                             static_cast<const unsigned char*>(img.raw()) + img.bytes());
            if (first.empty()) first = bytes;
            CHECK(bytes == first);
        }
    }
    noise_simd(true);
}

TEST_CASE("carving through a sphere, cylinder and surface of revolution", "[solid][bake]") {
    Solid s;
    s.pattern = Pattern::fbm;
    s.octaves = 3;
    BakeOptions o;
    o.width = 128, o.height = 64, o.type = DataType::float32;
    for (SurfaceKind k : {SurfaceKind::sphere, SurfaceKind::cylinder, SurfaceKind::revolution}) {
        Surface surf;
        surf.kind = k;
        surf.profile = {0.2, 0.45, 0.5, 0.3, 0.25};
        BakeReport r;
        const Image img = bake_image(s, surf, o, &r);
        INFO(to_string(k));
        CHECK(r.error.max_abs < 1e-5);
        CHECK(r.samples == 128u * 64u);
        // The u seam closes: the first and last columns are 3D neighbours.
        double seam = 0, inner = 0;
        for (int y = 8; y < 56; ++y) {
            seam += std::fabs(img.get(0, y, 0) - img.get(127, y, 0));
            inner += std::fabs(img.get(60, y, 0) - img.get(61, y, 0));
        }
        CHECK(seam < 2 * inner + 1e-3);
        // Texels map onto the surface: check one position directly.
        SurfaceMap map(surf, 128, 64);
        std::vector<double> x(128), y(128), z(128), f(128);
        std::vector<unsigned char> c(128);
        map.row(32, x.data(), y.data(), z.data(), f.data(), c.data());
        const double radius = std::hypot(x[5] - surf.center.x, z[5] - surf.center.z);
        if (k == SurfaceKind::cylinder) CHECK(radius == Approx(0.5));
        if (k == SurfaceKind::sphere) CHECK(std::hypot(radius, y[5]) == Approx(0.5));
        CHECK(img.get(5, 32, 0) == Approx(SolidSampler(s).value({x[5], y[5], z[5]}, f[5])).margin(1e-6));
    }
}

TEST_CASE("an OBJ mesh carves like its UV layout says - padding and alpha", "[solid][bake]") {
    const auto dir = test::temp_dir("solid_mesh");
    const std::string obj = (dir / "quad.obj").string();
    {
        std::ofstream f(obj);
        // The unit square z = 0.3 with UVs = (x, y); a second, half-size triangle elsewhere.
        f << "v 0 0 0.3\nv 1 0 0.3\nv 1 1 0.3\nv 0 1 0.3\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
             "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\nf 1 2 3\n";
    }
    const Mesh mesh = read_obj(obj);
    CHECK(mesh.triangles.size() == 2);
    CHECK(mesh.faces_without_uv == 1);
    Solid s;
    s.pattern = Pattern::turbulence;
    BakeOptions o;
    o.width = o.height = 48;
    o.type = DataType::float32;
    Surface m;
    m.kind = SurfaceKind::mesh;
    m.mesh = &mesh;
    BakeReport r;
    const Image a = bake_image(s, m, o, &r);
    CHECK(a.channels() == 2);  // Y + alpha
    CHECK(r.coverage == 1.0);
    // The same as the plane slice z = 0.3 with v up (OBJ) = rows down flipped.
    Surface plane;
    plane.origin = {0, 1, 0.3};
    plane.v_axis = {0, -1, 0};
    const Image b = bake_image(s, plane, o);
    double worst = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x) worst = std::max(worst, double(std::fabs(a.get(x, y, 0) - b.get(x, y, 0))));
    CHECK(worst < 1e-5);
    // Half the square: coverage is half plus the padding band; outside is transparent black.
    Mesh half = mesh;
    half.triangles.resize(1);
    m.mesh = &half;
    m.padding = 2;
    const Image c = bake_image(s, m, o, &r);
    CHECK(r.coverage > 0.5);
    CHECK(r.coverage < 0.65);
    CHECK(c.get(2, 2, 1) == 0.0f);    // top-left: outside triangle (0,0)-(1,0)-(1,1) in UV
    CHECK(c.get(45, 45, 1) == 1.0f);  // bottom-right: inside
    CHECK(c.get(2, 2, 0) == 0.0f);
    CHECK_THROWS_AS(read_obj((dir / "missing.obj").string()), Error);
}

TEST_CASE("volumes: OpenVDB written, read back through OpenImageIO - image stacks", "[solid][bake][oiio]") {
    const auto dir = test::temp_dir("solid_volume");
    Solid s;
    s.pattern = Pattern::marble;
    Box box;
    box.origin = {-0.5, 0, 0.25};
    box.size = {1, 0.5, 0.75};
    box.nx = 12, box.ny = 6, box.nz = 9;
    BakeOptions o;
    BakeReport r;
    const Volume v = bake_volume(s, box, o, &r);
    CHECK(r.samples == 12u * 6u * 9u);
    CHECK(r.error.max_abs < 1e-5);
    CHECK(v.at(3, 2, 1)[0] == Approx(SolidSampler(s).value({-0.5 + 3.5 / 12, 2.5 / 12, 0.25 + 1.5 / 12}, 1.0 / 12)).margin(1e-6));
    for (const std::string grid : {"", "marble"}) {
        const std::string path = (dir / "m.vdb").string();
        write_vdb(path, v, grid);
        const Volume back = read_vdb(path);
        REQUIRE(back.nx == 12);
        REQUIRE(back.ny == 6);
        REQUIRE(back.nz == 9);
        CHECK(back.data == v.data);
        CHECK(back.voxel.x == Approx(1.0 / 12));
        CHECK(back.voxel.z == Approx(0.75 / 9));
        CHECK(back.origin.x == Approx(-0.5));
        CHECK(back.origin.z == Approx(0.25));
    }
    o.ramp = parse_ramp("marble");
    const Volume c = bake_volume(s, box, o);
    write_vdb((dir / "c.vdb").string(), c);
    const Volume cb = read_vdb((dir / "c.vdb").string());
    CHECK(cb.channels == 3);
    CHECK(cb.data == c.data);
    CHECK(cb.colorspace == ColorSpace::linear);
    const auto files = write_slices((dir / "s_%03d.png").string(), c, DataType::uint8);
    REQUIRE(files.size() == 9);
    CHECK(files[4] == (dir / "s_004.png").string());
    const Image sl = read_image(files[4]);
    CHECK(sl.width() == 12);
    CHECK(sl.height() == 6);
    CHECK(sl.get(3, 2, 0) == Approx(linear_to_srgb(c.at(3, 2, 4)[0])).margin(0.5 / 255 + 1e-6));
    CHECK_THROWS_AS(slice_path("no-field.png", 1), UsageError);
    CHECK_THROWS_AS(slice_path("a%d_%d.png", 1), UsageError);
    CHECK_THROWS_AS(slice_path("a%s.png", 1), UsageError);
    CHECK(slice_path("100%%_%02d.png", 3) == "100%_03.png");
}

TEST_CASE("bad solid options are usage errors", "[solid]") {
    auto bad = [](auto change) {
        Solid s;
        change(s);
        CHECK_THROWS_AS(SolidSampler(s), UsageError);
    };
    bad([](Solid& s) { s.frequency = 0; });
    bad([](Solid& s) { s.frequency = std::numeric_limits<double>::quiet_NaN(); });
    bad([](Solid& s) { s.lacunarity = 1; });
    bad([](Solid& s) { s.gain = -1; });
    bad([](Solid& s) { s.octaves = 33; });
    bad([](Solid& s) { s.octaves = 0, s.clamp = false; });
    bad([](Solid& s) { s.axis = {0, 0, 0}; });
    bad([](Solid& s) { s.frequency = 1e9, s.octaves = 20; });
    Solid ok;
    ok.octaves = 0;
    ok.frequency = 1e6;  // auto: the plan stops before 2^40 cells per unit
    CHECK(SolidSampler(ok).octaves() < kMaxOctaves);
    Surface rev;
    rev.kind = SurfaceKind::revolution;
    CHECK_THROWS_AS(SurfaceMap(rev, 8, 8), UsageError);
    CHECK_THROWS_AS(SurfaceMap(Surface{}, 0, 8), UsageError);
}
