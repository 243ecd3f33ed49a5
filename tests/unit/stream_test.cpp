// RowReader (parvo/stream.h): rows bit-identical to read_image's over every type, channel
// count, compression and strip/tile layout parvo writes, over the corpus, and errors (never
// crashes) over the Damaged corpus and cut files.
#include "craft.h"
#include "test_util.h"

#include <parvo/io.h>
#include <parvo/stream.h>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <tbb/global_control.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

using namespace parvo;
namespace fs = std::filesystem;

namespace {

// Every row through RowReader, in reads of 1, 2, 3, ... rows (crossing band edges anywhere).
Image read_streamed(const std::string& path, const ReadOptions& ro = {}) {
    auto r = RowReader::open(path, ro);
    Image out(r->spec(), r->storage(), Uninitialized{});
    for (int n = 1; r->next_row() < out.height(); ++n) {
        const int k = std::min(n % 7 + 1, out.height() - r->next_row());
        r->read(k, out.row<unsigned char>(r->next_row()));
    }
    return out;
}

void require_same(const std::string& path, const ReadOptions& ro = {}) {
    INFO(path << (ro.keep_storage ? "" : " (as float)"));
    const Image a = read_image(path, ro), b = read_streamed(path, ro);
    REQUIRE(b.spec().width == a.spec().width);
    REQUIRE(b.spec().channel_names == a.spec().channel_names);
    REQUIRE(b.spec().metadata == a.spec().metadata);
    REQUIRE(b.spec().colorspace == a.spec().colorspace);
    REQUIRE(b.spec().alpha_channel == a.spec().alpha_channel);
    REQUIRE(b.spec().data_window.x == a.spec().data_window.x);
    REQUIRE(b.spec().display_window.height == a.spec().display_window.height);
    REQUIRE(b.spec().original_type == a.spec().original_type);
    REQUIRE(test::same_pixels(a, b));
}

ReadOptions as_float() {
    ReadOptions ro;
    ro.keep_storage = false;
    return ro;
}

bool streams(const std::string& path) { return RowReader::open(path)->streamed(); }

// Outcome of reading a file both ways: "" for success, else parvo::Error (anything else fails).
std::string streamed_error(const std::string& path) {
    try {
        read_streamed(path);
        return "";
    } catch (const Error& e) {
        return e.what();
    }
}

}  // namespace

// Every type, channel count, codec and odd size of one EXR layout (tile 0: scanline).
static void require_exr_layouts(const fs::path& dir, int tile) {
    for (DataType t : {DataType::half, DataType::float32, DataType::uint32})
        for (int c : {1, 2, 3, 4})
            for (const char* comp : {"zip", "zips", "none"})
                for (auto [w, h] : {std::pair{37, 150}, {1, 1}, {1, 70}, {90, 1}}) {
                    const Image img = test::random_image(w, h, c, t, unsigned(w * h + c));
                    const std::string p = (dir / fmt::format("{}_{}_{}_{}_{}x{}.exr", int(t), c, comp, tile, w, h)).string();
                    WriteOptions wo;
                    wo.compression = comp;
                    wo.tile_width = wo.tile_height = tile;
                    write_image(p, img, wo);
                    require_same(p);
                    if (t == DataType::half) require_same(p, as_float());
                    REQUIRE(streams(p));
                }
}

TEST_CASE("RowReader gives read_image's rows for every scanline EXR layout parvo writes", "[stream][io]") {
    require_exr_layouts(test::temp_dir("stream_exr"), 0);
}

// Plain tiled EXR files are written through OIIO's plugin.
TEST_CASE("RowReader gives read_image's rows for every tiled EXR layout", "[stream][io][oiio]") {
    require_exr_layouts(test::temp_dir("stream_exr_tiled"), 16);
}

TEST_CASE("RowReader gives read_image's rows for TIFF strips and tiles", "[stream][io]") {
    const fs::path dir = test::temp_dir("stream_tiff");
    for (DataType t : {DataType::uint8, DataType::uint16, DataType::float32})
        for (int c : {1, 2, 3, 4})
            for (const char* comp : {"zip", "lzw", "none"})
                for (int tile : {0, 16})
                    for (auto [w, h] : {std::pair{41, 300}, {1, 1}, {1, 33}, {50, 1}}) {
                        const Image img = test::random_image(w, h, c, t, unsigned(w + h * c));
                        const std::string p = (dir / fmt::format("{}_{}_{}_{}_{}x{}.tif", int(t), c, comp, tile, w, h)).string();
                        WriteOptions wo;
                        wo.compression = comp;
                        wo.tile_width = wo.tile_height = tile;
                        write_image(p, img, wo);
                        require_same(p);
                        require_same(p, as_float());
                        REQUIRE(streams(p));
                    }
}

TEST_CASE("RowReader gives read_image's rows for 8- and 16-bit PNG", "[stream][io]") {
    const fs::path dir = test::temp_dir("stream_png");
    for (DataType t : {DataType::uint8, DataType::uint16})
        for (int c : {1, 2, 3, 4})
            for (auto [w, h] : {std::pair{300, 260}, {1, 1}, {1, 40}, {40, 1}, {17, 33}}) {
                const Image img = test::random_image(w, h, c, t, unsigned(w * 3 + h + c));
                const std::string p = (dir / fmt::format("{}_{}_{}x{}.png", int(t), c, w, h)).string();
                write_image(p, img);
                require_same(p);
                require_same(p, as_float());
                REQUIRE(streams(p));
            }
}

TEST_CASE("RowReader holds a band, not the image, and caps that band", "[stream][io]") {
    const fs::path dir = test::temp_dir("stream_band");
    const Image img = test::random_image(64, 4096, 4, DataType::half);
    for (const char* ext : {"exr", "tif", "png"}) {
        const std::string p = (dir / fmt::format("tall.{}", ext)).string();
        write_image(p, ext == std::string("png") ? img.converted(DataType::uint16) : img);
        auto r = RowReader::open(p);
        INFO(p);
        REQUIRE(r->streamed());
        REQUIRE(r->working_bytes() < img.bytes() / 4);
        REQUIRE_THROWS_AS(r->read(4097, nullptr), std::logic_error);
        // A cap below the whole image but above the band streams; read_image refuses.
        ReadOptions ro;
        ro.max_memory = img.bytes() / 2;
        REQUIRE_THROWS_AS(read_image(p, ro), Error);
        REQUIRE(RowReader::open(p, ro)->streamed());
        ro.max_memory = 1000;
        REQUIRE_THROWS_WITH(RowReader::open(p, ro), Catch::Contains(": streaming needs"));
    }
}

TEST_CASE("RowReader falls back to read_image for what it does not stream", "[stream][io][oiio]") {
    const fs::path dir = test::temp_dir("stream_fallback");
    const std::string p = (dir / "a.exr").string();
    write_image(p, test::random_image(5, 7, 3, DataType::half));
    {
        test::ScopedEnv oiio("PARVO_PNG_OIIO", "1");  // not parvo's own PNG reader: read whole
        const std::string png = (dir / "a.png").string();
        write_image(png, test::random_image(5, 7, 3, DataType::uint8));
        REQUIRE_FALSE(streams(png));
        require_same(png);
    }
    REQUIRE_THROWS_AS(RowReader::open((dir / "missing.exr").string()), Error);
}

TEST_CASE("RowReader reports damage as parvo::Error: cut and flipped files", "[stream][io][corrupt]") {
    const fs::path dir = test::temp_dir("stream_cut");
    const Image img = test::random_image(40, 200, 3, DataType::uint16, 7);
    for (const char* ext : {"exr", "tif", "png"}) {
        const std::string p = (dir / fmt::format("whole.{}", ext)).string();
        write_image(p, img);
        std::ifstream f(p, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(f)), {});
        for (double keep : {0.3, 0.6, 0.95}) {
            const std::string cut = (dir / fmt::format("cut{}.{}", int(keep * 100), ext)).string();
            std::ofstream(cut, std::ios::binary).write(bytes.data(), std::streamsize(double(bytes.size()) * keep));
            INFO(cut);
            REQUIRE_THAT(streamed_error(cut), Catch::StartsWith(cut + ": "));
        }
        for (std::size_t at : {bytes.size() / 2, bytes.size() * 3 / 4}) {
            std::string flipped = bytes;
            flipped[at] = char(flipped[at] ^ 0x5a);
            const std::string q = (dir / fmt::format("flip{}.{}", at, ext)).string();
            std::ofstream(q, std::ios::binary).write(flipped.data(), std::streamsize(flipped.size()));
            INFO(q);
            const std::string msg = streamed_error(q);
            // Undetectable in uncompressed data; otherwise an error naming the file.
            if (!msg.empty()) REQUIRE_THAT(msg, Catch::StartsWith(q + ": "));
            else require_same(q);
        }
    }
}

TEST_CASE("read_ahead gives the reader's rows and its errors, a band ahead", "[stream][io]") {
    const fs::path dir = test::temp_dir("stream_ahead");
    const Image img = test::random_image(37, 203, 3, DataType::uint16, 11);
    for (const char* ext : {"exr", "tif", "png"}) {
        const std::string p = (dir / fmt::format("a.{}", ext)).string();
        write_image(p, img);
        const Image whole = read_image(p);
        for (int ahead : {1, 7, 64, 500}) {
            auto r = read_ahead(RowReader::open(p), ahead);
            INFO(p << " ahead " << ahead);
            REQUIRE(r->working_bytes() > std::size_t(ahead) * r->row_bytes());
            Image out(r->spec(), r->storage(), Uninitialized{});
            for (int n = 1; r->next_row() < out.height(); ++n)  // reads of 1..7 rows across its bands
                r->read(std::min(n % 7 + 1, out.height() - r->next_row()), out.row<unsigned char>(r->next_row()));
            REQUIRE(test::same_pixels(whole, out));
            REQUIRE_THROWS_AS(r->read(1, out.raw()), std::logic_error);
        }
        const std::string bytes = test::slurp(p), cut = (dir / fmt::format("cut.{}", ext)).string();
        std::ofstream(cut, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() * 6 / 10));
        std::string msg;
        try {
            auto r = read_ahead(RowReader::open(cut), 16);
            std::vector<unsigned char> rows(r->row_bytes() * 203);
            r->read(203, rows.data());
        } catch (const Error& e) {
            msg = e.what();
        }
        REQUIRE_THAT(msg, Catch::StartsWith(cut + ": "));
    }
}

TEST_CASE("RowReader gives read_image's rows for every corpus EXR", "[stream][io][corpus]") {
    const std::string root = test::corpus_path("openexr-images");
    if (root.empty()) return;  // skipped: the process exits 77
    int n = 0;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
        const std::string p = e.path().string();
        if (!e.is_regular_file() || e.path().extension() != ".exr" || p.find("/Damaged/") != std::string::npos) continue;
        bool readable = true;
        try {
            probe_image(p);
            read_image(p);
        } catch (const Error&) {
            readable = false;  // multi-part or deep files read_image refuses: RowReader too
        }
        if (readable) require_same(p);
        else REQUIRE_FALSE(streamed_error(p).empty());
        ++n;
    }
    REQUIRE(n >= 30);
}

TEST_CASE("RowReader over the Damaged corpus: parvo::Error naming the file, never a crash", "[stream][io][corrupt][corpus]") {
    const std::string damaged = test::corpus_path("openexr-images/Damaged");
    if (damaged.empty()) return;  // skipped: the process exits 77
    int n = 0, errors = 0;
    for (const auto& e : fs::directory_iterator(damaged)) {
        const std::string p = e.path().string();
        const std::string msg = streamed_error(p);
        INFO(p << ": " << msg);
        if (msg.empty()) {
            require_same(p);  // what read_image decodes, RowReader decodes the same
        } else {
            REQUIRE_THAT(msg, Catch::StartsWith(p + ": "));
            ++errors;
        }
        ++n;
    }
    REQUIRE(n >= 186);
    REQUIRE(errors >= 185);
}

namespace {

std::string file_bytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), {});
}

// img through a RowWriter in pushes of 1, 2, 3, ... rows.
void write_streamed(const std::string& path, const Image& img, const WriteOptions& wo, bool expect_streamed) {
    auto w = RowWriter::create(path, img.spec(), img.storage(), wo);
    REQUIRE(w->streamed() == expect_streamed);
    const auto predicted = row_writer_bytes(path, img.spec(), img.storage(), wo);
    REQUIRE(predicted.has_value() == expect_streamed);
    if (predicted) REQUIRE(*predicted == w->working_bytes());
    for (int n = 1; w->next_row() < img.height(); ++n) {
        const int k = std::min(n % 5 + 1, img.height() - w->next_row());
        w->write(k, img.row<unsigned char>(w->next_row()));
    }
    REQUIRE_FALSE(fs::exists(path));  // nothing before close()
    w->close();
}

}  // namespace

TEST_CASE("RowWriter writes write_image's bytes: scanline EXR streamed, the rest whole", "[stream][io]") {
    const fs::path dir = test::temp_dir("stream_writer");
    for (DataType t : {DataType::half, DataType::float32, DataType::uint32, DataType::uint16})
        for (int c : {1, 3, 4})
            for (const char* comp : {"zip", "zips", "none"})
                for (auto [w, h] : {std::pair{17, 33}, {1, 1}, {1, 40}, {40, 1}, {300, 700}}) {
                    Image img = test::random_image(w, h, c, t, unsigned(w * h * c));
                    img.spec().metadata["DateTime"] = "2026:12:24 20:00:00";  // no capDate of now
                    WriteOptions wo;
                    wo.compression = comp;
                    if (t == DataType::uint16) wo.type = DataType::half;
                    const std::string a = (dir / "whole.exr").string(), b = (dir / "rows.exr").string();
                    write_image(a, img, wo);
                    write_streamed(b, img, wo, true);
                    INFO(int(t) << " " << c << " " << comp << " " << w << "x" << h);
                    REQUIRE(file_bytes(a) == file_bytes(b));
                    fs::remove(b);
                }
    for (const char* ext : {"tif"}) {  // tiles: collected whole (strips: below; PNG: png_stream_test.cpp)
        const Image img = test::random_image(19, 23, 3, DataType::uint8);
        const std::string a = (dir / fmt::format("whole.{}", ext)).string(), b = (dir / fmt::format("rows.{}", ext)).string();
        WriteOptions tiles;
        tiles.tile_width = tiles.tile_height = 16;
        write_image(a, img, tiles);
        write_streamed(b, img, tiles, false);
        REQUIRE(file_bytes(a) == file_bytes(b));
    }
}

TEST_CASE("RowWriter streams TIFF strips: write_image's bytes for every type, channel count and codec", "[stream][io]") {
    const fs::path dir = test::temp_dir("stream_writer_tiff");
    const DataType types[] = {DataType::uint8, DataType::uint16, DataType::uint32, DataType::half, DataType::float32,
                              DataType::float64};
    for (DataType t : types)
        for (int c = 1; c <= 4; ++c)
            for (const char* comp : {"zip", "none", "lzw"})
                // 1 row, 7 (part of a strip), 300 (10 strips); 2100 wide: a strip a band, more bands than slots
                for (auto [w, h] : {std::pair{1, 1}, {37, 1}, {1, 7}, {37, 7}, {53, 300}, {2100, 200}}) {
                    if (w == 2100 && c != 3 && t != DataType::uint8) continue;
                    Image img = test::random_image(w, h, c, t, unsigned(w * h * c + int(t)));
                    img.spec().metadata["DateTime"] = "2026:12:24 20:00:00";
                    img.spec().metadata["ImageDescription"] = "rows";
                    WriteOptions wo;
                    wo.compression = comp;
                    if (t == DataType::float32 && c == 2) wo.type = DataType::uint16;  // converted strip by strip
                    const std::string a = (dir / "whole.tif").string(), b = (dir / "rows.tif").string();
                    write_image(a, img, wo);
                    write_streamed(b, img, wo, true);
                    INFO(int(t) << " " << c << " " << comp << " " << w << "x" << h);
                    REQUIRE(file_bytes(a) == file_bytes(b));
                    const DataType file = wo.type ? *wo.type : t == DataType::half ? DataType::float32 : t;
                    if (h == 300) REQUIRE(test::same_pixels(read_image(b), file == t ? img : img.converted(file)));
                    fs::remove(b);
                }
    // Tiles, and what OIIO writes (JPEG, IPTC metadata), are collected whole.
    const Image img = test::random_image(19, 23, 3, DataType::uint8);
    WriteOptions tiles;
    tiles.tile_width = tiles.tile_height = 16;
    REQUIRE_FALSE(row_writer_bytes((dir / "t.tif").string(), img.spec(), img.storage(), tiles));
    WriteOptions jpeg;
    jpeg.compression = "jpeg";
    REQUIRE_FALSE(row_writer_bytes((dir / "j.tif").string(), img.spec(), img.storage(), jpeg));
    ImageSpec iptc = img.spec();
    iptc.metadata["IPTC:Caption"] = "x";
    REQUIRE_FALSE(row_writer_bytes((dir / "i.tif").string(), iptc, img.storage()));
    // The working set is a few bands, not the image: 8192 x 65536 RGB uint8 (1.5 GiB).
    ImageSpec big;
    big.width = 8192, big.height = 65536, big.channels = 3, big.original_type = DataType::uint8;
    const auto set = row_writer_bytes((dir / "big.tif").string(), big, DataType::uint8);
    REQUIRE(set);
    REQUIRE(*set < (std::size_t(1536) << 20) / 8);
}

TEST_CASE("RowWriter streams on one thread as on many", "[stream][io]") {
    const fs::path dir = test::temp_dir("stream_writer_one");
    Image img = test::random_image(70, 900, 4, DataType::half, 3);
    img.spec().metadata["DateTime"] = "2026:12:24 20:00:00";
    for (const char* ext : {"exr", "tif"}) {
        const std::string a = (dir / fmt::format("whole.{}", ext)).string(), b = (dir / fmt::format("rows.{}", ext)).string();
        write_image(a, img);
        const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        write_streamed(b, img, {}, true);
        REQUIRE(file_bytes(a) == file_bytes(b));
        REQUIRE(test::same_pixels(read_streamed(b), std::string(ext) == "exr" ? img : img.converted(DataType::float32)));
    }
}

TEST_CASE("RowWriter keeps a band's slot until the band is written (more bands than slots)", "[stream][io]") {
    const fs::path dir = test::temp_dir("stream_writer_slots");
    Image img = test::random_image(4096, 300, 4, DataType::half, 5);  // zips: 32-row bands, 10 of them
    img.spec().metadata["DateTime"] = "2026:12:24 20:00:00";
    WriteOptions wo;
    wo.compression = "zips";
    const std::string a = (dir / "whole.exr").string();
    write_image(a, img, wo);
    for (int run = 0; run < 3; ++run) {
        const std::string b = (dir / fmt::format("rows{}.exr", run)).string();
        auto w = RowWriter::create(b, img.spec(), img.storage(), wo);
        w->write(img.height(), img.raw());  // as fast as a producer can: every slot reused
        w->close();
        REQUIRE(file_bytes(a) == file_bytes(b));
    }
}

TEST_CASE("RowWriter destroyed before close() leaves no output", "[stream][io]") {
    const fs::path dir = test::temp_dir("stream_writer_abort");
    const Image img = test::random_image(64, 400, 4, DataType::half);
    for (const char* ext : {"exr", "tif"}) {
        const std::string p = (dir / fmt::format("out.{}", ext)).string();
        {
            auto w = RowWriter::create(p, img.spec(), img.storage());
            w->write(300, img.raw());
            REQUIRE_THROWS_AS(w->write(101, img.raw()), std::logic_error);
            REQUIRE_THROWS_AS(w->close(), std::logic_error);
        }
        REQUIRE_FALSE(fs::exists(p));
        REQUIRE(fs::is_empty(dir));
    }
}
