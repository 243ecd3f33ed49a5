// Image I/O: round trips of every type and size, the errors bad inputs get, the memory cap.
#include "craft.h"
#include "test_util.h"

#include <parvo/io.h>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>

#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace parvo;
namespace fs = std::filesystem;

namespace {

bool same_pixels(const Image& a, const Image& b) {
    if (a.width() != b.width() || a.height() != b.height() || a.channels() != b.channels()) return false;
    std::vector<double> ra(std::size_t(a.width()) * a.channels()), rb(ra.size());
    for (int y = 0; y < a.height(); ++y) {
        a.get_row(y, ra.data());
        b.get_row(y, rb.data());
        if (ra != rb) return false;
    }
    return true;
}

// EXR keeps channels sorted by name: compare channel by channel name.
bool same_pixels_by_name(const Image& a, const Image& b) {
    if (a.width() != b.width() || a.height() != b.height() || a.channels() != b.channels()) return false;
    for (int ca = 0; ca < a.channels(); ++ca) {
        const auto& names = b.spec().channel_names;
        const auto it = std::find(names.begin(), names.end(), a.spec().channel_names[std::size_t(ca)]);
        if (it == names.end()) return false;
        const int cb = int(it - names.begin());
        for (int y = 0; y < a.height(); ++y)
            for (int x = 0; x < a.width(); ++x)
                if (a.get(x, y, ca) != b.get(x, y, cb)) return false;
    }
    return true;
}

// The message must name the file, then say why.
void require_error_naming(const std::string& path, const std::function<void()>& f, const std::string& reason = "") {
    try {
        f();
        FAIL("no error for " << path);
    } catch (const Error& e) {
        const std::string what = e.what();
        INFO(what);
        REQUIRE(what.rfind(path + ": ", 0) == 0);
        REQUIRE(what.size() > path.size() + 3);
        REQUIRE(what.find('\n') == std::string::npos);
        if (!reason.empty()) REQUIRE(what.find(reason) != std::string::npos);
    }
}

void require_read_error(const std::string& path, const std::string& reason = "", ReadOptions opt = {}) {
    require_error_naming(path, [&] { read_image(path, opt); }, reason);
    require_error_naming(path, [&] { probe_image(path, opt); }, reason);
}

}  // namespace

TEST_CASE("every storage type round-trips exactly through the formats that hold it", "[io]") {
    const auto dir = test::temp_dir("io_types");
    const std::pair<const char*, DataType> cases[] = {
        {"png", DataType::uint8},    {"png", DataType::uint16},  {"tif", DataType::uint8},
        {"tif", DataType::uint16},   {"tif", DataType::uint32},  {"tif", DataType::float32},
        {"tif", DataType::float64},  {"exr", DataType::half},    {"exr", DataType::float32},
        {"exr", DataType::uint32},   {"tif", DataType::half}};
    const int sizes[][2] = {{1, 1}, {1, 17}, {17, 1}, {13, 7}, {61, 37}};
    for (const auto& [ext, type] : cases)
        for (const auto& sz : sizes)
            for (int c = 1; c <= 4; ++c) {
                const std::string f = (dir / fmt::format("t_{}x{}_{}_{}.{}", sz[0], sz[1], c, to_string(type), ext)).string();
                INFO(f);
                const Image img = test::random_image(sz[0], sz[1], c, type, unsigned(c * 7 + sz[0]));
                write_image(f, img);
                if (type == DataType::float64 && sz[1] == 1) {  // OIIO 2.4 misreads these: refused
                    REQUIRE_THROWS_WITH(read_image(f), Catch::Contains("reads it as zeros"));
                    continue;
                }
                const Image back = read_image(f);
                REQUIRE(same_pixels(img, back));
                const ImageInfo info = probe_image(f);
                REQUIRE(info.spec.width == sz[0]);
                REQUIRE(info.spec.height == sz[1]);
                REQUIRE(info.spec.channels == c);
            }
}

TEST_CASE("signed integer files OIIO reads are widened to float", "[io]") {
    const auto dir = test::temp_dir("io_signed");
    const std::pair<OIIO::TypeDesc, double> cases[] = {
        {OIIO::TypeDesc::INT8, 127.0}, {OIIO::TypeDesc::INT16, 32767.0}, {OIIO::TypeDesc::INT32, 2147483647.0}};
    for (const auto& [type, scale] : cases) {
        const std::string f = (dir / (std::string("s_") + type.c_str() + ".tif")).string();
        INFO(f);
        OIIO::ImageSpec spec(5, 3, 1, type);
        std::vector<double> v(15);
        for (int i = 0; i < 15; ++i) v[std::size_t(i)] = std::round((i - 7) / 7.0 * scale) / scale;
        auto out = OIIO::ImageOutput::create(f);
        REQUIRE(out->open(f, spec));
        REQUIRE(out->write_image(OIIO::TypeDesc::DOUBLE, v.data()));
        REQUIRE(out->close());
        const Image img = read_image(f);
        REQUIRE(img.storage() == DataType::float32);
        for (int i = 0; i < 15; ++i) REQUIRE(img.get(i % 5, i / 5, 0) == Approx(v[std::size_t(i)]).margin(1e-6));
    }
}

TEST_CASE("a file with more channels than OIIO's default limit reads", "[io]") {
    const auto dir = test::temp_dir("io_channels");
    const std::string f = (dir / "many.exr").string();
    const Image img = test::random_image(3, 2, 1500, DataType::half);
    write_image(f, img);
    REQUIRE(same_pixels_by_name(img, read_image(f)));
    const std::string t = (dir / "seven.tif").string();
    const Image img7 = test::random_image(9, 4, 7, DataType::uint16);
    write_image(t, img7);
    REQUIRE(same_pixels(img7, read_image(t)));
}

TEST_CASE("the memory cap refuses an image before allocating it, saying how much it needs", "[io]") {
    const auto dir = test::temp_dir("io_cap");
    const std::string f = (dir / "rgba.exr").string();
    write_image(f, test::random_image(64, 64, 4, DataType::float32));
    ReadOptions small;
    small.max_memory = 10000;
    require_read_error(f, "needs", small);
    require_read_error(f, "over the memory cap", small);
    ReadOptions enough;
    enough.max_memory = 1 << 20;
    REQUIRE(read_image(f, enough).width() == 64);
}

TEST_CASE("headers claiming a million by a million pixels are refused before allocation", "[io]") {
    const auto dir = test::temp_dir("io_huge");
    const Image small = test::random_image(8, 8, 3, DataType::uint8);
    const std::string png = (dir / "src.png").string(), jpg = (dir / "src.jpg").string(),
                      tif = (dir / "src.tif").string(), exr = (dir / "src.exr").string();
    write_image(png, small);
    write_image(jpg, small);
    write_image(tif, small);
    write_image(exr, small.converted(DataType::half));
    const std::string hpng = (dir / "huge.png").string(), hjpg = (dir / "huge.jpg").string(),
                      htif = (dir / "huge.tif").string(), hexr = (dir / "huge.exr").string();
    test::spit(hpng, test::png_claiming(test::slurp(png), 1000000, 1000000));
    test::spit(hjpg, test::jpeg_claiming(test::slurp(jpg), 65500, 65500));
    test::spit(htif, test::tiff_claiming(test::slurp(tif), 1000000, 1000000));
    test::spit(hexr, test::exr_claiming(test::slurp(exr), 0, 0, 999999, 999999));
    ReadOptions cap;
    cap.max_memory = std::size_t(1) << 30;  // 65500^2 JPEG (12 GiB) exceeds it on any machine
    for (const auto& f : {hpng, hjpg, htif, hexr}) require_read_error(f, "MiB, over the memory cap", cap);
    require_read_error(hexr, "needs 5722046 MiB");  // 1e12 pixels x 3 half channels
}

TEST_CASE("0x0 images are refused", "[io]") {
    const auto dir = test::temp_dir("io_empty");
    const Image small = test::random_image(4, 4, 3, DataType::uint8);
    const std::string png = (dir / "src.png").string(), exr = (dir / "src.exr").string();
    write_image(png, small);
    write_image(exr, small.converted(DataType::half));
    const std::string zpng = (dir / "zero.png").string(), zexr = (dir / "zero.exr").string();
    test::spit(zpng, test::png_claiming(test::slurp(png), 0, 0));
    test::spit(zexr, test::exr_claiming(test::slurp(exr), 0, 0, -1, -1));
    require_read_error(zpng);
    require_read_error(zexr, "data window");
    REQUIRE_THROWS_AS(Image(0, 0, 3), Error);
}

TEST_CASE("deep images are refused clearly", "[io]") {
    const auto dir = test::temp_dir("io_deep");
    const std::string f = (dir / "deep.exr").string();
    OIIO::ImageSpec spec(4, 4, 2, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"Z", "A"};
    spec.deep = true;
    OIIO::DeepData dd(spec);
    for (int p = 0; p < 16; ++p) dd.set_samples(p, 1);
    auto out = OIIO::ImageOutput::create(f);
    REQUIRE(out->open(f, spec));
    REQUIRE(out->write_deep_image(dd));
    REQUIRE(out->close());
    require_read_error(f, "deep images are not supported");
}

TEST_CASE("missing, empty, directory and misnamed inputs get an error naming them", "[io]") {
    const auto dir = test::temp_dir("io_bad_inputs");
    const std::string png = (dir / "good.png").string();
    write_image(png, test::random_image(5, 5, 3, DataType::uint8));
    require_read_error((dir / "missing.png").string(), "No such file or directory");
    require_read_error(dir.string(), "is a directory");
    const std::string empty = (dir / "empty.exr").string();
    test::spit(empty, "");
    require_read_error(empty, "empty file");
    const std::string misnamed = (dir / "really_png.exr").string();
    test::spit(misnamed, test::slurp(png));
    require_read_error(misnamed, "the contents are png but the name ends in .exr");
    const std::string text = (dir / "text.png").string();
    test::spit(text, "this is not an image\n");
    require_read_error(text);
    const std::string unknown = (dir / "notes.xyz").string();
    test::spit(unknown, "hello");
    require_read_error(unknown, ".xyz is not an image format");
    const std::string noext = (dir / "noext").string();
    test::spit(noext, "hello");
    require_read_error(noext, "not an image format parvo recognises");
    // Without an extension the contents decide.
    const std::string bare = (dir / "bare").string();
    test::spit(bare, test::slurp(png));
    REQUIRE(read_image(bare).width() == 5);
    require_read_error("/dev/null", "not a regular file");
}

TEST_CASE("unreadable files are refused with the system's reason", "[io]") {
    const auto dir = test::temp_dir("io_perm");
    const std::string f = (dir / "secret.png").string();
    write_image(f, test::random_image(5, 5, 3, DataType::uint8));
    REQUIRE(::chmod(f.c_str(), 0) == 0);
    if (::geteuid() != 0) {
        require_read_error(f, "Permission denied");
        return;
    }
    // root reads anything: check from a child that drops to nobody (65534).
    ::chmod(dir.c_str(), 0755);
    const pid_t pid = ::fork();
    if (pid == 0) {
        if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(3);
        try {
            read_image(f);
        } catch (const Error& e) {
            const std::string what = e.what();
            ::_exit(what == f + ": Permission denied" ? 0 : 2);
        }
        ::_exit(1);
    }
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    REQUIRE(WIFEXITED(status));
    REQUIRE(WEXITSTATUS(status) == 0);
}

TEST_CASE("standard input and named pipes are read through a capped temporary copy, once per process", "[io]") {
    const auto dir = test::temp_dir("io_stream");
    const std::string png = (dir / "good.png").string();
    const Image img = test::random_image(7, 3, 4, DataType::uint8);
    write_image(png, img);
    const std::string bytes = test::slurp(png);

    const std::string fifo = (dir / "pipe").string();
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    std::thread writer([&] {
        std::ofstream w(fifo, std::ios::binary);  // not spit(): that replaces the path
        w.write(bytes.data(), std::streamsize(bytes.size()));
    });
    const Image back = read_image(fifo);
    writer.join();
    REQUIRE(same_pixels(img, back));
    // A second read of the same pipe reads the process's copy (a probe, then the pixels).
    REQUIRE(same_pixels(img, read_image(fifo)));
    // The cap holds on a pipe too (spliced, not read through a buffer).
    const std::string fifo2 = (dir / "pipe2").string();
    REQUIRE(::mkfifo(fifo2.c_str(), 0600) == 0);
    std::thread again([&] {
        std::ofstream w(fifo2, std::ios::binary);
        w.write(bytes.data(), std::streamsize(bytes.size()));
    });
    ReadOptions capped;
    capped.max_memory = 100;
    std::string pipe_error;
    try {
        read_image(fifo2, capped);
    } catch (const Error& e) {
        pipe_error = e.what();
    }
    again.join();
    REQUIRE(pipe_error.find("input is larger than the memory cap") != std::string::npos);

    // Standard input: point fd 0 at the file for the call.
    const int saved = ::dup(0);
    const int fd = ::open(png.c_str(), O_RDONLY);
    ::dup2(fd, 0);
    ::close(fd);
    Image from_stdin;
    std::string error;
    try {
        from_stdin = read_image("-");
        ::lseek(0, 0, SEEK_SET);
        ReadOptions tiny;
        tiny.max_memory = 100;
        read_image("-", tiny);
    } catch (const Error& e) {
        error = e.what();
    }
    ::dup2(saved, 0);
    ::close(saved);
    REQUIRE(same_pixels(img, from_stdin));
    REQUIRE(error.rfind("<stdin>: input is larger than the memory cap", 0) == 0);
}

TEST_CASE("memory sizes parse with units and reject everything else", "[io]") {
    REQUIRE(parse_memory_size("1000000") == 1000000);
    REQUIRE(parse_memory_size("512M") == std::size_t(512) << 20);
    REQUIRE(parse_memory_size("4G") == std::size_t(4) << 30);
    REQUIRE(parse_memory_size("1.5K") == 1536);
    REQUIRE(parse_memory_size("2GiB") == std::size_t(2) << 30);
    for (const char* bad : {"", "M", "-1G", "0", "0.1", "nan", "inf", "1e9", "0x10", " 5", "5 M", "5MB", "1e400",
                            "99999999999999999999G", "1..2"})
        REQUIRE_THROWS_AS(parse_memory_size(bad), UsageError);
    REQUIRE(default_memory_cap() > std::size_t(64) << 20);
}

TEST_CASE("probe_image reports format, subimages and MIP levels without reading pixels", "[io]") {
    const auto dir = test::temp_dir("io_probe");
    const std::string f = (dir / "tiled.exr").string();
    WriteOptions wo;
    wo.tile_width = 16;
    write_image(f, test::random_image(40, 24, 3, DataType::half), wo);
    const ImageInfo info = probe_image(f);
    REQUIRE(info.format == "openexr");
    REQUIRE(info.tiled);
    REQUIRE(info.subimages == 1);
    REQUIRE(info.levels.size() == 1);
    REQUIRE(info.spec.original_type == DataType::half);
}
