// RowWriter into .png (parvo/stream.h, io_png_write.h): streamed band by band, the bytes of
// write_image's PNG for every type, channel count, alpha kind and compression, on heights of one
// band, two, odd and many bands (rows of several per band, and of one per band, whose filters
// and dictionary reach two bands back), on one thread as on many; read back pixel for pixel by
// parvo's reader, equal to the input where no conversion or division by alpha changed it.
#include "test_util.h"

#include <parvo/io.h>
#include <parvo/stream.h>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <tbb/global_control.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace parvo;
namespace fs = std::filesystem;

namespace {

std::string file_bytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), {});
}

// Smooth ramps with a little noise (filters and matches at work, not only stored blocks); float
// images also go below 0 and above 1, which the conversion clamps.
Image ramp_image(int w, int h, int c, DataType t, unsigned seed) {
    Image img(w, h, c, t);
    img.spec().original_type = t;
    std::vector<float> row(std::size_t(w) * c);
    unsigned r = seed * 2654435761u + 1;
    const bool wide = t == DataType::float32;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k) {
                r = r * 1664525u + 1013904223u;
                const float v = 0.5f + 0.45f * std::sin(0.013f * float(x) + 0.07f * float(y) + float(k)) +
                                0.02f * float(r >> 24) / 255.f;
                row[std::size_t(x) * c + k] = wide ? v * 1.2f - 0.1f : std::min(1.f, v);
            }
        img.set_row(y, row.data());
    }
    return img;
}

// img through a RowWriter in pushes of 1, 2, 3, ... rows; it streams and predicts its set.
void write_streamed(const std::string& path, const Image& img, const WriteOptions& wo) {
    auto w = RowWriter::create(path, img.spec(), img.storage(), wo);
    REQUIRE(w->streamed());
    const auto predicted = row_writer_bytes(path, img.spec(), img.storage(), wo);
    REQUIRE(predicted.has_value());
    REQUIRE(*predicted == w->working_bytes());
    for (int n = 1; w->next_row() < img.height(); ++n) {
        const int k = std::min(n % 5 + 1, img.height() - w->next_row());
        w->write(k, img.row<unsigned char>(w->next_row()));
    }
    REQUIRE_FALSE(fs::exists(path));  // nothing before close()
    w->close();
}

struct Kind {
    DataType storage;
    std::optional<DataType> file;  // WriteOptions::type
};
const Kind kKinds[] = {{DataType::uint8, {}}, {DataType::uint16, {}}, {DataType::float32, {}},
                       {DataType::float32, DataType::uint16}};
const char* const kCompressions[] = {"", "zip:1", "zip:9", "none", "rle", "huffman"};

// Channels and alpha: 1 and 3 without; 2 and 4 with no alpha named (divided as OIIO does),
// premultiplied alpha (divided) and unassociated alpha (kept).
struct Channels {
    int n, alpha;  // alpha: -1 none named, 0 premultiplied, 1 unassociated
};
const Channels kChannels[] = {{1, -1}, {3, -1}, {2, -1}, {2, 0}, {2, 1}, {4, -1}, {4, 0}, {4, 1}};

// Both ways into dir; the same bytes, and parvo's reader reads back the input where no
// conversion or division changed it.
void check(const fs::path& dir, int w, int h, const Kind& k, const Channels& ch, const char* comp) {
    Image img = ramp_image(w, h, ch.n, k.storage, unsigned(w + h + ch.n));
    if (ch.alpha >= 0) {
        img.spec().alpha_channel = ch.n - 1;
        img.spec().alpha_premultiplied = ch.alpha == 0;
    }
    WriteOptions wo;
    wo.compression = comp;
    wo.type = k.file;
    const std::string a = (dir / "whole.png").string(), b = (dir / "rows.png").string();
    write_image(a, img, wo);
    write_streamed(b, img, wo);
    INFO(int(k.storage) << "->" << (k.file ? int(*k.file) : -1) << " " << ch.n << "/" << ch.alpha << " '" << comp
                        << "' " << w << "x" << h);
    REQUIRE(file_bytes(a) == file_bytes(b));
    ReadOptions ro;
    ro.keep_storage = true;
    const Image back = read_image(b, ro);
    REQUIRE(test::same_pixels(back, read_image(a, ro)));
    if (k.storage != DataType::float32 && ch.alpha != 0 && !(ch.alpha < 0 && ch.n % 2 == 0))
        REQUIRE(test::same_pixels(back, img));
    fs::remove(a);
    fs::remove(b);
}

int width_for(std::size_t row_bytes, const Kind& k, int nc) {
    const std::size_t bs = (k.file ? *k.file : k.storage) == DataType::uint16 ? 2 : 1;
    return int((row_bytes + bs * nc - 1) / (bs * nc));
}

}  // namespace

TEST_CASE("RowWriter streams write_image's PNG bytes: heights 1, 2, odd", "[stream][io][png]") {
    const fs::path dir = test::temp_dir("png_stream_small");
    for (const Kind& k : kKinds)
        for (const Channels& ch : kChannels)
            for (const char* comp : kCompressions)
                for (auto [w, h] : {std::pair{17, 1}, {1, 1}, {23, 2}, {17, 33}, {1, 41}})
                    check(dir, w, h, k, ch, comp);
}

TEST_CASE("RowWriter streams write_image's PNG bytes: many bands", "[stream][io][png]") {
    const fs::path dir = test::temp_dir("png_stream_bands");
    // Rows over 128 KiB: a band a row, 6 of them (more than the slots of two threads), the
    // dictionary row and the row above it in the two bands before.
    for (const Kind& k : {kKinds[0], kKinds[3]})
        for (const Channels& ch : {Channels{1, -1}, Channels{4, 0}})
            for (const char* comp : kCompressions) check(dir, width_for(129 << 10, k, ch.n), 6, k, ch, comp);
    // Rows of 24 KiB: 10 a band, 51 rows in 6 bands, a 2-row dictionary from the band before.
    for (const Kind& k : kKinds)
        for (const Channels& ch : {Channels{3, -1}, Channels{2, 1}, Channels{4, -1}})
            for (const char* comp : {"", "zip:1"}) check(dir, width_for(24 << 10, k, ch.n), 51, k, ch, comp);
}

TEST_CASE("RowWriter streams PNG on one thread as on many", "[stream][io][png]") {
    const fs::path dir = test::temp_dir("png_stream_one");
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);  // bands encoded in the waits
    for (const char* comp : {"zip:6", "none"}) {
        check(dir, 40000, 9, kKinds[1], {4, -1}, comp);  // 320 KB rows: a band each
        check(dir, 5000, 200, kKinds[2], {3, -1}, comp);
    }
}

TEST_CASE("RowWriter into PNG: nothing on failure, the rest whole", "[stream][io][png]") {
    const fs::path dir = test::temp_dir("png_stream_abort");
    const Image img = ramp_image(3000, 100, 3, DataType::uint8, 1);
    const std::string p = (dir / "out.png").string();
    {
        auto w = RowWriter::create(p, img.spec(), img.storage());
        REQUIRE(w->streamed());
        w->write(60, img.raw());
        REQUIRE_THROWS_AS(w->write(41, img.raw()), std::logic_error);
        REQUIRE_THROWS_AS(w->close(), std::logic_error);
    }
    REQUIRE_FALSE(fs::exists(p));
    REQUIRE(fs::is_empty(dir));  // no temporary left beside it either
    // Where write_png declines (more than 4 channels, tiles), the writer holds the image.
    const Image five = ramp_image(8, 8, 5, DataType::uint8, 2);
    REQUIRE_FALSE(row_writer_bytes(p, five.spec(), five.storage()).has_value());
    REQUIRE_FALSE(RowWriter::create(p, five.spec(), five.storage())->streamed());
    {
        const test::ScopedEnv oiio("PARVO_PNG_OIIO", "1");  // OIIO's writer: whole
        REQUIRE_FALSE(RowWriter::create(p, img.spec(), img.storage())->streamed());
    }
    WriteOptions bad;
    bad.compression = "zip:0";
    REQUIRE_THROWS_AS(RowWriter::create(p, img.spec(), img.storage(), bad), UsageError);
    REQUIRE_FALSE(fs::exists(p));
}
