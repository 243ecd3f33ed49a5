// A graph within a memory budget (asset_schedule.h): Ninja pools by memory class, and the
// SLURM submit script's words.
#include <catch2/catch.hpp>

#include <parvo/asset_schedule.h>

#include <map>

using namespace parvo;

namespace {

constexpr std::size_t MiB = std::size_t(1) << 20;

AssetJob job(const std::string& in, const std::string& out, std::size_t peak) {
    AssetJob j{"mkmip", {in, "-o", out}, {in}, {out}, "k"};
    j.peak = peak;
    return j;
}

AssetGraph graph(const std::vector<std::size_t>& peaks) {
    AssetGraph g;
    g.scene_file = "/s/rules.json", g.bin = "/bin";
    for (std::size_t i = 0; i < peaks.size(); ++i)
        g.jobs.push_back(job("/in/" + std::to_string(i) + ".png", "/a/" + std::to_string(i) + ".tx", peaks[i]));
    return g;
}

// The most the pools let run at once: each pool's depth times its largest peak.
std::size_t at_once(const AssetGraph& g) {
    std::map<std::string, std::size_t> size;
    for (const AssetJob& j : g.jobs) size[j.pool] = std::max(size[j.pool], j.peak);
    std::size_t sum = 0;
    for (const auto& [name, depth] : g.pools) sum += std::size_t(depth) * size.at(name);
    return sum;
}

}  // namespace

TEST_CASE("pools: classes by power of two, depths within the budget", "[asset_schedule]") {
    AssetGraph g = graph({100 * MiB, 90 * MiB, 20 * MiB, 20 * MiB, 20 * MiB, 20 * MiB, 20 * MiB, 20 * MiB});
    REQUIRE(assign_pools(g, 400 * MiB).empty());
    REQUIRE(g.pools.size() == 2);  // 90 and 100 MiB share the 128 MiB class; 20 MiB is the 32 MiB class
    CHECK(g.jobs[0].pool == g.jobs[1].pool);
    CHECK(g.jobs[2].pool != g.jobs[0].pool);
    // rest = 400 - 120 = 280; work 200 of 320 → 1 + floor(175 / 100) = 2; 120 of 320 → 1 + floor(105 / 20) = 6
    std::map<std::string, int> depth(g.pools.begin(), g.pools.end());
    CHECK(depth[g.jobs[0].pool] == 2);
    CHECK(depth[g.jobs[2].pool] == 6);
    CHECK(at_once(g) <= 400 * MiB);
    for (std::size_t budget : {130 * MiB, 150 * MiB, 1000 * MiB, 5000 * MiB}) {
        assign_pools(g, budget);
        CHECK(at_once(g) <= budget);
        for (const auto& [name, d] : g.pools) CHECK(d >= 1);
    }
    assign_pools(g, 5000 * MiB);  // room for all: each pool as deep as its job count
    CHECK(at_once(g) == 2 * 100 * MiB + 6 * 20 * MiB);
}

TEST_CASE("pools: classes merge until one of each fits, a job over the budget is named", "[asset_schedule]") {
    AssetGraph g = graph({100 * MiB, 40 * MiB, 10 * MiB});
    assign_pools(g, 120 * MiB);  // 100 + 40 + 10 > 120: the two largest merge, then 100 + 10 fits
    REQUIRE(g.pools.size() == 2);
    CHECK(g.jobs[0].pool == g.jobs[1].pool);
    CHECK(at_once(g) <= 120 * MiB);
    assign_pools(g, 105 * MiB);  // 100 + 10 > 105 as well: one pool, one job at a time
    REQUIRE(g.pools.size() == 1);
    CHECK(g.pools[0].second == 1);
    CHECK(assign_pools(g, 50 * MiB) == std::vector<std::size_t>{0});
    assign_pools(g, 0);
    CHECK(g.pools.empty());
    CHECK(g.jobs[0].pool.empty());
}

TEST_CASE("slurm script: dependencies, memory, threads, logs and folders", "[asset_schedule]") {
    AssetGraph g;
    g.scene_file = "/s/scene.json", g.bin = "/opt/parvo/bin";
    g.jobs.push_back({"mknormal", {"/in/h.png", "-o", "/a/n.png"}, {"/in/h.png"}, {"/a/n.png"}, "k"});
    g.jobs.push_back({"mkmip", {"/a/n.png", "-o", "/a/sub/n.tif"}, {"/a/n.png"}, {"/a/sub/n.tif"}, "k"});
    g.jobs[0].peak = 100 * MiB;  // × 1.25 → 125M; the second job is unpredicted: no --mem
    const std::string s = slurm_script(g, {.logs = "/out/submit.logs", .cpus = 2, .sbatch = {"--partition=p"}});
    CHECK(s.rfind("#!/usr/bin/env bash\n", 0) == 0);
    CHECK(s.find("mkdir -p /a /a/sub /out/submit.logs\n") != std::string::npos);
    CHECK(s.find("job 0 parvo-mknormal-n.png /out/submit.logs/0-parvo-mknormal-n.png.log 2 125 '' "
                 "'/opt/parvo/bin/mknormal -q /in/h.png -o /a/n.png -j 2' --partition=p\n") != std::string::npos);
    CHECK(s.find("job 1 parvo-mkmip-n.tif /out/submit.logs/1-parvo-mkmip-n.tif.log 2 0 0 ") != std::string::npos);
    CHECK(s.find("--dependency=afterok:") != std::string::npos);
    CHECK(s.find("--kill-on-invalid-dep=yes") != std::string::npos);
    CHECK(s.find("--wait) wait=1") != std::string::npos);
}
