// Helpers shared by the unit tests.
#pragma once
#include <parvo/image.h>

#include <catch2/catch.hpp>

#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <unistd.h>

namespace parvo::test {

// Sets an environment variable for a scope and restores what was there (PARVO_*_OIIO forces
// OIIO's codecs; the [sat] suite also runs with PARVO_NO_SIMD or PARVO_NO_AVX512 set from outside).
class ScopedEnv {
public:
    ScopedEnv(const char* name, const char* value) : name_(name) {
        if (const char* old = std::getenv(name)) old_ = old, had_ = true;
        value ? ::setenv(name, value, 1) : ::unsetenv(name);
    }
    ~ScopedEnv() { had_ ? ::setenv(name_, old_.c_str(), 1) : ::unsetenv(name_); }
    ScopedEnv(const ScopedEnv&) = delete;
    ScopedEnv& operator=(const ScopedEnv&) = delete;

private:
    const char* name_;
    std::string old_;
    bool had_ = false;
};

// A w×h float image of nc channels, each value uniform in [0, 1) from `seed`.
inline Image uniform_noise(int w, int h, int nc, unsigned seed) {
    Image img(w, h, nc, DataType::float32);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) img.set(x, y, c, u(rng));
    return img;
}

// The same storage and the same bytes.
inline bool same_pixels(const Image& a, const Image& b) {
    return a.storage() == b.storage() && a.bytes() == b.bytes() && std::memcmp(a.raw(), b.raw(), a.bytes()) == 0;
}

// Runs `f` with standard output going to the file `path` (created or truncated).
inline void stdout_to(const std::string& path, const std::function<void()>& f) {
    const int saved = ::dup(1), fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    REQUIRE((saved >= 0 && fd >= 0));
    ::dup2(fd, 1);
    ::close(fd);
    try {
        f();
    } catch (...) {
        ::dup2(saved, 1);
        ::close(saved);
        throw;
    }
    ::dup2(saved, 1);
    ::close(saved);
}

// A fresh folder for one test's files, under the build tree.
inline std::filesystem::path temp_dir(const std::string& name) {
    const char* base = std::getenv("PARVO_TEST_TMP");
    std::filesystem::path p = std::filesystem::path(base ? base : "/tmp/parvo-test") / name;
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p;
}

// The shared corpus: $PARVO_CORPUS (ctest sets it to the folder tests/CMakeLists.txt found),
// else ../shared/corpus beside the source tree; "" when neither is set or there.
inline std::string corpus_dir() {
    if (const char* c = std::getenv("PARVO_CORPUS")) return c;
    auto p = std::filesystem::path(PARVO_SOURCE_DIR) / ".." / "shared" / "corpus";
    return std::filesystem::exists(p) ? std::filesystem::canonical(p).string() : "";
}

// Exit status of a run in which some case was skipped and none failed (main.cpp); ctest reports
// it as Skipped for the cases tagged [corpus] (SKIP_RETURN_CODE, tests/CMakeLists.txt).
constexpr int kSkipExit = 77;

// How many cases of this run were skipped.
inline int& skipped_cases() {
    static int n = 0;
    return n;
}

// The corpus file or folder `relative` (e.g. "openexr-images/Damaged"), or "" when it is absent:
// the case is then counted as skipped and must return at once,
//     const std::string dir = test::corpus_path("openexr-images/Damaged");
//     if (dir.empty()) return;  // skipped
// so its process exits kSkipExit instead of passing. Only for cases tagged [corpus].
inline std::string corpus_path(const std::string& relative) {
    const std::string root = corpus_dir();
    const std::filesystem::path p = std::filesystem::path(root) / relative;
    if (!root.empty() && std::filesystem::exists(p)) return p.string();
    WARN("SKIPPED: the corpus has no " << relative << " (looked in '" << root
                                       << "'; set PARVO_CORPUS or place it at ../shared/corpus)");
    ++skipped_cases();
    return "";
}

inline Image random_image(int w, int h, int c, DataType t, unsigned seed = 1) {
    Image img(w, h, c, t);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<float> row(std::size_t(w) * c);
    for (int y = 0; y < h; ++y) {
        for (auto& v : row) v = u(rng);
        img.set_row(y, row.data());
    }
    return img;
}

}  // namespace parvo::test
