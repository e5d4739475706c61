// SPDX-License-Identifier: MIT
// The demo model (make_bumpy_torus) and the `qlod demo` command: counts, genus 1, orientation,
// the valences after one split, and the command's output file read back.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <utility>
#include <vector>

#include <sys/wait.h>

#include "build_store.h"
#include "catmull_clark.h"
#include "demo_model.h"
#include "mesh_io.h"
#include "support.h"
#include "validate.h"

using namespace qlod;

namespace {

// Directed sides of all faces, sorted.
std::vector<std::pair<uint32_t, uint32_t>> directed_sides(const PolygonSoup& s) {
    std::vector<std::pair<uint32_t, uint32_t>> d;
    for (size_t f = 0; f < s.num_faces(); ++f) {
        const uint32_t* v = s.face(f);
        const uint32_t n = s.face_size(f);
        for (uint32_t i = 0; i < n; ++i) d.push_back({v[i], v[(i + 1) % n]});
    }
    std::sort(d.begin(), d.end());
    return d;
}

// A closed, consistently oriented manifold: every directed side once, and its reverse present.
bool closed_and_oriented(const PolygonSoup& s) {
    auto d = directed_sides(s);
    if (std::adjacent_find(d.begin(), d.end()) != d.end()) return false;
    for (auto [a, b] : d)
        if (!std::binary_search(d.begin(), d.end(), std::make_pair(b, a))) return false;
    return true;
}

}  // namespace

TEST_CASE("demo model: bumpy torus counts, genus 1, orientation", "[demo]") {
    PolygonSoup torus;
    make_bumpy_torus(torus);
    REQUIRE(torus.num_vertices() == 180 * 80);
    REQUIRE(torus.num_faces() == 2 * 180 * 80);
    for (size_t f = 0; f < torus.num_faces(); ++f) REQUIRE(torus.face_size(f) == 3);
    REQUIRE(closed_and_oriented(torus));
    const size_t edges = directed_sides(torus).size() / 2;
    CHECK(edges == 43200);
    CHECK(long(torus.num_vertices()) - long(edges) + long(torus.num_faces()) == 0);  // genus 1
    // u = v = 0: no bump, the outer equator at major + minor radius.
    CHECK(torus.positions[0].x == Approx(1.35));
    CHECK(torus.positions[0].y == 0);
    CHECK(torus.positions[0].z == 0);
    REQUIRE(torus.uvs.size() == 181 * 81);
    REQUIRE(torus.corner_uv.size() == torus.num_corners());

    // Deterministic: a second call gives the same bytes.
    PolygonSoup again;
    make_bumpy_torus(again);
    CHECK(std::equal(torus.positions.begin(), torus.positions.end(), again.positions.begin(),
                     [](Vec3f a, Vec3f b) { return a.x == b.x && a.y == b.y && a.z == b.z; }));

    // Smaller settings, no UVs.
    DemoSettings small;
    small.major_segments = 5;
    small.minor_segments = 3;
    small.uvs = false;
    make_bumpy_torus(again, small);
    CHECK(again.num_vertices() == 15);
    CHECK(again.num_faces() == 30);
    CHECK(again.corner_uv.empty());
    CHECK(closed_and_oriented(again));
}

TEST_CASE("demo model: one split gives 86400 quads, valences 3, 4 and 6", "[demo]") {
    PolygonSoup torus, quads;
    make_bumpy_torus(torus);
    REQUIRE(catmull_clark_split(torus, quads));
    REQUIRE(quads.num_faces() == 86400);
    REQUIRE(quads.num_vertices() == 14400 + 43200 + 28800);
    REQUIRE(closed_and_oriented(quads));
    const size_t edges = directed_sides(quads).size() / 2;
    CHECK(long(quads.num_vertices()) - long(edges) + long(quads.num_faces()) == 0);
    // Valence = outgoing sides per vertex on a closed manifold.
    std::vector<uint32_t> valence(quads.num_vertices(), 0);
    for (uint32_t v : quads.corner_vert) ++valence[v];
    std::map<uint32_t, size_t> hist;
    for (uint32_t n : valence) ++hist[n];
    CHECK(hist == std::map<uint32_t, size_t>{{3, 28800}, {4, 43200}, {6, 14400}});

    // The LOD pipeline's input: the store takes it as it is, nothing to clean.
    QuadStore store;
    BuildReport report;
    REQUIRE(build_store(quads, store, report));
    CHECK(validate(store));
    CHECK(report.degenerate_faces + report.duplicate_faces + report.nonmanifold_edges + report.nonmanifold_vertices +
              report.unreferenced_vertices + report.flipped_faces + report.orientation_conflicts ==
          0);
}

TEST_CASE("qlod demo writes the split torus", "[demo][cli]") {
    test::TempDir dir("demo");
    const std::string out_dir = dir.file("out");  // created by the command
    const std::string cmd = "'" + test::qlod_binary() + "' -q demo -o '" + out_dir + "' > '" + dir.file("stdout.txt") + "'";
    REQUIRE(std::system(cmd.c_str()) == 0);
    const std::string obj = out_dir + "/bumpy_torus.obj";
    REQUIRE(std::filesystem::exists(obj));
    PolygonSoup back;
    REQUIRE(read_mesh(obj, back));
    CHECK(back.num_faces() == 86400);
    CHECK(back.num_vertices() == 86400);
    size_t non_quads = 0;
    for (size_t f = 0; f < back.num_faces(); ++f) non_quads += back.face_size(f) != 4;
    CHECK(non_quads == 0);
    CHECK(std::filesystem::file_size(dir.file("stdout.txt")) > 0);

    // An output directory that cannot be made is an I/O error (exit code 4), not a crash.
    const std::string blocked = dir.file("file");
    REQUIRE(std::system(("touch '" + blocked + "'").c_str()) == 0);
    const int rc = std::system(("'" + test::qlod_binary() + "' -q demo -o '" + blocked + "/sub' 2>/dev/null").c_str());
    CHECK(WIFEXITED(rc));
    CHECK(WEXITSTATUS(rc) == int(ErrorKind::io));
}
