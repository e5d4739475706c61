// SPDX-License-Identifier: MIT
// The public API (qlod.h): build_lods() on meshes drawn here, with exact counts, and its errors.
#include <catch2/catch.hpp>

#include <cmath>

#include "priority.h"
#include "qlod.h"

namespace {

qlod::LodMesh grid_torus(unsigned n, unsigned m) {
    qlod::LodMesh t;
    for (unsigned i = 0; i < n; ++i)
        for (unsigned j = 0; j < m; ++j) {
            const float u = 6.2831853f * i / n, v = 6.2831853f * j / m;
            t.positions.insert(t.positions.end(),
                               {(2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u), std::sin(v)});
            const unsigned i1 = (i + 1) % n, j1 = (j + 1) % m;
            t.indices.insert(t.indices.end(), {i * m + j, i1 * m + j, i1 * m + j1, i * m + j1});
        }
    return t;
}

}  // namespace

// The public settings repeat the simplifier's default weights (qlod.h cannot include priority.h): the
// same numbers, so that the library and the command line build the same chains.
TEST_CASE("build_lods: the default weights are the simplifier's", "[api]") {
    const qlod::LodSettings s;
    const qlod::PriorityWeights w;
    CHECK(s.alpha_q == w.alpha_q);
    CHECK(s.alpha_d == w.alpha_d);
    CHECK(s.alpha_v == w.alpha_v);
}

TEST_CASE("build_lods: a quad torus to three levels", "[api]") {
    const qlod::LodMesh torus = grid_torus(64, 32);
    qlod::LodSettings s;
    s.levels = 3;
    const qlod::LodResult r = qlod::build_lods(torus, s);
    INFO(r.error);
    REQUIRE(r.ok);
    REQUIRE(r.levels.size() == 4);
    CHECK(r.levels[0].stats.quads == 2048);
    CHECK(r.levels[0].stats.ideal_pct == 100.0);
    CHECK(r.levels[0].stats.hausdorff == 0);  // level 0 is not measured
    const uint32_t targets[] = {2048, 512, 128, 32};
    for (size_t i = 0; i < 4; ++i) {
        const qlod::ChainLevel& l = r.levels[i];
        CHECK(l.stats.level == i);
        CHECK(l.stats.target == targets[i]);
        CHECK(l.mesh.indices.size() == 4 * size_t(l.stats.quads));
        CHECK(l.mesh.num_faces() == l.stats.quads);
        CHECK(l.mesh.face_sizes.empty());
        for (uint32_t v : l.mesh.indices) REQUIRE(v < l.mesh.num_vertices());
        if (i > 0) {
            CHECK(l.stats.reached);
            CHECK(l.stats.quads <= targets[i]);
            CHECK(l.stats.quads > targets[i] * 3 / 4);
            CHECK(l.stats.hausdorff > 0);
            CHECK(l.stats.sj_min > 0);  // no inverted quad on a torus
        }
    }
    // A torus keeps genus 1: Euler characteristic V - E + F = 0 with E = 2F for a closed quad mesh.
    for (const qlod::ChainLevel& l : r.levels) CHECK(l.mesh.num_vertices() == l.mesh.num_faces());
}

TEST_CASE("build_lods: triangles are split into quads first and UVs follow", "[api]") {
    // A tetrahedron: 4 triangles -> 12 quads after one Catmull-Clark split.
    qlod::LodMesh tet;
    tet.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    tet.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    tet.face_sizes = {3, 3, 3, 3};
    qlod::LodSettings s;
    s.target_quads = {6};
    const qlod::LodResult r = qlod::build_lods(tet, s);
    INFO(r.error);
    REQUIRE(r.ok);
    REQUIRE(r.levels.size() >= 1);
    CHECK(r.levels[0].stats.quads == 12);

    qlod::LodMesh uvq = grid_torus(16, 8);
    uvq.uvs.assign(uvq.indices.size() * 2, 0.5f);
    const qlod::LodResult ru = qlod::build_lods(uvq, s);
    REQUIRE(ru.ok);
    CHECK(ru.levels[0].mesh.uvs.size() == 2 * ru.levels[0].mesh.indices.size());
}

TEST_CASE("build_lods: bad meshes and settings give one-line errors", "[api]") {
    qlod::LodMesh bad = grid_torus(8, 8);
    bad.indices[5] = 1000;
    qlod::LodResult r = qlod::build_lods(bad);
    CHECK(!r.ok);
    CHECK(r.error_kind == 3);
    CHECK(r.error == "build_lods: index 5 (1000) is out of range: 64 vertices");

    qlod::LodMesh nan = grid_torus(8, 8);
    nan.positions[7] = std::nanf("");
    CHECK(qlod::build_lods(nan).error_kind == 3);

    qlod::LodMesh odd = grid_torus(8, 8);
    odd.indices.pop_back();
    CHECK(qlod::build_lods(odd).error_kind == 2);

    qlod::LodSettings s;
    s.alpha_q = 0.5;  // sum 1.45
    r = qlod::build_lods(grid_torus(8, 8), s);
    CHECK(r.error_kind == 2);
    CHECK(r.error.find("sum to 1") != std::string::npos);

    CHECK(qlod::build_lods(qlod::LodMesh{}).error_kind == 3);
    CHECK(std::string(qlod::version()).find('.') != std::string::npos);
}
