// Fuzzes the image-load path every tool shares: bytes -> a file -> probe_image and read_image
// (format sniffing, OpenEXR's core decoder and parvo's size guards or OIIO's readers, the
// memory cap), then what every tool does next with the pixels (float rows, non-finite census).
// The only acceptable failure is parvo::Error naming the file.
#include <parvo/image.h>
#include <parvo/io.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>
#include <vector>

namespace {
const std::string& scratch() {
    // tmpfs: one rewrite per input at memory speed.
    static const std::string path = "/dev/shm/parvo-fuzz-" + std::to_string(::getpid());
    return path;
}

void fail(const char* what, const std::string& detail) {
    std::fprintf(stderr, "fuzz_read_image: %s: %s\n", what, detail.c_str());
    std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string& path = scratch();
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
    parvo::ReadOptions opt;
    opt.max_memory = std::size_t(64) << 20;  // headers may ask for more; the cap must say no
    try {
        const parvo::ImageInfo info = parvo::probe_image(path, opt);
        if (info.spec.width <= 0 || info.spec.height <= 0 || info.spec.channels <= 0) fail("probe", "empty image accepted");
    } catch (const parvo::Error& e) {
        if (std::string(e.what()).rfind(path + ": ", 0) != 0) fail("probe message does not name the file", e.what());
    }
    try {
        const parvo::Image img = parvo::read_image(path, opt);
        if (img.width() <= 0 || img.height() <= 0 || img.channels() <= 0) fail("read", "empty image accepted");
        if (img.bytes() != img.row_bytes() * std::size_t(img.height())) fail("read", "storage size mismatch");
        std::vector<float> row(std::size_t(img.width()) * std::size_t(img.channels()));
        for (int y = 0; y < img.height(); ++y) img.get_row(y, row.data());
        (void)parvo::find_nonfinite(img);
    } catch (const parvo::Error& e) {
        if (std::string(e.what()).rfind(path + ": ", 0) != 0) fail("read message does not name the file", e.what());
    }
    return 0;
}
