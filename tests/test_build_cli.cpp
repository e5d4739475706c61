// SPDX-License-Identifier: MIT
// `qlod build` end to end on shared models: levels written by --obj-dir, the JSON report's per-level
// fields against the files themselves, the Catmull-Clark path for non-quad input, and usage errors.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "mesh_io.h"
#include "metrics.h"
#include "support.h"

using namespace qlod;

namespace {

int run(const std::string& args) {
    const std::string cmd = test::qlod_binary() + " -q build " + args + " > /dev/null 2>&1";
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

nlohmann::json read_json(const std::string& path) {
    std::ifstream f(path);
    return nlohmann::json::parse(f);
}

}  // namespace

TEST_CASE("qlod build: levels, obj-dir and report on spot", "[build_cli]") {
    const std::string in = test::model("quad/spot_quadrangulated.obj");
    if (in.empty()) return;
    test::TempDir dir("build-cli");
    const std::string out = dir.file("spot_lod.obj"), report = dir.file("spot.json"), lods = dir.file("lods");
    REQUIRE(run(in + " -o " + out + " --obj-dir " + lods + " --report " + report +
                " --levels 2 --hausdorff-samples 2000") == 0);
    const nlohmann::json r = read_json(report);
    CHECK(r["input_quads"] == 2928);
    CHECK(r["split"] == false);
    CHECK(r["stop_reason"] == "reached");
    CHECK(r["settings"]["alpha_v"].get<double>() == Approx(0.95));
    const auto& levels = r["levels"];
    REQUIRE(levels.size() == 3);
    // Targets 2928 * 0.25^k; a collapse can remove a doublet or two past the target.
    const uint32_t expect[3] = {2928, 732, 183};
    for (uint32_t i = 0; i < 3; ++i) {
        const auto& l = levels[i];
        CHECK(l["level"] == i);
        const uint64_t quads = l["quads"];  // the stats field of the written level
        CHECK(quads <= expect[i]);
        CHECK(quads + 3 >= expect[i]);
        CHECK(l["target"] == expect[i]);
        CHECK(l["reached"] == true);
        CHECK(l["triangles"] == 0);
        CHECK(l["genus"] == 0);
        CHECK(l["boundary_loops"] == 0);
        CHECK(l.contains("ideal_pct"));
        CHECK(l.contains("worst_valence"));
        CHECK(l["seconds"].get<double>() >= 0);
        CHECK(l["hausdorff"]["max_rel"].get<double>() >= 0);
        CHECK(l["operations"].contains("polychord"));
        CHECK(l["rejections"].contains("quad"));
        // The level files agree with the report.
        PolygonSoup soup;
        REQUIRE(read_mesh(lods + "/lod" + std::to_string(i) + ".obj", soup));
        const MeshStats st = compute_stats(soup);
        CHECK(st.quads == quads);
        CHECK(st.faces == quads);
        CHECK(l["ideal_pct"].get<double>() == Approx(st.ideal_pct));
    }
    CHECK(levels[0]["hausdorff"]["max_rel"].get<double>() == Approx(0).margin(1e-9));
    CHECK(levels[0]["error"] == 0);
    // Operations of level 1 account for the quads it removed (poly-chord quads + quads + doublets + two per
    // feature turn).
    const auto& o1 = levels[1]["operations"];
    CHECK(o1["polychord_quads"].get<uint64_t>() + o1["quad"].get<uint64_t>() + o1["doublet"].get<uint64_t>() +
              2 * o1["feature_turn"].get<uint64_t>() ==
          2928 - levels[1]["quads"].get<uint64_t>());
    // OUT is the last level.
    PolygonSoup last;
    REQUIRE(read_mesh(out, last));
    CHECK(last.num_faces() == levels[2]["quads"].get<uint64_t>());
}

TEST_CASE("qlod build: explicit counts, a quad-dominant input goes through the split", "[build_cli]") {
    const std::string in = test::model("quad_dominant/suzanne.obj");
    if (in.empty()) return;
    test::TempDir dir("build-cli-split");
    const std::string out = dir.file("s.ply"), report = dir.file("s.json");
    REQUIRE(run(in + " -o " + out + " --report " + report + " --quads 1000,300 --hausdorff-samples 1000") == 0);
    const nlohmann::json r = read_json(report);
    CHECK(r["split"] == true);
    const auto& levels = r["levels"];
    REQUIRE(levels.size() == 3);
    CHECK(levels[0]["triangles"] == 0);
    CHECK(levels[0]["quads"] == r["input_quads"]);
    CHECK(levels[1]["target"] == 1000);
    CHECK(levels[2]["target"] == 300);
    for (size_t i = 1; i < levels.size(); ++i) {
        CHECK(levels[i]["boundary_loops"] == levels[0]["boundary_loops"]);
        CHECK(levels[i]["components"] == levels[0]["components"]);
        CHECK(levels[i]["euler"] == levels[0]["euler"]);
        if (levels[i]["reached"] == true) CHECK(levels[i]["quads"].get<uint64_t>() <= levels[i]["target"].get<uint64_t>());
    }
    PolygonSoup last;
    REQUIRE(read_mesh(out, last));
    CHECK(last.num_faces() == levels.back()["quads"].get<uint64_t>());
}

TEST_CASE("qlod build: usage and input errors", "[build_cli]") {
    const std::string in = test::model("quad/fandisk_quads.off");
    if (in.empty()) return;
    test::TempDir dir("build-cli-err");
    CHECK(run(in + " -o " + dir.file("x.stl")) == 2);                           // not an output format
    CHECK(run(in + " -o " + dir.file("x.obj") + " --ratio 0.25 --quads 10") == 2);  // exclusive
    CHECK(run(in + " -o " + dir.file("x.obj") + " --valence-rule nope") == 2);
    CHECK(run(in + " -o " + dir.file("x.obj") + " --alpha-q 0.7 --alpha-d 0.7") == 2);
    CHECK(run(dir.file("missing.obj") + " -o " + dir.file("x.obj")) == 4);
    CHECK_FALSE(std::filesystem::exists(dir.file("x.obj")));
}
