// Known answers for the promise "the same bits on every build": hashes of filtered levels, tables,
// normals, half conversions and encoded files for fixed small inputs. The constants were taken on
// x86-64 and the same test passes on arm64 (scripts/test --cross arm64 runs it under qemu); a
// change here changes users' files. Noise and solid textures have theirs in noise_test.cpp and
// solid_test.cpp. Each case also runs with PARVO_NO_SIMD (the scalar loops) in ctest.
#include <parvo/io.h>
#include <parvo/normal.h>
#include <parvo/pyramid.h>
#include <parvo/sat.h>
#include <parvo/texfile.h>

#include "test_util.h"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

using namespace parvo;

namespace {

// FNV-1a over bytes.
std::uint64_t fnv(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

std::uint64_t fnv_pyramid(const Pyramid& p) {
    std::uint64_t h = 1469598103934665603ull;
    for (const Image& l : p.levels) h = fnv(l.raw(), l.bytes(), h);
    return h;
}

// A file's bytes (parvo's writers stamp no time, so they are the same every run).
std::uint64_t fnv_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    REQUIRE(!bytes.empty());
    return fnv(bytes.data(), bytes.size());
}

// A random image with a DateTime, as users' files often carry one (it is written through).
Image stamped(int w, int h, int c, DataType t, unsigned seed) {
    Image img = test::random_image(w, h, c, t, seed);
    img.spec().metadata["DateTime"] = "2026:12:24 12:00:00";
    return img;
}

// Heights with slopes, ridges and flat runs (not only noise: the normal kernels' big-slope path).
Image heights(int w, int h) {
    Image img(w, h, 1, DataType::float32);
    Image r = test::random_image(w, h, 1, DataType::float32, 5);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.row<float>(y)[x] = float((x * 7 + y * 3) % 23) / 23.f + 0.05f * r.row<float>(y)[x];
    return img;
}

}  // namespace

TEST_CASE("fingerprints: every filter's MIP levels (float, 8-bit, half)", "[fingerprint]") {
    const std::uint64_t expected[3][7] = {
        {16174616431267951330ull, 7414183482119779344ull, 4683273101502154493ull, 13676715539535449835ull, 2814947436494070745ull, 1987795446532785367ull, 4726468703859419509ull},
        {11675891759673561263ull, 14574821272721714356ull, 18412452726523971486ull, 17134208643574555824ull, 17964641314794237953ull, 11683901054161599310ull, 6625827539286948450ull},
        {12008104907003045057ull, 1517578179735732723ull, 1560942966265387661ull, 12787378319343130050ull, 1962686626551413633ull, 16916197495634397944ull, 10341562778494204657ull},
    };
    const DataType types[3] = {DataType::float32, DataType::uint8, DataType::half};
    for (int t = 0; t < 3; ++t)
        for (Filter f : {Filter::box, Filter::triangle, Filter::lanczos3, Filter::kaiser, Filter::mitchell,
                         Filter::bspline, Filter::gaussian}) {
            PyramidOptions o;
            o.filter = f;
            const Pyramid p = build_mip(test::random_image(37, 29, t == 1 ? 3 : 4, types[t], 11), o);
            INFO(to_string(f) << " type " << t << " fingerprint " << fnv_pyramid(p));
            CHECK(fnv_pyramid(p) == expected[t][int(f)]);
        }
}

TEST_CASE("fingerprints: direct construction, rounding up and a RIP map", "[fingerprint]") {
    PyramidOptions o;
    o.filter = Filter::lanczos3;
    o.construction = Construction::direct;
    o.rounding = Rounding::up;
    const Pyramid p = build_mip(test::random_image(45, 19, 3, DataType::float32, 12), o);
    INFO("direct " << fnv_pyramid(p));
    CHECK(fnv_pyramid(p) == 5091528148279435806ull);
    o.rounding = Rounding::down;
    const RipMap r = build_rip(test::random_image(33, 21, 4, DataType::float32, 13), o);
    std::uint64_t h = 1469598103934665603ull;
    for (const Image& l : r.levels) h = fnv(l.raw(), l.bytes(), h);
    INFO("rip " << h);
    CHECK(h == 9257877537258100468ull);
}

TEST_CASE("fingerprints: summed-area tables (8-bit exact, float, order 2)", "[fingerprint]") {
    const auto dir = test::temp_dir("fingerprint_sat");
    struct Case {
        int c;
        DataType t;
        int order;
        std::uint64_t expected;
    } cases[] = {{1, DataType::uint8, 1, 2966804369349935794ull},    {4, DataType::uint8, 1, 10891570162382438494ull},
                 {1, DataType::float32, 1, 472800794000895411ull}, {4, DataType::float32, 1, 3197794063585619028ull},
                 {2, DataType::float32, 1, 18202725247192866322ull}, {3, DataType::half, 2, 10665110765845946853ull}};
    int i = 0;
    for (const Case& k : cases) {
        SatOptions o;
        o.order = k.order;
        const Sat s = build_sat(test::random_image(71, 23, k.c, k.t, 20 + i), o);
        const std::string path = (dir / fmt::format("t{}.exr", i++)).string();
        write_sat(path, s);
        INFO(k.c << " channels, type " << int(k.t) << ", order " << k.order << ": " << fnv_file(path));
        CHECK(fnv_file(path) == k.expected);
    }
}

TEST_CASE("fingerprints: normal maps (every kernel) and a normal MIP", "[fingerprint]") {
    const Image h = heights(53, 31);
    const std::uint64_t expected[] = {10775863944868170448ull, 5849905444343916335ull, 13303449425970067623ull, 6214052735362085674ull, 17866142774484631427ull};
    int i = 0;
    for (DerivKernel k : {DerivKernel::scharr, DerivKernel::sobel, DerivKernel::prewitt, DerivKernel::central, DerivKernel::gaussian}) {
        NormalOptions o;
        o.kernel = k;
        o.scale = 3.0;
        o.type = DataType::float32;
        const NormalResult r = height_to_normal(h, o);
        const std::uint64_t got = fnv(r.image.raw(), r.image.bytes());
        INFO(to_string(k) << ": " << got);
        CHECK(got == expected[i++]);
    }
    NormalOptions o;
    o.type = DataType::uint16;
    const Pyramid p = build_normal_mip(height_to_normal(h, o).image);
    INFO("normal mip " << fnv_pyramid(p));
    CHECK(fnv_pyramid(p) == 10655995403149486027ull);
}

TEST_CASE("fingerprints: every half and floats around the half range, both ways", "[fingerprint]") {
    Image half(256, 256, 1, DataType::half);
    for (int i = 0; i < 65536; ++i) half.row<std::uint16_t>(i / 256)[i % 256] = std::uint16_t(i);
    std::vector<float> f(65536);
    for (int y = 0; y < 256; ++y) half.get_row(y, f.data() + std::size_t(y) * 256);
    INFO("to float " << fnv(f.data(), f.size() * 4));
    CHECK(fnv(f.data(), f.size() * 4) == 10463496160720512547ull);
    // Floats between halves (ties included), subnormals, overflow and NaNs with payloads.
    Image floats(4096, 1, 1, DataType::float32);
    for (int i = 0; i < 4096; ++i) {
        std::uint32_t b = 0x33000000u + std::uint32_t(i) * 0x0001f3d5u;  // 2^-25 up past 65504
        if (i % 64 == 0) b = 0x7f800001u + std::uint32_t(i) * 977u;      // NaNs
        std::memcpy(floats.row<float>(0) + i, &b, 4);
    }
    const auto dir = test::temp_dir("fingerprint_half");
    WriteOptions w;
    w.type = DataType::half;
    write_image((dir / "h.exr").string(), floats, w);
    const Image back = read_image((dir / "h.exr").string());  // kept as half
    INFO("to half " << fnv(back.raw(), back.bytes()));
    CHECK(fnv(back.raw(), back.bytes()) == 14081571415232159512ull);
}

TEST_CASE("fingerprints: files parvo encodes (EXR scanline and tiled, TIFF, PNG)", "[fingerprint]") {
    const auto dir = test::temp_dir("fingerprint_files");
    struct Case {
        const char* name;
        int c;
        DataType t;
        const char* compression;
        std::uint64_t expected;
    } cases[] = {{"a.exr", 4, DataType::half, "zip", 17377551663204863361ull},
                 {"b.exr", 3, DataType::float32, "zips", 183596147990828926ull},
                 {"c.exr", 1, DataType::float32, "zip:9", 8834947364188668882ull},
                 {"d.tif", 3, DataType::uint8, "zip", 17117168360997130613ull},
                 {"e.tif", 4, DataType::uint16, "zip", 9480265651524091806ull},
                 {"f.tif", 1, DataType::float32, "zip", 12948551275075769360ull},
                 {"g.png", 3, DataType::uint8, "", 6706145504904121253ull},
                 {"h.png", 4, DataType::uint16, "", 10923215073471653374ull}};
    for (const Case& k : cases) {
        WriteOptions w;
        w.compression = k.compression;
        const std::string path = (dir / k.name).string();
        write_image(path, stamped(67, 41, k.c, k.t, 30), w);
        INFO(k.name << ": " << fnv_file(path));
        CHECK(fnv_file(path) == k.expected);
    }
    const std::pair<const char*, std::uint64_t> mips[] = {{"m.exr", 3908186347777828356ull}, {"m.tx", 17544876653751055053ull}};
    for (const auto& [name, expected] : mips) {
        PyramidOptions o;
        o.filter = Filter::lanczos3;
        const std::string path = (dir / name).string();
        write_pyramid(path, build_mip(stamped(90, 70, 4, DataType::half, 31), o));
        INFO(name << ": " << fnv_file(path));
        CHECK(fnv_file(path) == expected);
    }
}
