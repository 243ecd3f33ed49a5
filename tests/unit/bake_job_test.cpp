// The bake job (bake_job.h): its report, its typed warning, and the refusals made before any work.
#include <catch2/catch.hpp>

#include "test_util.h"

#include <parvo/bake_job.h>
#include <parvo/error.h>

#include <tbb/global_control.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace parvo;

namespace {

BakeJobOptions small(const std::filesystem::path& out) {
    BakeJobOptions o;
    o.width = 16, o.height = 8;
    o.output = out.string();
    return o;
}

}  // namespace

TEST_CASE("bake job: the report keeps the fields of the tools in order, and threads is the active limit", "[bake]") {
    const auto dir = test::temp_dir("bake_job_report");
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const JobResult r = run_bake(small(dir / "a.png"));
    std::vector<std::string> keys;
    for (const auto& [k, v] : r.report.items()) keys.push_back(k);
    REQUIRE(keys.size() > 9);
    const std::vector<std::string> head{"pattern", "noise", "seed", "resolution", "kind", "clamp", "threads", "octaves_requested"};
    CHECK(std::vector<std::string>(keys.begin(), keys.begin() + 8) == head);
    CHECK(std::vector<std::string>(keys.end() - 2, keys.end()) == std::vector<std::string>{"seconds_total", "outputs"});
    CHECK(r.report["threads"] == 1);
    CHECK(r.report["resolution"] == Json::array({16, 8}));
    CHECK(r.report["kind"] == "plane");
    CHECK(r.warnings.empty());
    CHECK(std::filesystem::exists(dir / "a.png"));
}

TEST_CASE("bake job: mesh faces without UVs are a skipped warning", "[bake]") {
    const auto dir = test::temp_dir("bake_job_mesh");
    std::ofstream(dir / "m.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 1 1\n"
                                    "f 1/1 2/2 3/3\nf 1 2 4\n";
    BakeJobOptions o = small(dir / "m.png");
    o.mesh = (dir / "m.obj").string();
    const JobResult r = run_bake(o);
    REQUIRE(r.warnings.size() == 1);
    CHECK(r.warnings[0].kind == WarningKind::skipped);
    CHECK(r.report["kind"] == "mesh");
}

TEST_CASE("bake job: wrong output kinds, surfaces for volumes and the memory cap are refused before any work", "[bake]") {
    const auto dir = test::temp_dir("bake_job_refuse");
    BakeJobOptions vol = small(dir / "v.png");
    vol.depth = 4;
    CHECK_THROWS_AS(run_bake(vol), UsageError);  // a volume into an image
    vol.output = (dir / "v_%d_%d.png").string();
    CHECK_THROWS_AS(run_bake(vol), UsageError);  // two %d
    vol.output = (dir / "v.vdb").string();
    vol.surface.kind = SurfaceKind::sphere;
    CHECK_THROWS_AS(run_bake(vol), UsageError);  // a volume bakes its box

    BakeJobOptions plane = small(dir / "p.vdb");
    CHECK_THROWS_AS(run_bake(plane), UsageError);  // an image into a volume file
    plane.output = (dir / "p.png").string();
    plane.surface.kind = SurfaceKind::mesh;
    CHECK_THROWS_AS(run_bake(plane), UsageError);  // a mesh surface with no mesh
    plane.surface.kind = SurfaceKind::plane;
    plane.max_memory = 64;
    try {
        run_bake(plane);
        FAIL("over the cap");
    } catch (const Error& e) {
        CHECK(e.remedy() == Remedy::memory_cap);
    }
    CHECK(std::filesystem::is_empty(dir));
}
