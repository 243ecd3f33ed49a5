// parvo's scanline EXR writer (io_exr_scanline.cpp) against OIIO's (PARVO_EXR_OIIO=1): the same
// samples bit for bit for every storage type, file type, channel set, compression and size, the
// same windows and header attributes (so both readers, parvo's and OIIO's, see the same spec),
// files about as small; what only OIIO maps is still written by OIIO; write failures are errors
// that leave nothing behind.
#include <parvo/io.h>

#include "craft.h"
#include "test_util.h"

#include <OpenEXR/openexr.h>
#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fcntl.h>
#include <limits>
#include <random>
#include <sys/resource.h>
#include <unistd.h>

namespace {

using namespace parvo;

void write_with(const std::string& path, const Image& img, bool oiio, const WriteOptions& o = {}) {
    if (!oiio) return write_image(path, img, o);
    const test::ScopedEnv env("PARVO_EXR_OIIO", "1");
    write_image(path, img, o);
}

using test::same_pixels;

// What OIIO's reader makes of a file: spec (windows, channels, formats, attributes) and the
// samples in the file's types.
struct OiioView {
    OIIO::ImageSpec spec;
    std::vector<unsigned char> pixels;
};

OiioView read_oiio(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    OiioView v;
    v.spec = in->spec();
    v.pixels.resize(v.spec.image_bytes(true));
    REQUIRE(in->read_image(0, 0, 0, v.spec.nchannels, OIIO::TypeUnknown, v.pixels.data()));
    in->close();
    return v;
}

// Every attribute OIIO reports, as text, without the capture time when `undated`.
std::map<std::string, std::string> oiio_attributes(const OIIO::ImageSpec& s, bool undated) {
    std::map<std::string, std::string> out;
    for (const auto& p : s.extra_attribs)
        if (!(undated && p.name() == "DateTime"))
            out[p.name().string()] = p.type().c_str() + std::string("=") + p.get_string();
    return out;
}

void check_same_oiio(const OiioView& a, const OiioView& b, bool undated) {
    CHECK(a.spec.x == b.spec.x);
    CHECK(a.spec.y == b.spec.y);
    CHECK(a.spec.width == b.spec.width);
    CHECK(a.spec.height == b.spec.height);
    CHECK(a.spec.full_x == b.spec.full_x);
    CHECK(a.spec.full_y == b.spec.full_y);
    CHECK(a.spec.full_width == b.spec.full_width);
    CHECK(a.spec.full_height == b.spec.full_height);
    CHECK(a.spec.format == b.spec.format);
    CHECK(a.spec.channelformats == b.spec.channelformats);
    CHECK(a.spec.channelnames == b.spec.channelnames);
    CHECK(a.spec.alpha_channel == b.spec.alpha_channel);
    CHECK(a.spec.tile_width == b.spec.tile_width);
    CHECK(oiio_attributes(a.spec, undated) == oiio_attributes(b.spec, undated));
    REQUIRE(a.pixels.size() == b.pixels.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) differ += a.pixels[i] != b.pixels[i];
    CHECK(differ == 0);
}

void check_same_spec(const ImageSpec& a, const ImageSpec& b, bool undated) {
    CHECK(a.width == b.width);
    CHECK(a.height == b.height);
    CHECK(a.channel_names == b.channel_names);
    CHECK(a.alpha_channel == b.alpha_channel);
    CHECK(a.original_type == b.original_type);
    CHECK(a.data_window == b.data_window);
    CHECK(a.display_window == b.display_window);
    auto text = [&](std::map<std::string, std::string> m) {
        if (undated) m.erase("capDate");
        std::string t;
        for (const auto& [k, v] : m) t += k + "=" + v + "\n";
        return t;
    };
    CHECK(text(a.metadata) == text(b.metadata));
}

// Both files through both readers: the same pixels and spec. `own`: parvo wrote `ours` (its
// header differs from OIIO's in attribute order), else OIIO did (the same bytes when dated).
void check_same_files(const std::string& ours, const std::string& theirs, bool undated, bool own = true) {
    if (own || !undated) CHECK((test::slurp(ours) != test::slurp(theirs)) == own);
    const Image a = read_image(ours), b = read_image(theirs);
    check_same_spec(a.spec(), b.spec(), undated);
    CHECK(same_pixels(a, b));
    check_same_oiio(read_oiio(ours), read_oiio(theirs), undated);
}

// Samples in storage `t`: random bits for half and float (NaN payloads, infinities, denormals),
// the float specials around half's range, full-range integers.
Image sample_image(int w, int h, const std::vector<std::string>& names, DataType t, unsigned seed) {
    const int c = int(names.size());
    Image img(w, h, c, t);
    std::mt19937 rng(seed);
    const float specials[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity(), 65504.f, -65504.f, 65520.f, 5.96e-8f,
                              -6.1e-5f, 1e-40f, -0.f, 0.5f, 1.f, 3e38f, 0.3333f};
    auto* p = static_cast<unsigned char*>(img.raw());
    const std::size_t n = std::size_t(w) * h * c;
    for (std::size_t i = 0; i < n; ++i) {
        const uint32_t r = rng();
        switch (t) {
            case DataType::uint8: p[i] = uint8_t(r); break;
            case DataType::uint16: reinterpret_cast<uint16_t*>(p)[i] = uint16_t(r); break;
            case DataType::uint32: reinterpret_cast<uint32_t*>(p)[i] = i % 5 ? r : (i % 2 ? 0u : 0xffffffffu); break;
            case DataType::half: reinterpret_cast<uint16_t*>(p)[i] = uint16_t(r); break;
            case DataType::float32: {
                float v = i % 3 ? specials[r % std::size(specials)] : 0.f;
                if (i % 3 == 0) std::memcpy(&v, &r, 4);
                reinterpret_cast<float*>(p)[i] = v;
                break;
            }
            case DataType::float64:
                reinterpret_cast<double*>(p)[i] = i % 3 ? double(specials[r % std::size(specials)]) : double(r) * 1e-9;
                break;
        }
    }
    img.spec().channel_names = names;
    img.spec().alpha_channel = -1;
    for (int k = 0; k < c; ++k)
        if (names[std::size_t(k)] == "A") img.spec().alpha_channel = k;
    img.spec().original_type = t;
    img.spec().metadata["DateTime"] = "2024:01:02 03:04:05";
    return img;
}

const std::vector<std::vector<std::string>> channel_sets = {
    {"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}, {"R", "G", "B", "A", "Z"}, {"n.x", "n.y", "depth"},
    {"w1.R", "w0.R", "w1.G", "w0.G", "w1.B", "w0.B", "w1.A", "w0.A"}};

// File sizes of the same image through both writers, for the report at the end of the run.
std::map<std::string, std::pair<std::size_t, std::size_t>>& sizes() {
    static std::map<std::string, std::pair<std::size_t, std::size_t>> s;
    return s;
}

}  // namespace

TEST_CASE("exr writer: OIIO's samples for every storage, file type, channel set, compression and size",
          "[io][exr_write]") {
    const auto dir = test::temp_dir("exr_write_samples");
    const std::string ours = (dir / "ours.exr").string(), theirs = (dir / "oiio.exr").string();
    const std::pair<int, int> dims[] = {{1, 1}, {1, 37}, {37, 1}, {17, 33}, {4096, 3}, {23, 50}};
    unsigned seed = 0;
    for (DataType t : {DataType::uint8, DataType::uint16, DataType::uint32, DataType::half, DataType::float32,
                       DataType::float64})
        for (std::optional<DataType> as : {std::optional<DataType>{}, std::optional{DataType::half},
                                           std::optional{DataType::float32}, std::optional{DataType::uint32}})
            for (const char* comp : {"", "zip", "zips", "none", "pxr24"}) {
                const auto& names = channel_sets[seed % channel_sets.size()];
                const auto [w, h] = dims[seed % std::size(dims)];
                CAPTURE(int(t), as ? int(*as) : -1, comp, names.size(), w, h);
                const Image img = sample_image(w, h, names, t, ++seed);
                WriteOptions o;
                o.type = as;
                o.compression = comp;
                write_with(ours, img, false, o);
                write_with(theirs, img, true, o);
                // OIIO rounds to uint32 via double, and writes PXR24's 24-bit floats
                const DataType file = as ? *as : t;
                const bool to_float = file == DataType::float32 || file == DataType::float64;
                const bool own = !(as == DataType::uint32 && t != DataType::uint32) &&
                                 !(std::string(comp) == "pxr24" && to_float);
                check_same_files(ours, theirs, false, own);
            }
}

TEST_CASE("exr writer: every channel set at every size, heights across chunk boundaries", "[io][exr_write]") {
    const auto dir = test::temp_dir("exr_write_sizes");
    const std::string ours = (dir / "ours.exr").string(), theirs = (dir / "oiio.exr").string();
    unsigned seed = 100;
    for (const auto& names : channel_sets)
        for (auto [w, h] : {std::pair{1, 1}, {1, 300}, {300, 1}, {17, 33}, {4096, 17}, {5, 16}, {5, 31}, {64, 1000}})
            for (const char* comp : {"", "zips", "none", "pxr24"}) {
                CAPTURE(names.size(), w, h, comp);
                const Image img = sample_image(w, h, names, DataType::half, ++seed);
                WriteOptions o;
                o.compression = comp;
                write_with(ours, img, false, o);
                write_with(theirs, img, true, o);
                check_same_files(ours, theirs, false);
                const Image back = read_image(ours);  // half into half: as stored
                REQUIRE(back.channels() == img.channels());
                for (int c = 0; c < img.channels(); ++c) {
                    const auto& n = back.spec().channel_names;
                    const int at = int(std::find(n.begin(), n.end(), names[std::size_t(c)]) - n.begin());
                    REQUIRE(at < img.channels());
                    bool same = true;
                    for (int y = 0; y < h; ++y)
                        for (int x = 0; x < w; ++x)
                            same &= back.row<uint16_t>(y)[x * img.channels() + at] ==
                                    img.row<uint16_t>(y)[x * img.channels() + c];
                    CHECK(same);
                }
            }
}

TEST_CASE("exr writer: data and display windows, negative origins", "[io][exr_write]") {
    const auto dir = test::temp_dir("exr_write_windows");
    const std::string ours = (dir / "ours.exr").string(), theirs = (dir / "oiio.exr").string();
    const std::pair<Window, Window> windows[] = {
        {{-5, -7, 40, 21}, {0, 0, 30, 10}}, {{3, 2, 40, 21}, {-100, -50, 300, 200}}, {{0, 0, 40, 21}, {}},
        {{-40, -21, 40, 21}, {-40, -21, 40, 21}}, {{7, -3, 40, 21}, {5, 5, 1, 1}}, {{}, {2, 3, 0, 0}}};
    int k = 0;
    for (const auto& [dw, disp] : windows)
        for (const char* comp : {"", "zips"}) {
            CAPTURE(k++, comp);
            Image img = sample_image(40, 21, channel_sets[std::size_t(k) % channel_sets.size()], DataType::float32, k);
            img.spec().data_window = dw;
            img.spec().display_window = disp;
            WriteOptions o;
            o.compression = comp;
            write_with(ours, img, false, o);
            write_with(theirs, img, true, o);
            check_same_files(ours, theirs, false);
            if (dw.width > 0) CHECK(read_image(ours).spec().data_window == dw);
        }
}

TEST_CASE("exr writer: the header attributes OIIO writes from the metadata", "[io][exr_write]") {
    const auto dir = test::temp_dir("exr_write_meta");
    const std::string ours = (dir / "ours.exr").string(), theirs = (dir / "oiio.exr").string();
    const std::vector<std::map<std::string, std::string>> metas = {
        {},
        {{"Software", "parvo"}, {"wrapmodes", "periodic,clamp"}, {"parvo:sat", "{\"format\":\"x\"}"}},
        {{"DateTime", "2020:01:01 00:00:00"}, {"ImageDescription", "d"}, {"Copyright", "me"}, {"Artist", "a"}},
        {{"description", "lower"}, {"comments", "exr"}, {"owner", "o"}, {"capDate", "c"}, {"datetime", "x"}},
        {{"oiio:ColorSpace", "sRGB"}, {"OIIO:ColorSpace", "sRGB"}, {"Oiio:AverageColor", "0.5"}, {"oiio:SHA-1", "s"}},
        {{"compression", "piz"}, {"planarconfig", "contig"}, {"tiff:Compression", "5"}, {"PNG:x", "y"}},
        {{"jpeg:subsampling", "4:2:0"}, {"openexr:custom", "v"}, {"ResolutionUnit", "cm"}, {"Orientation", "1"}},
        {{"worldtocamera", "m"}, {"ExposureTime", "0.1"}, {"FNumber", "2"}, {"YResolution", "7"}, {"type", "t"}},
        {{"tiles", "t"}, {"chunkCount", "2"}, {"lineOrder", "x"}, {"dataWindow", "x"}, {"screenWindowWidth", "2"}},
        {{"Key", "1"}, {"Comment", std::string("a\0b", 3)}, {"x y", "spaced"}, {"wrapmode", "w"}},
        {{"ImageDescription", "first"}, {"comments", "second"}, {"Copyright", "c1"}, {"owner", "o1"}},
    };
    int k = 0;
    for (const auto& meta : metas)
        for (ColorSpace cs : {ColorSpace::linear, ColorSpace::srgb}) {
            CAPTURE(k++, int(cs));
            const DataType t = k % 2 ? DataType::half : DataType::uint8;
            Image img = sample_image(19, 7, channel_sets[std::size_t(k) % 4], t, unsigned(k));
            img.spec().metadata = meta;
            img.spec().colorspace = cs;
            img.spec().alpha_premultiplied = k % 3 == 0;
            const bool dated = meta.count("DateTime") || meta.count("datetime");
            write_with(ours, img, false);
            write_with(theirs, img, true);
            check_same_files(ours, theirs, !dated);
            const auto back = read_image(ours).spec().metadata;
            CHECK(back.count("capDate") == (dated ? 1u : 0u));  // no stamp of now: same input, same bytes
        }
}

TEST_CASE("exr writer: what only OIIO maps is written by OIIO", "[io][exr_write]") {
    const auto dir = test::temp_dir("exr_write_fallback");
    const std::string ours = (dir / "ours.exr").string(), theirs = (dir / "oiio.exr").string();
    auto check_oiio_wrote = [&](const Image& img, const WriteOptions& o) {
        write_with(ours, img, false, o);
        write_with(theirs, img, true, o);
        CHECK(test::slurp(ours) == test::slurp(theirs));  // a dated file: OIIO's bytes exactly
    };
    for (const auto& [k, v] : std::map<std::string, std::string>{{"textureformat", "Plain Texture"},
                                                                {"XResolution", "72"},
                                                                {"PixelAspectRatio", "2"},
                                                                {"openexr:lineOrder", "decreasingY"},
                                                                {"Compression", "none"},
                                                                {"name", "part"},
                                                                {"chromaticities", "x"},
                                                                {"exif:Make", "m"},
                                                                {"foo:bar", "x"},
                                                                {"KEY", "upper"}}) {  // with "key"
        CAPTURE(k);
        Image img = sample_image(23, 40, channel_sets[3], DataType::half, 3);
        img.spec().metadata[k] = v;
        img.spec().metadata["key"] = "lower";
        check_oiio_wrote(img, {});
    }
    const Image img = sample_image(23, 40, channel_sets[3], DataType::float32, 4);
    for (const char* comp : {"piz", "rle", "b44", "pxr24", "dwaa:45", "ZIP"}) {
        CAPTURE(comp);
        WriteOptions o;
        o.compression = comp;
        check_oiio_wrote(img, o);
    }
    WriteOptions u32;
    u32.type = DataType::uint32;  // from float: OIIO's rounding through double
    check_oiio_wrote(img, u32);
    WriteOptions tiled;
    tiled.tile_width = 16;
    check_oiio_wrote(img, tiled);
}

TEST_CASE("exr writer: uncompressed files are OIIO's byte for byte, zip files as small", "[io][exr_write]") {
    const auto dir = test::temp_dir("exr_write_bytes");
    const std::string ours = (dir / "ours.exr").string(), theirs = (dir / "oiio.exr").string();
    Image img(512, 300, 4, DataType::half);
    std::vector<float> row(512 * 4);
    std::mt19937 rng(5);
    std::normal_distribution<float> grain(0.f, 0.004f);
    for (int y = 0; y < 300; ++y) {  // smooth with film grain: a texture, not random bits
        for (int i = 0; i < 512 * 4; ++i)
            row[std::size_t(i)] =
                0.5f + 0.4f * std::sin(0.013f * float(i / 4) + 0.021f * float(y) + float(i % 4)) + grain(rng);
        img.set_row(y, row.data());
    }
    img.spec().original_type = DataType::half;
    img.spec().metadata = {{"DateTime", "2024:05:06 07:08:09"}, {"Software", "parvo"}};
    for (const char* comp : {"none", "zip", "zips", "pxr24"}) {
        CAPTURE(comp);
        WriteOptions o;
        o.compression = comp;
        write_with(ours, img, false, o);
        write_with(theirs, img, true, o);
        const std::size_t a = std::filesystem::file_size(ours), b = std::filesystem::file_size(theirs);
        sizes()[comp] = {a, b};
        if (std::string(comp) == "none") {
            // The same chunks; the headers differ in attribute order and the core's "type" (29 bytes).
            const std::size_t chunks = std::size_t(300) * (8 + 512 * 4 * 2);
            CHECK(a == b + 29);
            CHECK(test::slurp(ours).substr(a - chunks) == test::slurp(theirs).substr(b - chunks));
        } else {
            CHECK(std::abs(double(a) / double(b) - 1) < 0.04);
        }
        check_same_files(ours, theirs, false);
        const Image back = read_image(ours);  // half as stored, every codec lossless here
        CHECK(std::memcmp(back.raw(), img.raw(), img.bytes()) == 0);
    }
    // Running sums in two 32-bit words (a summed-area table's): PXR24's differences along x
    // leave the high words nearly constant, and both readers get the words back.
    Image sums(512, 40, 2, DataType::uint32);
    sums.spec().channel_names = {"w0.Y", "w1.Y"};
    sums.spec().original_type = DataType::uint32;
    sums.spec().metadata = img.spec().metadata;
    for (int y = 0; y < 40; ++y) {
        std::uint64_t s = std::uint64_t(y) << 33;
        for (int x = 0; x < 512; ++x) {
            s += std::uint64_t(rng() % 4096) << 20;
            sums.row<std::uint32_t>(y)[2 * x] = std::uint32_t(s);
            sums.row<std::uint32_t>(y)[2 * x + 1] = std::uint32_t(s >> 32);
        }
    }
    for (const char* comp : {"zip", "pxr24"}) {
        CAPTURE(comp);
        WriteOptions o;
        o.compression = comp;
        write_with(ours, sums, false, o);
        write_with(theirs, sums, true, o);
        sizes()[std::string("uint32 sums, ") + comp] = {std::filesystem::file_size(ours),
                                                       std::filesystem::file_size(theirs)};
        check_same_files(ours, theirs, false);
        for (const std::string& f : {ours, theirs}) {  // the words themselves, both files
            const Image back = read_image(f);
            REQUIRE(back.storage() == DataType::uint32);
            CHECK(std::memcmp(back.raw(), sums.raw(), sums.bytes()) == 0);
        }
    }
    CHECK(sizes()["uint32 sums, pxr24"].first < sizes()["uint32 sums, zip"].first * 3 / 4);
    for (const auto& [comp, s] : sizes()) WARN(comp << ": parvo " << s.first << " bytes, OIIO " << s.second);
}

TEST_CASE("exr writer: a failed write is an error naming the file and leaves nothing", "[io][exr_write]") {
    const auto dir = test::temp_dir("exr_write_fail");
    const std::string path = (dir / "big.exr").string();
    const Image img = sample_image(1024, 256, channel_sets[3], DataType::float32, 7);
    struct rlimit old{};
    REQUIRE(::getrlimit(RLIMIT_FSIZE, &old) == 0);
    const auto saved = std::signal(SIGXFSZ, SIG_IGN);  // over the limit: EFBIG, not a signal
    struct rlimit small = old;
    small.rlim_cur = 64 * 1024;
    REQUIRE(::setrlimit(RLIMIT_FSIZE, &small) == 0);
    std::vector<std::string> messages;
    for (const char* comp : {"none", "zip", "zips"}) {
        WriteOptions o;
        o.compression = comp;
        try {
            write_image(path, img, o);
            messages.push_back("written");
        } catch (const Error& e) {
            messages.push_back(e.what());
        }
    }
    ::setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, saved);
    const std::string want = path + ": " + std::strerror(EFBIG);
    CHECK(messages == std::vector<std::string>(3, want));
    CHECK(std::filesystem::is_empty(dir));  // neither the file nor its temporary
    CHECK_THROWS_AS(write_image((dir / "no" / "such.exr").string(), img), Error);
}

TEST_CASE("exr writer: standard output gets the file", "[io][exr_write]") {
    const auto dir = test::temp_dir("exr_write_stdout");
    const std::string path = (dir / "out.exr").string();
    const Image img = sample_image(45, 33, channel_sets[4], DataType::half, 9);
    WriteOptions o;
    o.format = "exr";
    test::stdout_to(path, [&] { write_image("-", img, o); });
    CHECK(same_pixels(read_image(path), img));
    CHECK(read_oiio(path).spec.nchannels == 5);
}

TEST_CASE("exr writer: rows that live elsewhere, written without a copy or copied for OIIO", "[io][exr_write]") {
    const auto dir = test::temp_dir("exr_write_rows");
    const int w = 70, h = 41, nc = 3, stride = (w + 5) * nc;  // padded rows, as a table with a border
    std::vector<uint32_t> memory(std::size_t(stride) * h);
    std::mt19937 rng(11);
    for (auto& v : memory) v = rng();
    ImageRows rows;
    rows.storage = DataType::uint32;
    rows.spec.width = w;
    rows.spec.height = h;
    rows.spec.channels = nc;
    rows.spec.channel_names = {"c", "b", "a"};
    rows.spec.original_type = DataType::uint32;
    rows.spec.data_window = rows.spec.display_window = Window{0, 0, w, h};
    rows.spec.metadata = {{"DateTime", "2024:01:02 03:04:05"}, {"parvo:layout", "padded"}};
    rows.row = [&](int y) { return static_cast<const void*>(memory.data() + std::size_t(y) * stride + 5 * nc); };
    Image img(rows.spec, DataType::uint32, Uninitialized{});
    for (int y = 0; y < h; ++y) std::memcpy(img.row<uint32_t>(y), rows.row(y), img.row_bytes());
    for (const char* name : {"rows.exr", "rows.tif"})
        for (bool oiio : {false, true}) {
            CAPTURE(name, oiio);
            const std::string a = (dir / name).string(), b = (dir / (std::string("image-") + name)).string();
            {
                const test::ScopedEnv env("PARVO_EXR_OIIO", oiio ? "1" : nullptr);
                write_image(a, rows);
                write_image(b, img);
            }
            CHECK(test::slurp(a) == test::slurp(b));  // the same writer either way
            const Image back = read_image(a);
            if (std::string(name) == "rows.tif") {  // TIFF keeps neither names nor order
                CHECK(same_pixels(back, img));
                continue;
            }
            CHECK(back.spec().channel_names == std::vector<std::string>{"a", "b", "c"});
            bool same = true;
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    for (int c = 0; c < nc; ++c)
                        same &= back.row<uint32_t>(y)[x * nc + c] == img.row<uint32_t>(y)[x * nc + (nc - 1 - c)];
            CHECK(same);
        }
}
