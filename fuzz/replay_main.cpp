// A harness without libFuzzer: runs LLVMFuzzerTestOneInput on each file named, so the inputs the
// fuzzers found (tests/fuzz/HARNESS/) replay in every build and ctest run. A harness aborts on
// a broken rule; this exits 0 when every input passed.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s INPUT...\n", argv[0]);
        return 2;
    }
    for (int i = 1; i < argc; ++i) {
        std::ifstream f(argv[i], std::ios::binary);
        if (!f) {
            std::fprintf(stderr, "%s: cannot read %s\n", argv[0], argv[i]);
            return 1;
        }
        const std::vector<char> bytes{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
        std::fprintf(stderr, "replaying %s (%zu bytes)\n", argv[i], bytes.size());
        LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    }
    // The harnesses' scratch files (fuzz_input.h names them by process id).
    const std::string mine = "parvo-fuzz-" + std::to_string(::getpid()) + "-";
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/dev/shm", ec))
        if (e.path().filename().string().rfind(mine, 0) == 0) std::filesystem::remove_all(e.path(), ec);
    std::printf("%d inputs replayed, every rule held\n", argc - 1);
    return 0;
}
