// Batch runs (batch.h, build_key.h): inputs and UDIM sets to jobs, build keys, the runner.
#include <catch2/catch.hpp>

#include <parvo/batch.h>
#include <parvo/build_key.h>
#include <parvo/io.h>

#include "test_util.h"

#include <atomic>
#include <fstream>
#include <thread>

using namespace parvo;
namespace fs = std::filesystem;

namespace {

void touch(const fs::path& p, const std::string& bytes = "x") { std::ofstream(p) << bytes; }

std::vector<std::string> outputs(const std::vector<FileJob>& jobs) {
    std::vector<std::string> o;
    for (const FileJob& j : jobs) o.push_back(j.output);
    return o;
}

}  // namespace

TEST_CASE("plan_files: templates, folders and one plain name", "[batch]") {
    const fs::path d = test::temp_dir("batch_plan");
    fs::create_directories(d / "out");
    const std::string a = (d / "a.png").string(), b = (d / "sub.b.tif").string();
    CHECK(outputs(plan_files({a}, "x.tx", "exr")) == std::vector<std::string>{"x.tx"});
    CHECK(outputs(plan_files({"-"}, "-", "exr")) == std::vector<std::string>{"-"});
    CHECK(outputs(plan_files({a, b}, (d / "out").string(), "exr")) ==
          std::vector<std::string>{(d / "out/a.exr").string(), (d / "out/sub.b.exr").string()});
    CHECK(outputs(plan_files({a}, "new/", "tx")) == std::vector<std::string>{"new/a.tx"});
    CHECK(outputs(plan_files({a, b}, "{dir}/{stem}_mip.tx", "exr")) ==
          std::vector<std::string>{(d / "a_mip.tx").string(), (d / "sub.b_mip.tx").string()});
    CHECK(outputs(plan_files({"p/a.png"}, "q/{name}.exr", "exr")) == std::vector<std::string>{"q/a.png.exr"});
    CHECK(outputs(plan_files({"a.png"}, "{dir}/{stem}.tx", "exr")) == std::vector<std::string>{"./a.tx"});
    CHECK(is_output_template("out/"));
    CHECK(is_output_template("{stem}.tx"));
    CHECK_FALSE(is_output_template("x.tx"));
    CHECK_FALSE(is_output_template("-"));
}

TEST_CASE("plan_files: usage errors before any work", "[batch]") {
    const fs::path d = test::temp_dir("batch_plan_errors");
    CHECK_THROWS_AS(plan_files({"a.png", "b.png"}, "one.tx", "exr"), UsageError);  // two inputs, one output
    CHECK_THROWS_WITH(plan_files({"x/a.png", "y/a.png"}, "o/", "exr"), Catch::Contains("both map to the output"));
    CHECK_THROWS_AS(plan_files({"-", "b.png"}, "o/", "exr"), UsageError);
    CHECK_THROWS_AS(plan_files({"-"}, "{stem}.tx", "exr"), UsageError);
    CHECK_THROWS_AS(plan_files({"a.png"}, "a.<UDIM>.tx", "exr"), UsageError);  // token without a set
    touch(d / "c.1001.png");
    CHECK_THROWS_WITH(plan_files({(d / "c.<UDIM>.png").string()}, "c.tx", "exr"), Catch::Contains("<UDIM>"));
    CHECK_THROWS_AS(plan_files({(d / "<UDIM>/c.png").string()}, "o/", "exr"), UsageError);
    CHECK_THROWS_AS(plan_files({}, "o/", "exr"), UsageError);
}

TEST_CASE("plan_files: UDIM sets expand to the tiles that exist", "[batch]") {
    const fs::path d = test::temp_dir("batch_udim");
    for (const char* f : {"c.1001.png", "c.1002.png", "c.1011.png", "c.1001.tif", "c.101.png", "c.01001.png",
                          "c.u1_v1.png", "c.u2_v1.png", "c.u1_v2.png", "c.u11_v1.png"})
        touch(d / f);
    const std::string dir = d.string() + "/";
    const auto jobs = plan_files({dir + "c.<UDIM>.png"}, "out/c.<UDIM>.tx", "exr");
    CHECK(outputs(jobs) == std::vector<std::string>{"out/c.1001.tx", "out/c.1002.tx", "out/c.1011.tx"});
    REQUIRE(jobs.size() == 3);
    CHECK(jobs[2].input == dir + "c.1011.png");
    CHECK(jobs[2].udim == 1011);
    CHECK(jobs[2].set == dir + "c.<UDIM>.png");
    // <UVTILE> is u (1..10), v from 1; the output may spell the tile the other way.
    CHECK(outputs(plan_files({dir + "c.<UVTILE>.png"}, "o.<UDIM>.tx", "exr")) ==
          std::vector<std::string>{"o.1001.tx", "o.1002.tx", "o.1011.tx"});
    CHECK(outputs(plan_files({dir + "c.%(UDIM)d.png"}, "o_<UVTILE>.tx", "exr")) ==
          std::vector<std::string>{"o_u1_v1.tx", "o_u2_v1.tx", "o_u1_v2.tx"});
    CHECK(outputs(plan_files({dir + "c.<UDIM>.png"}, "o/{stem}.tx", "exr")).size() == 3);
    CHECK(udim_tiles(dir + "c.png").empty());
    CHECK_THROWS_WITH(plan_files({dir + "none.<UDIM>.png"}, "o/", "exr"),
                      Catch::Contains("none.<UDIM>.png") && Catch::Contains("no UDIM tile"));
}

TEST_CASE("build keys: every field counts, the thread count does not exist", "[batch]") {
    const fs::path d = test::temp_dir("batch_key");
    touch(d / "a", "abc");
    touch(d / "b", "abd");
    const std::string a = (d / "a").string(), b = (d / "b").string();
    const BuildKey k = make_build_key("mkmip", "--filter=box\n", {a});
    CHECK(k.digest().size() == 32);
    CHECK(k.digest() == make_build_key("mkmip", "--filter=box\n", {a}).digest());
    CHECK(k.digest() != make_build_key("mkmip", "--filter=box\n", {b}).digest());
    CHECK(k.digest() != make_build_key("mksat", "--filter=box\n", {a}).digest());
    CHECK(k.digest() != make_build_key("mkmip", "--filter=lanczos3\n", {a}).digest());
    BuildKey v = k;
    v.version = "9.9.9";
    CHECK(v.digest() != k.digest());
    // Length prefixes: moving a byte from one field to the next changes the key.
    CHECK(BuildKey{"ab", "c", "", {}}.digest() != BuildKey{"a", "bc", "", {}}.digest());
    CHECK(file_checksum(a) != file_checksum(b));
    CHECK_THROWS_AS(file_checksum((d / "missing").string()), Error);
}

// [oiio]: parvo's own PNG reader leaves a PNG with text chunks to OpenImageIO.
TEST_CASE("build keys: recorded in EXR, PNG and TIFF outputs, not passed on", "[batch][oiio]") {
    const fs::path d = test::temp_dir("batch_stamp");
    Image img(4, 3, 3, DataType::uint8);
    img.spec().metadata["ImageDescription"] = "hello parvo:build_key=old";
    for (const char* ext : {"exr", "png", "tif"}) {
        const std::string out = (d / (std::string("o.") + ext)).string();
        Image s = img;
        stamp_build_key(s.spec(), "0123456789abcdef0123456789abcdef", out);
        write_image(out, s);
        const ImageSpec back = probe_image(out).spec;
        CHECK(recorded_build_key(back) == "0123456789abcdef0123456789abcdef");
        CHECK(up_to_date(out, {}, "0123456789abcdef0123456789abcdef"));
        CHECK_FALSE(up_to_date(out, {}, "ffff"));
        ImageSpec copy = back;
        erase_build_key(copy);
        CHECK(recorded_build_key(copy).empty());
    }
    CHECK_FALSE(up_to_date((d / "none.exr").string(), {}, ""));
}

TEST_CASE("run_batch: failures go on, memory admission, up to date", "[batch]") {
    const fs::path d = test::temp_dir("batch_run");
    std::vector<FileJob> jobs;
    for (int i = 0; i < 6; ++i) {
        touch(d / ("in" + std::to_string(i)), std::to_string(i));
        jobs.push_back({(d / ("in" + std::to_string(i))).string(), (d / ("out" + std::to_string(i))).string(), "", 0});
    }
    std::atomic<int> running{0}, most{0};
    BatchTool t{"fake", "", [](const FileJob&) { return std::size_t(100); },
                [&](const FileJob& j, const std::string&) {
                    const int now = ++running;
                    for (int m = most; now > m && !most.compare_exchange_weak(m, now);) {}
                    std::this_thread::sleep_for(std::chrono::milliseconds(20));
                    --running;
                    if (j.input.back() == '3') throw Error(j.input, "broken");
                    return JobResult{{{"ok", true}}, {}};
                }};
    BatchOptions o;
    o.max_memory = 250;  // two at a time
    std::size_t calls = 0;
    bool ordered = true;
    o.on_done = [&](const FileOutcome&, std::size_t done, std::size_t total) { ++calls, ordered &= done <= total; };
    const BatchResult r = run_batch(jobs, t, o);
    CHECK(calls == 6);
    CHECK(ordered);
    CHECK(r.failed == 1);
    CHECK(r.files[3].status == FileStatus::failed);
    CHECK(r.files[3].error == jobs[3].input + ": broken");
    CHECK(r.files[4].status == FileStatus::built);
    CHECK(r.peak_predicted <= 250);
    CHECK(most <= 2);
    const Json j = r.to_json();
    CHECK(j["files"].size() == 6);
    CHECK(j["failed"] == 1);
    CHECK(j["files"][3]["error"] == jobs[3].input + ": broken");
    // A file predicted over the whole budget runs alone.
    t.predict = [](const FileJob&) { return std::size_t(1000); };
    most = 0;
    CHECK(run_batch(jobs, t, o).failed == 1);
    CHECK(most == 1);
}
