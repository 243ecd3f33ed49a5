// Damaged inputs: truncated and bit-flipped files of every common format, lying OpenEXR headers,
// and the OpenEXR project's fuzzer-found Damaged corpus. Each must end in parvo::Error naming
// the file (or, for a flipped bit the format cannot detect, a normal read) — never a crash,
// another exception type, a hang or a huge allocation.
#include "craft.h"
#include "test_util.h"

#include <parvo/repair.h>
#include <parvo/io.h>

#include <catch2/catch.hpp>

#include <random>

using namespace parvo;
namespace fs = std::filesystem;

namespace {

// Reads, returning "" on success or the error message; anything but parvo::Error fails the test.
std::string try_read(const std::string& path, bool probe = false) {
    try {
        if (probe) probe_image(path);
        else read_image(path);
        return "";
    } catch (const Error& e) {
        return e.what();
    }
}

void require_named_error(const std::string& path, const std::string& msg) {
    INFO(path << " -> " << msg);
    REQUIRE(msg.rfind(path + ": ", 0) == 0);
    REQUIRE(msg.size() > path.size() + 3);
    REQUIRE(msg.find('\n') == std::string::npos);
}

std::vector<std::pair<std::string, std::string>> good_files(const fs::path& dir) {
    const Image rgb = test::random_image(61, 37, 3, DataType::uint8, 5);
    const Image rgba = test::random_image(45, 29, 4, DataType::half, 6);
    std::vector<std::pair<std::string, std::string>> files;
    WriteOptions zip, tiled, lzw;
    zip.compression = "zip";
    tiled.tile_width = 16;
    tiled.compression = "piz";
    lzw.compression = "lzw";
    write_image((dir / "good.png").string(), rgb);
    write_image((dir / "good.jpg").string(), rgb);
    write_image((dir / "good.tif").string(), rgb);
    write_image((dir / "good_lzw.tif").string(), rgb, lzw);
    write_image((dir / "good.exr").string(), rgba, zip);
    write_image((dir / "good_tiled.exr").string(), rgba, tiled);
    write_image((dir / "good.hdr").string(), rgb.converted(DataType::float32));
    for (const char* name : {"good.png", "good.jpg", "good.tif", "good_lzw.tif", "good.exr", "good_tiled.exr", "good.hdr"}) {
        const std::string p = (dir / name).string();
        files.emplace_back(p, test::slurp(p));
    }
    return files;
}

}  // namespace

TEST_CASE("every truncation of a PNG, JPEG, TIFF, OpenEXR or HDR file is an error naming it", "[io][corrupt][oiio]") {
    const auto dir = test::temp_dir("corrupt_truncated");
    for (const auto& [path, bytes] : good_files(dir)) {
        const std::string ext = file_extension(path);
        const std::string cut = (dir / ("cut." + ext)).string();
        const std::size_t n = bytes.size();
        std::vector<std::size_t> lengths;
        for (std::size_t len = 1; len < n; len += std::max<std::size_t>(1, n / 97)) lengths.push_back(len);
        for (std::size_t k = 1; k <= 8 && k < n; ++k) lengths.push_back(n - k);
        for (const std::size_t len : lengths) {
            test::spit(cut, bytes.substr(0, len));
            INFO(path << " cut to " << len << " of " << n);
            const std::string msg = try_read(cut);
            // HDR (RLE scanlines) has no end marker: only cuts inside the pixels are detectable.
            if (ext == "hdr" && msg.empty() && len + 16 >= n) continue;
            require_named_error(cut, msg);
        }
    }
}

TEST_CASE("bit flips anywhere end in an error naming the file or an ordinary image", "[io][corrupt][oiio]") {
    const auto dir = test::temp_dir("corrupt_flipped");
    std::mt19937 rng(12345);
    for (const auto& [path, bytes] : good_files(dir)) {
        const std::string ext = file_extension(path);
        const std::string bad = (dir / ("flip." + ext)).string();
        int errors = 0, trials = 0;
        for (int t = 0; t < 150; ++t, ++trials) {
            std::string b = bytes;
            const int flips = 1 + int(rng() % 4);
            for (int k = 0; k < flips; ++k) b[rng() % b.size()] ^= char(1u << (rng() % 8));
            test::spit(bad, b);
            INFO(path << " trial " << t);
            const std::string msg = try_read(bad);
            if (msg.empty()) continue;  // a flip in unchecked pixel data is a valid file
            require_named_error(bad, msg);
            ++errors;
        }
        // Formats with checksums or compressed streams notice most flips.
        if (ext == "png") REQUIRE(errors > trials * 3 / 4);
    }
}

TEST_CASE("lying OpenEXR headers are refused with an error naming the file", "[io][corrupt]") {
    const auto dir = test::temp_dir("corrupt_exr");
    const std::string good = (dir / "good.exr").string();
    WriteOptions none, zip;
    none.compression = "none";
    zip.compression = "zip";
    write_image(good, test::random_image(32, 8, 3, DataType::half, 3), none);
    const std::string bytes = test::slurp(good);
    const std::string f = (dir / "lie.exr").string();
    // `reason` empty: any one-line error naming the file (OpenEXR's core words it).
    auto expect = [&](const std::string& b, const std::string& reason = "") {
        test::spit(f, b);
        const std::string msg = try_read(f);
        require_named_error(f, msg);
        INFO(msg);
        REQUIRE(msg.find(reason) != std::string::npos);
    };
    // The offset table follows the header's final null byte; 8 scanlines uncompressed = 8 chunks.
    const std::size_t table = bytes.size() - 8 * (8 + 32 * 3 * 2) - 8 * 8;
    // A bad offset OpenEXR's core recovers from (it rebuilds the table from the chunks'
    // own headers): the file's real pixels, or an error — never other pixels.
    const Image truth = read_image(good);
    auto recovered = [&](const std::string& b) {
        test::spit(f, b);
        const std::string msg = try_read(f);
        if (!msg.empty()) return require_named_error(f, msg);
        const Image got = read_image(f);
        std::vector<float> r1(32 * 3), r2(32 * 3);
        for (int y = 0; y < 8; ++y) {
            truth.get_row(y, r1.data());
            got.get_row(y, r2.data());
            REQUIRE(r1 == r2);
        }
    };
    std::string b = bytes;
    test::put_le32(b, table + 8, uint32_t(bytes.size() + 100));  // offset past the end
    recovered(b);
    b = bytes;
    test::put_le32(b, table, 0);  // offset into the header
    recovered(b);
    b = bytes;
    test::put_le32(b, table + 8 * 8 + 4, 1 << 20);  // first chunk's byte count
    expect(b);
    b = bytes;
    test::put_le32(b, table + 8 * 8 + 4, 100);  // uncompressed chunk of the wrong size: the core
    expect(b, "uncompressed chunk holds 100 bytes");  // alone would leave zeros without a word
    // memory_DOS-like: 100663297 x 8 pixels from 2 KB; uncompressed needs every byte present,
    // zip can't reach 1100:1 beyond that.
    expect(test::exr_claiming(bytes, 0, 0, 100663296, 0), "can't come from");
    write_image(good, test::random_image(32, 8, 3, DataType::half, 3), zip);
    expect(test::exr_claiming(test::slurp(good), 0, 0, 1 << 24, 7), "zip expands at most");
    expect(bytes.substr(0, 40));
    b = bytes;
    b[4] = 3;  // version 3
    expect(b);
    b = bytes;
    const std::size_t ch = test::exr_attribute(bytes, "channels", "chlist");
    b[ch + 2] = 7;  // pixel type of the first channel ("B\0" then the type)
    expect(b);
    b = bytes;
    test::put_le32(b, test::exr_attribute(bytes, "compression", "compression") - 4, 0x7fffffff);
    expect(b);
}

TEST_CASE("every file of the OpenEXR Damaged corpus is an error naming it, or NaNs", "[io][corrupt][corpus]") {
    const std::string damaged = test::corpus_path("openexr-images/Damaged");
    if (damaged.empty()) return;  // skipped: the process exits 77
    int n = 0, probe_errors = 0, decodable = 0;
    for (const auto& e : fs::directory_iterator(damaged)) {
        const std::string p = e.path().string();
        const std::string msg = try_read(p);
        if (msg.empty()) {
            // imf_test_tile_file_fuzz_broken_memleak_exr: its chunks decode (the "damage" leaked
            // memory in old OpenEXR), into NaNs every tool refuses by default.
            INFO(p << " reads as an image");
            REQUIRE(find_nonfinite(read_image(p)).count > 0);
            ++decodable;
            ++n;
            continue;
        }
        require_named_error(p, msg);
        // Headers only: a refusal there must name the file too.
        const std::string probe = try_read(p, true);
        if (!probe.empty()) require_named_error(p, probe), ++probe_errors;
        ++n;
    }
    REQUIRE(n >= 186);
    REQUIRE(decodable <= 1);
    // probe_image reads headers only: OpenEXR's core refuses 152 of the 186 there (the rest
    // are damaged in chunk tables or pixel data, which read_image refused above).
    REQUIRE(probe_errors >= 150);
}

TEST_CASE("the size guards pass every valid OpenEXR file of the corpus", "[io][corrupt][corpus]") {
    const std::string root = test::corpus_path("openexr-images");
    if (root.empty()) return;  // skipped: the process exits 77
    int n = 0;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
        if (!e.is_regular_file() || e.path().extension() != ".exr") continue;
        if (e.path().parent_path().filename() == "Damaged") continue;
        INFO(e.path());
        REQUIRE(try_read(e.path().string()) == "");
        ++n;
    }
    REQUIRE(n > 20);
}
