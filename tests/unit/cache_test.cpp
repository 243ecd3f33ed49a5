// The shared cache (cache.h) and the key its command-line front computes (cache_options.h).
#include <parvo/cache.h>

#include <parvo/build_key.h>
#include <parvo/error.h>
#include <parvo_cli/cache_options.h>

#include "test_util.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <thread>

using namespace parvo;
namespace fs = std::filesystem;

namespace {

void put(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }
std::string get(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), {}};
}

// The key of `args` (after the program name) on a command line shaped like mkmip's.
std::string key_of(std::vector<std::string> args, const cli::CacheFiles& files = {}) {
    CLI::App app("test", "mkmip");
    std::vector<std::string> in;
    std::string out, report, filter = "box";
    int threads = 0;
    app.add_option("input", in);
    app.add_option("-o,--output", out);
    app.add_option("-f,--filter", filter);
    app.add_option("-j,--threads", threads);
    app.add_option("--report", report);
    args.insert(args.begin(), "mkmip");
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    app.parse(int(argv.size()), argv.data());
    return cli::cache_key(app, files);
}

const std::string kA = "0123456789abcdef0123456789abcdef", kB = "fedcba9876543210fedcba9876543210";

}  // namespace

TEST_CASE("cache key: input bytes and options count, not -o, threads or the report", "[cache]") {
    const fs::path d = test::temp_dir("cache_key");
    put(d / "a.png", "abc"), put(d / "b.png", "abd"), put(d / "c.png", "abc");
    const std::string a = (d / "a.png").string(), b = (d / "b.png").string(), c = (d / "c.png").string();
    const std::string k = key_of({a, "-o", "x.tx"});
    CHECK(k.size() == 32);
    CHECK(k == key_of({a, "-o", (d / "elsewhere.tx").string(), "-j", "3", "--report", "r.json"}));
    CHECK(k == key_of({c, "-o", "x.tx"}));  // the same bytes under another name
    CHECK(k != key_of({b, "-o", "x.tx"}));
    CHECK(k != key_of({a, "-o", "x.tx", "-f", "lanczos3"}));
    CHECK(k != key_of({a, "-o", "x.exr"}, {{}, {"x.exr"}}));  // the output's format
    CHECK(key_of({a, "-o", "x.tx"}, {{b}, {"x.tx"}}) != key_of({a, "-o", "x.tx"}, {{c}, {"x.tx"}}));  // declared inputs
    put(d / "a.png", "abz");
    CHECK(k != key_of({a, "-o", "x.tx"}));
    BuildKey v = make_build_key("mkmip", "", {a});  // the version is a field of the key
    const std::string before = v.digest();
    v.version = "9.9.9";
    CHECK(v.digest() != before);
}

TEST_CASE("cache: a miss, an insert, a hit with the same bytes under new names", "[cache]") {
    const fs::path d = test::temp_dir("cache_basic");
    const BuildCache cache((d / "c").string());
    put(d / "one", "first output"), put(d / "two", "second");
    CHECK_FALSE(cache.fetch(kA, {(d / "x").string()}));
    CHECK_FALSE(fs::exists(d / "x"));
    cache.insert(kA, {(d / "one").string(), (d / "two").string()});
    CHECK(cache.usage().entries == 1);
    CHECK(cache.usage().bytes == 18);
    CHECK_FALSE(cache.fetch(kA, {(d / "y").string()}));  // another file count is not this entry
    REQUIRE(cache.fetch(kA, {(d / "p").string(), (d / "q").string()}));
    CHECK(get(d / "p") == "first output");
    CHECK(get(d / "q") == "second");
    cache.insert(kA, {(d / "one").string(), (d / "two").string()});  // again: kept, no second entry
    CHECK(cache.usage().entries == 1);
    CHECK_THROWS_AS(cache.fetch("../../etc", {(d / "z").string()}), Error);  // not a key: no path games
    CHECK(fs::is_empty(d / "c" / "tmp"));
}

TEST_CASE("cache: a damaged entry is a miss and is removed", "[cache]") {
    const fs::path d = test::temp_dir("cache_damage");
    const BuildCache cache((d / "c").string());
    put(d / "one", "0123456789");
    cache.insert(kA, {(d / "one").string()});
    fs::remove(d / "one");  // the entry holds the bytes even when the output is gone
    const fs::path stored = fs::path(cache.entry_path(kA)) / "0";
    fs::resize_file(stored, 4);  // truncated
    CHECK_FALSE(cache.fetch(kA, {(d / "out").string()}));
    CHECK_FALSE(fs::exists(d / "out"));
    CHECK_FALSE(fs::exists(cache.entry_path(kA)));
    put(d / "one", "0123456789");
    cache.insert(kA, {(d / "one").string()});
    put(fs::path(cache.entry_path(kA)) / "0", "0123456780");  // same size, other bytes (shared inode edited)
    CHECK_FALSE(cache.fetch(kA, {(d / "out").string()}));
}

TEST_CASE("cache: eviction keeps the most recently used within the limit", "[cache]") {
    const fs::path d = test::temp_dir("cache_evict");
    const std::string dir = (d / "c").string();
    put(d / "f", std::string(100, 'x'));
    const std::string keys[] = {kA, kB, "00000000000000000000000000000001"};
    for (const std::string& k : keys) {
        BuildCache(dir).insert(k, {(d / "f").string()});
        std::this_thread::sleep_for(std::chrono::milliseconds(20));  // distinct mtimes
    }
    REQUIRE(BuildCache(dir).fetch(kA, {(d / "g").string()}));  // kA is now the most recent
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const BuildCache small(dir, 250);
    CHECK(small.evict() == 1);
    CHECK(fs::exists(small.entry_path(kA)));
    CHECK_FALSE(fs::exists(small.entry_path(kB)));  // the least recently used went
    CHECK(fs::exists(small.entry_path(keys[2])));
    const BuildCache tiny(dir, 50);
    tiny.insert(kB, {(d / "f").string()});  // over the limit alone: the new entry stays
    CHECK(tiny.usage().entries == 1);
    CHECK(fs::exists(tiny.entry_path(kB)));
}

TEST_CASE("cache: concurrent inserts of one key and fetches never see a partial entry", "[cache]") {
    const fs::path d = test::temp_dir("cache_race");
    const std::string dir = (d / "c").string();
    const std::string bytes(1 << 20, 'p');
    put(d / "f", bytes);
    std::vector<std::thread> ts;
    std::atomic<int> bad{0};
    for (int t = 0; t < 4; ++t)
        ts.emplace_back([&, t] {
            for (int i = 0; i < 10; ++i) {
                const BuildCache c(dir);
                const std::string out = (d / ("o" + std::to_string(t))).string();
                if (c.fetch(kA, {out}) && get(out) != bytes) ++bad;
                c.insert(kA, {(d / "f").string()});
            }
        });
    for (auto& t : ts) t.join();
    CHECK(bad == 0);
    CHECK(BuildCache(dir).usage().entries == 1);
    CHECK(fs::is_empty(d / "c" / "tmp"));
}
