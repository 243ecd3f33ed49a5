// Helpers shared by the unit tests.
#pragma once
#include <parvo/image.h>

#include <catch2/catch.hpp>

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
