// AtomicOutput and refuse_overwriting_input: what a destination looks like after success,
// failure and parallel use. Killing writers (kill -9, SIGTERM) and full disks are tested from
// the shell in tests/cli/atomic_output.sh.
#include "craft.h"
#include "test_util.h"

#include <parvo/io.h>

#include <catch2/catch.hpp>

#include <set>
#include <sys/stat.h>
#include <thread>
#include <unistd.h>

using namespace parvo;
namespace fs = std::filesystem;

namespace {
std::vector<std::string> entries(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
}
mode_t mode_of(const std::string& p) {
    struct stat st{};
    ::stat(p.c_str(), &st);
    return st.st_mode & 07777;
}
}  // namespace

TEST_CASE("a committed output appears whole, with the umask's or the old file's permissions", "[io][atomic]") {
    const auto dir = test::temp_dir("atomic_commit");
    const std::string dest = (dir / "out.png").string();
    const mode_t old_mask = ::umask(022);
    write_image(dest, test::random_image(9, 9, 3, DataType::uint8));
    ::umask(old_mask);
    REQUIRE(mode_of(dest) == 0644);
    REQUIRE(entries(dir) == std::vector<std::string>{"out.png"});
    ::chmod(dest.c_str(), 0600);
    write_image(dest, test::random_image(9, 9, 3, DataType::uint8, 2));
    REQUIRE(mode_of(dest) == 0600);
    REQUIRE(entries(dir) == std::vector<std::string>{"out.png"});
}

TEST_CASE("an output never committed leaves the destination as it was and no temporary", "[io][atomic]") {
    const auto dir = test::temp_dir("atomic_abort");
    const std::string dest = (dir / "keep.txt").string();
    test::spit(dest, "old contents");
    {
        AtomicOutput out(dest);
        REQUIRE(fs::path(out.path()).parent_path() == dir);
        REQUIRE(out.path() != dest);
        test::spit(out.path(), "half-written new conte");
    }  // destroyed as if an exception had passed
    REQUIRE(test::slurp(dest) == "old contents");
    REQUIRE(entries(dir) == std::vector<std::string>{"keep.txt"});

    // A failing write_image (no writer for .xyz) behaves the same.
    const std::string bad = (dir / "image.xyz").string();
    REQUIRE_THROWS_AS(write_image(bad, test::random_image(4, 4, 3, DataType::uint8)), Error);
    REQUIRE(entries(dir) == std::vector<std::string>{"keep.txt"});
}

TEST_CASE("destinations that cannot be written are errors naming them", "[io][atomic]") {
    const auto dir = test::temp_dir("atomic_bad_dest");
    const Image img = test::random_image(4, 4, 3, DataType::uint8);
    try {
        write_image(dir.string(), img);
        FAIL("wrote over a directory");
    } catch (const Error& e) {
        REQUIRE(std::string(e.what()) == dir.string() + ": is a directory");
    }
    const std::string missing = (dir / "no" / "such" / "out.png").string();
    try {
        write_image(missing, img);
        FAIL("wrote into a missing folder");
    } catch (const Error& e) {
        REQUIRE(std::string(e.what()).rfind(missing + ": cannot write beside it", 0) == 0);
        REQUIRE(std::string(e.what()).find("No such file or directory") != std::string::npos);
    }
    REQUIRE_THROWS_AS(AtomicOutput(""), UsageError);
    REQUIRE_THROWS_AS(AtomicOutput(dir.string() + "/"), Error);
}

TEST_CASE("temporary names never collide, even from many threads at once", "[io][atomic]") {
    const auto dir = test::temp_dir("atomic_names");
    const std::string dest = (dir / "same.exr").string();
    std::vector<std::vector<std::string>> seen(8);
    {
        std::vector<std::unique_ptr<AtomicOutput>> outs[8];
        std::vector<std::thread> threads;
        for (int t = 0; t < 8; ++t)
            threads.emplace_back([&, t] {
                for (int i = 0; i < 60; ++i) {
                    outs[t].push_back(std::make_unique<AtomicOutput>(dest));
                    seen[std::size_t(t)].push_back(outs[t].back()->path());
                }
            });
        for (auto& th : threads) th.join();
        std::set<std::string> all;
        for (const auto& v : seen) all.insert(v.begin(), v.end());
        REQUIRE(all.size() == 480);
        REQUIRE(entries(dir).size() == 480);
        for (const auto& p : all) REQUIRE(file_extension(p) == "exr");
    }
    REQUIRE(entries(dir).empty());
}

TEST_CASE("long destination names still get a temporary beside them", "[io][atomic]") {
    const auto dir = test::temp_dir("atomic_long");
    const std::string dest = (dir / (std::string(240, 'n') + ".png")).string();
    write_image(dest, test::random_image(3, 3, 1, DataType::uint8));
    REQUIRE(fs::exists(dest));
    REQUIRE(entries(dir).size() == 1);
}

TEST_CASE("an output naming an input is refused, through links too", "[io][atomic]") {
    const auto dir = test::temp_dir("atomic_same");
    const std::string a = (dir / "a.png").string(), b = (dir / "b.png").string();
    write_image(a, test::random_image(3, 3, 3, DataType::uint8));
    REQUIRE_THROWS_AS(refuse_overwriting_input({a}, a), UsageError);
    REQUIRE_THROWS_AS(refuse_overwriting_input({b, a}, (dir / "." / "a.png").string()), UsageError);
    fs::create_symlink(a, dir / "link.png");
    fs::create_hard_link(a, dir / "hard.png");
    REQUIRE_THROWS_AS(refuse_overwriting_input({(dir / "link.png").string()}, a), UsageError);
    REQUIRE_THROWS_AS(refuse_overwriting_input({a}, (dir / "hard.png").string()), UsageError);
    REQUIRE_NOTHROW(refuse_overwriting_input({a}, b));
    REQUIRE_NOTHROW(refuse_overwriting_input({"-"}, "-"));
    try {
        refuse_overwriting_input({a}, a);
    } catch (const UsageError& e) {
        REQUIRE(std::string(e.what()) == a + ": output would overwrite input " + a);
    }
}
