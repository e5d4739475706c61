// SPDX-License-Identifier: MIT
// `qlod stats`: runs the built binary on shared models and checks its JSON against counts made here
// independently (faces by size and used vertices straight from read_mesh, boundary edges and loops
// with a std::map, SOURCES.md's genus); the table; --hausdorff; exit codes for bad calls.
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mesh_io.h"
#include "support.h"

using namespace qlod;

namespace {

struct Run {
    int status = -1;  // exit code
    std::string out;  // stdout
};

Run run_qlod(const std::string& args) {
    Run r;
    const std::string cmd = test::qlod_binary() + " " + args + " 2>/dev/null";
    FILE* p = popen(cmd.c_str(), "r");
    REQUIRE(p != nullptr);
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int w = pclose(p);
    r.status = WIFEXITED(w) ? WEXITSTATUS(w) : -1;
    return r;
}

// Counts made without the library's metrics: face sizes, used vertices, boundary edges (one side),
// boundary loops by walking the boundary edges (for manifold boundaries: each vertex has two).
struct Counts {
    uint64_t vertices = 0, used = 0, faces = 0, tris = 0, quads = 0, polys = 0, boundary_edges = 0, loops = 0;
};

Counts count(const PolygonSoup& s) {
    Counts c;
    c.vertices = s.num_vertices();
    c.faces = s.num_faces();
    std::set<uint32_t> used;
    std::map<std::pair<uint32_t, uint32_t>, int> sides;
    for (size_t f = 0; f < s.num_faces(); ++f) {
        const uint32_t n = s.face_size(f);
        c.tris += n == 3;
        c.quads += n == 4;
        c.polys += n >= 5;
        for (uint32_t i = 0; i < n; ++i) {
            const uint32_t a = s.face(f)[i], b = s.face(f)[(i + 1) % n];
            used.insert(a);
            ++sides[{std::min(a, b), std::max(a, b)}];
        }
    }
    c.used = used.size();
    std::map<uint32_t, std::vector<uint32_t>> next;  // boundary neighbours
    for (const auto& [e, k] : sides)
        if (k == 1) {
            ++c.boundary_edges;
            next[e.first].push_back(e.second);
            next[e.second].push_back(e.first);
        }
    std::set<uint32_t> seen;
    for (const auto& [v, nb] : next) {
        if (seen.count(v)) continue;
        ++c.loops;
        std::vector<uint32_t> stack{v};
        while (!stack.empty()) {
            const uint32_t x = stack.back();
            stack.pop_back();
            if (!seen.insert(x).second) continue;
            for (uint32_t y : next[x]) stack.push_back(y);
        }
    }
    return c;
}

}  // namespace

TEST_CASE("qlod stats --json agrees with independent counts on shared models", "[stats_cli][models]") {
    struct Model {
        const char* file;
        int64_t genus;  // SOURCES.md
    };
    const Model models[] = {
        {"quad/bigguyhalf.off", 0},
        {"quad/gear.obj", 1},
        {"quad_dominant/suzanne.obj", 0},
        {"quad_dominant/sword-quad-dominant.obj", 0},
        {"tri/rocker-arm.obj", 1},
    };
    for (const Model& m : models) {
        const std::string path = test::model(m.file);
        if (path.empty()) continue;
        INFO(m.file);
        Run r = run_qlod("stats '" + path + "' --json");
        REQUIRE(r.status == 0);
        const nlohmann::json j = nlohmann::json::parse(r.out);
        PolygonSoup soup;
        REQUIRE(read_mesh(path, soup));
        const Counts c = count(soup);
        CHECK(j["vertices"] == c.vertices);
        CHECK(j["vertices"].get<uint64_t>() - j["unreferenced_vertices"].get<uint64_t>() == c.used);
        CHECK(j["faces"] == c.faces);
        CHECK(j["triangles"] == c.tris);
        CHECK(j["quads"] == c.quads);
        CHECK(j["polygons"] == c.polys);
        CHECK(j["boundary_edges"] == c.boundary_edges);
        CHECK(j["boundary_loops"] == c.loops);
        CHECK(j["genus"] == m.genus);
        CHECK(j["file"] == path);
        // The schema: every field `qlod build --report` relies on is there.
        for (const char* k : {"components", "ideal_pct", "ideal_rule", "critical", "worst_valence", "sj_min", "sj_mean",
                              "sj_p5", "sj_below_0_3_pct", "bbox_diagonal"})
            CHECK(j.contains(k));
        REQUIRE(j["angle_hist"]["counts"].size() == 18);
        REQUIRE(j["angle_hist"]["bins"].size() == 19);
        REQUIRE(j["sj_hist"]["counts"].size() == 20);
        uint64_t corners = 0, quads = 0;
        for (const auto& x : j["angle_hist"]["counts"]) corners += x.get<uint64_t>();
        for (const auto& x : j["sj_hist"]["counts"]) quads += x.get<uint64_t>();
        CHECK(quads == c.quads);
        CHECK(corners <= 4 * c.quads);  // corners with a zero-length edge are left out
        if (c.quads == 0) CHECK(j["sj_min"].is_null());
    }
}

TEST_CASE("qlod stats prints a table, --hausdorff against itself is 0", "[stats_cli][models]") {
    const std::string path = test::model("quad/spot_quadrangulated.obj");
    if (path.empty()) return;
    Run t = run_qlod("stats '" + path + "'");
    REQUIRE(t.status == 0);
    CHECK(t.out.find("genus") != std::string::npos);
    CHECK(t.out.find("2928") != std::string::npos);
    CHECK(t.out.find("interior vertex valence 4, boundary vertex valence 3") != std::string::npos);

    Run h = run_qlod("stats '" + path + "' --hausdorff '" + path + "' --samples 20000 --json");
    REQUIRE(h.status == 0);
    const nlohmann::json j = nlohmann::json::parse(h.out);
    CHECK(j["hausdorff"]["max"].get<double>() < 1e-9);
    CHECK(j["hausdorff"]["a_samples"] == 2930 + 20000);
    CHECK(j["hausdorff"]["other"] == path);
}

TEST_CASE("qlod stats: errors exit with their class", "[stats_cli]") {
    test::TempDir dir("stats-cli");
    CHECK(run_qlod("stats '" + dir.file("missing.obj") + "'").status == 4);  // io
    {
        std::ofstream(dir.file("bad.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n";
    }
    Run bad = run_qlod("stats '" + dir.file("bad.obj") + "' --json");
    CHECK(bad.status == 3);  // bad input
    {
        const nlohmann::json f = nlohmann::json::parse(bad.out);  // --json: the failure object, as every command's
        CHECK(f["ok"] == false);
        CHECK(f["exit"] == 3);
        CHECK(f["error"].get<std::string>().find("bad.obj") != std::string::npos);
    }
    {
        std::ofstream(dir.file("tri.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    }
    CHECK(run_qlod("stats '" + dir.file("tri.obj") + "' --hausdorff '" + dir.file("missing.obj") + "'").status == 4);
    CHECK(run_qlod("stats").status == 2);  // usage: FILE is required
    Run ok = run_qlod("stats '" + dir.file("tri.obj") + "' --json");
    REQUIRE(ok.status == 0);
    const nlohmann::json j = nlohmann::json::parse(ok.out);
    CHECK(j["triangles"] == 1);
    CHECK(j["boundary_loops"] == 1);
    CHECK(j["sj_min"].is_null());
    CHECK(j["genus"] == 0);
}
