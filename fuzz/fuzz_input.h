// Shared by the harnesses: the fuzzer's bytes as a file on tmpfs (the tools read paths), and the
// one acceptable failure, parvo::Error naming that file.
#pragma once
#include <parvo/error.h>
#include <parvo/io.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace parvo_fuzz {

// /dev/shm/parvo-fuzz-PID-TAG.EXT, rewritten with each input.
inline std::string write_input(const uint8_t* data, size_t size, const std::string& tag) {
    const std::string path = "/dev/shm/parvo-fuzz-" + std::to_string(::getpid()) + "-" + tag;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
    return path;
}

[[noreturn]] inline void fail(const std::string& what) {
    std::fprintf(stderr, "parvo fuzz harness: %s\n", what.c_str());
    std::abort();
}

// A refusal must be one line naming `path` (or, for outputs, `out`).
inline void check_error(const parvo::Error& e, const std::string& path, const std::string& out = "") {
    const std::string m = e.what();
    if (m.find('\n') != std::string::npos) fail("multi-line message: " + m);
    if (m.rfind(path + ": ", 0) != 0 && (out.empty() || m.rfind(out + ": ", 0) != 0))
        fail("message does not name the file: " + m);
}

// Small inputs only: the cap makes every header claiming more a refusal, keeping runs fast.
inline parvo::ReadOptions small_read(parvo::ReadOptions r = {}) {
    r.max_memory = std::size_t(4) << 20;
    return r;
}

}  // namespace parvo_fuzz
