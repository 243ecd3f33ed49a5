// Rules for asset libraries (asset_rules.h): parsing, first match, UDIM sets, skipped files.
#include <catch2/catch.hpp>

#include <parvo/asset_rules.h>
#include <parvo/error.h>

#include "test_util.h"

#include <fstream>

using namespace parvo;
namespace fs = std::filesystem;

namespace {

std::vector<AssetRule> rules() {
    return parse_rules(Json::parse(R"({"rules": [
        {"match": "*_albedo.<UDIM>.*", "tool": "mkmip", "options": ["--filter", "box"]},
        {"match": ["*_albedo.*", "*_diffuse.*"], "tool": "mkmip", "options": ["--filter", "lanczos3"], "output": "{stem}.tx"},
        {"match": "*_height.*", "tool": "mknormal", "options": ["--scale", "2"], "output": "{stem}_n.png"},
        {"match": "*_albedo.png", "tool": "mksat"}]})"),
                       "r.json");
}

}  // namespace

TEST_CASE("rules: parsing and the first match", "[asset_rules]") {
    const auto r = rules();
    REQUIRE(r.size() == 4);
    CHECK(match_rule(r, "brick_albedo.png") == &r[1]);  // rule 4 matches too: the first wins
    CHECK(match_rule(r, "wall_diffuse.jpg") == &r[1]);
    CHECK(match_rule(r, "x_height.tif") == &r[2]);
    CHECK(match_rule(r, "c_albedo.<UDIM>.png") == &r[0]);
    CHECK(match_rule(r, "notes.txt") == nullptr);
    auto bad = [](const char* text) { return parse_rules(Json::parse(text), "r.json"); };
    CHECK_THROWS_WITH(bad(R"({"rules": [{"match": "*", "tool": "maketx"}]})"), Catch::Contains("r.json: rule 1: \"tool\""));
    CHECK_THROWS_WITH(bad(R"({"rules": [{"tool": "mkmip"}]})"), Catch::Contains("\"match\""));
    CHECK_THROWS_WITH(bad(R"({"rules": [{"match": "*", "tool": "mkmip", "options": "-x"}]})"), Catch::Contains("\"options\""));
    CHECK_THROWS_WITH(bad(R"({"rules": [{"match": "*", "tool": "mkmip", "output": "x.tx"}]})"), Catch::Contains("{stem}"));
    CHECK_THROWS_WITH(bad(R"({"rules": [{"match": "*", "tool": "mkmip", "typo": 1}]})"), Catch::Contains("unknown key 'typo'"));
    CHECK_THROWS_WITH(bad(R"({"rules": []})"), Catch::Contains("no rules"));
    CHECK_THROWS_WITH(bad(R"([1])"), Catch::Contains("{\"rules\""));
    CHECK_THROWS_AS(load_rules("/nonexistent/rules.json"), Error);
}

TEST_CASE("rules: a library's jobs, UDIM sets as one job, skipped files", "[asset_rules]") {
    const fs::path d = test::temp_dir("asset_rules");
    fs::create_directories(d / "lib/wood");
    fs::create_directories(d / "lib/.git");
    for (const char* f : {"wood/oak_albedo.png", "wood/oak_height.tif", "c_albedo.1001.png", "c_albedo.1002.png",
                          "c_albedo.1011.png", "notes.txt", ".git/x_albedo.png"})
        std::ofstream(d / "lib" / f) << "x";
    const LibraryPlan p = plan_library(rules(), (d / "r.json").string(), {(d / "lib").string()},
                                       {.assets = (d / "out").string(), .bin = "/opt/bin"});
    REQUIRE(p.graph.jobs.size() == 3);
    const AssetJob& set = p.graph.jobs[0];
    CHECK(set.tool == "mkmip");
    CHECK(set.inputs.size() == 3);
    CHECK(set.outputs[2] == (d / "out/c_albedo.1011.tx").string());
    CHECK(set.args[0] == (d / "lib/c_albedo.<UDIM>.png").string());
    CHECK(set.args[2] == (d / "out/c_albedo.<UDIM>.tx").string());
    CHECK(set.args[4] == "box");
    CHECK(p.graph.jobs[1].outputs[0] == (d / "out/wood/oak_albedo.tx").string());  // the folder kept
    CHECK(p.graph.jobs[2].tool == "mknormal");
    CHECK(p.graph.jobs[2].outputs[0] == (d / "out/wood/oak_height_n.png").string());
    CHECK(p.skipped == std::vector<std::string>{(d / "lib/notes.txt").string()});  // hidden folders left out
    const std::string ninja = p.graph.ninja((d / "build.ninja").string(), "regen");
    CHECK_THAT(ninja, Catch::Contains("build " + set.outputs[0] + " " + set.outputs[1] + " " + set.outputs[2] + ": run"));
    CHECK_THAT(ninja, Catch::Contains("texbuild " + (d / "r.json").string() + " " + (d / "lib").string() + " |"));
    CHECK_THAT(p.graph.makefile((d / "Makefile").string(), "regen"), Catch::Contains(set.outputs[2] + " &:"));
    // Two files to one output: refused.
    std::ofstream(d / "lib/wood/c_albedo.png") << "x";
    const auto flat = parse_rules(Json::parse(R"({"rules": [{"match": "*", "tool": "mksat", "output": "all{name}"}]})"), "f");
    CHECK_NOTHROW(plan_library(flat, "f", {(d / "lib/wood").string()}, {.assets = (d / "o").string()}));
    CHECK_THROWS_WITH(plan_library(rules(), "r", {(d / "lib/wood/c_albedo.png").string(), (d / "lib/wood/oak_albedo.png").string(),
                                                  (d / "lib/wood/c_albedo.png").string()},
                                   {.assets = (d / "o").string()}),
                      Catch::Contains("made from both"));
    CHECK_THROWS_AS(plan_library(rules(), "r", {(d / "missing").string()}, {}), Error);
}

TEST_CASE("rules: scene jobs get the options their plan does not set", "[asset_rules]") {
    AssetGraph g;
    g.jobs.push_back({"mkmip", {"/t/brick_albedo.png", "-o", "/a/x.tif", "--filter", "box"}, {"/t/brick_albedo.png"}, {"/a/x.tif"}, "k"});
    g.jobs.push_back({"mksat", {"/t/brick_albedo.png", "-o", "/a/x.sat.exr"}, {"/t/brick_albedo.png"}, {"/a/x.sat.exr"}, "k"});
    const auto r = parse_rules(Json::parse(R"({"rules": [{"match": "*_albedo.*", "tool": "mkmip",
        "options": ["--filter", "lanczos3", "--tile", "32", "--allow-negative"]}]})"), "r");
    apply_rules(g, r);
    CHECK(g.jobs[0].args == std::vector<std::string>{"/t/brick_albedo.png", "-o", "/a/x.tif", "--filter", "box", "--tile",
                                                    "32", "--allow-negative"});
    CHECK(g.jobs[1].args.size() == 3);  // another tool: unchanged
}
