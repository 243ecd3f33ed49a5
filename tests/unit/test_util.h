// Helpers shared by the unit tests.
#pragma once
#include <parvo/image.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

namespace parvo::test {

// A fresh folder for one test's files, under the build tree.
inline std::filesystem::path temp_dir(const std::string& name) {
    const char* base = std::getenv("PARVO_TEST_TMP");
    std::filesystem::path p = std::filesystem::path(base ? base : "/tmp/parvo-test") / name;
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p;
}

// The shared corpus, or "" when absent (tests then SKIP visibly via WARN + return).
inline std::string corpus_dir() {
    if (const char* c = std::getenv("PARVO_CORPUS")) return c;
    auto p = std::filesystem::path(PARVO_SOURCE_DIR) / ".." / "shared" / "corpus";
    return std::filesystem::exists(p) ? std::filesystem::canonical(p).string() : "";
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
