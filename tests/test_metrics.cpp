// SPDX-License-Identifier: MIT
// compute_stats(): hand-computed figures on meshes drawn in code (square, rhombus, non-convex and
// collinear quads, grids, cube, torus, disjoint and touching cubes, Moebius band, non-manifold edge,
// mixed face sizes), determinism across thread counts, and counts on the shared models.
#include <cmath>
#include <vector>

#include <tbb/global_control.h>

#include "catmull_clark.h"
#include "mesh_io.h"
#include "metrics.h"
#include "support.h"

using namespace qlod;

namespace {

PolygonSoup make_soup(const std::vector<Vec3f>& pos, const std::vector<std::vector<uint32_t>>& faces) {
    PolygonSoup s;
    for (Vec3f p : pos) s.positions.push_back(p);
    for (const auto& f : faces) s.add_face(f.data(), uint32_t(f.size()));
    return s;
}

// Open nx by ny grid of unit squares in the xy plane, counter-clockwise seen from +z.
PolygonSoup grid(uint32_t nx, uint32_t ny, float x0 = 0) {
    std::vector<Vec3f> pos;
    std::vector<std::vector<uint32_t>> faces;
    for (uint32_t j = 0; j <= ny; ++j)
        for (uint32_t i = 0; i <= nx; ++i) pos.push_back({x0 + float(i), float(j), 0});
    auto id = [&](uint32_t i, uint32_t j) { return j * (nx + 1) + i; };
    for (uint32_t j = 0; j < ny; ++j)
        for (uint32_t i = 0; i < nx; ++i) faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    return make_soup(pos, faces);
}

// Unit cube(s) with outward faces; `copies` cubes side by side, `offset` apart along x.
PolygonSoup cubes(int copies, float offset) {
    std::vector<Vec3f> pos;
    std::vector<std::vector<uint32_t>> faces;
    for (int c = 0; c < copies; ++c) {
        const uint32_t b = uint32_t(pos.size());
        for (int k = 0; k < 8; ++k) pos.push_back({offset * c + float(k & 1), float((k >> 1) & 1), float((k >> 2) & 1)});
        const uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
        for (const auto& f : q) faces.push_back({b + f[0], b + f[1], b + f[2], b + f[3]});
    }
    return make_soup(pos, faces);
}

// Closed n by m quad torus.
PolygonSoup torus(uint32_t n, uint32_t m) {
    std::vector<Vec3f> pos;
    std::vector<std::vector<uint32_t>> faces;
    for (uint32_t i = 0; i < n; ++i)
        for (uint32_t j = 0; j < m; ++j) {
            const double u = 2 * M_PI * i / n, v = 2 * M_PI * j / m;
            pos.push_back({float((2 + std::cos(v)) * std::cos(u)), float((2 + std::cos(v)) * std::sin(u)), float(std::sin(v))});
        }
    auto id = [&](uint32_t i, uint32_t j) { return (i % n) * m + (j % m); };
    for (uint32_t i = 0; i < n; ++i)
        for (uint32_t j = 0; j < m; ++j) faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    return make_soup(pos, faces);
}

}  // namespace

TEST_CASE("unit square: sj 1, four right angles, one boundary loop", "[metrics]") {
    MeshStats s = compute_stats(make_soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2, 3}}));
    CHECK(s.vertices == 4);
    CHECK(s.faces == 1);
    CHECK(s.quads == 1);
    CHECK(s.edges == 4);
    CHECK(s.boundary_edges == 4);
    CHECK(s.boundary_loops == 1);
    CHECK(s.components == 1);
    CHECK(s.euler == 1);
    CHECK(s.genus == 0);
    CHECK(s.sj_min == 1.0);
    CHECK(s.sj_mean == 1.0);
    CHECK(s.sj_p5 == 1.0);
    CHECK(s.sj_below_0_3_pct == 0.0);
    CHECK(s.angle_min == 90.0);
    CHECK(s.angle_max == 90.0);
    REQUIRE(s.angle_hist.counts.size() == 18);
    REQUIRE(s.angle_hist.edges.size() == 19);
    CHECK(s.angle_hist.edges[9] == 90.0);
    CHECK(s.angle_hist.counts[9] == 4);  // [90, 100)
    REQUIRE(s.sj_hist.counts.size() == 20);
    CHECK(s.sj_hist.edges.front() == -1.0);
    CHECK(s.sj_hist.edges.back() == 1.0);
    CHECK(s.sj_hist.counts[19] == 1);  // [0.9, 1]
    // Every vertex: boundary, valence 2 (ideal is 3).
    CHECK(s.boundary_vertices == 4);
    CHECK(s.ideal_pct == 0.0);
    CHECK(s.critical == 4);
    CHECK(s.worst_valence == 2);
    CHECK(s.bbox_diagonal == Approx(std::sqrt(2.0)));
}

TEST_CASE("rhombus of 60 degrees: sj = sin 60", "[metrics]") {
    const float h = float(std::sqrt(3.0) / 2);
    MeshStats s = compute_stats(make_soup({{0, 0, 0}, {1, 0, 0}, {1.5f, h, 0}, {0.5f, h, 0}}, {{0, 1, 2, 3}}));
    CHECK(s.sj_min == Approx(std::sin(M_PI / 3)).epsilon(1e-6));
    CHECK(s.angle_min == Approx(60).epsilon(1e-6));
    CHECK(s.angle_max == Approx(120).epsilon(1e-6));
    CHECK(s.angle_hist.counts[6] == 2);   // [60, 70)
    CHECK(s.angle_hist.counts[12] == 2);  // [120, 130)
    CHECK(s.sj_hist.counts[18] == 1);     // 0.866 in [0.8, 0.9)
}

TEST_CASE("non-convex quad: negative sj, exact", "[metrics]") {
    // Reflex corner at p3: e_in = (-0.5, -1.5), e_out = (-1.5, -0.5), cross -2, lengths^2 2.5 -> -0.8.
    MeshStats s = compute_stats(make_soup({{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {1.5f, 0.5f, 0}}, {{0, 1, 2, 3}}));
    CHECK(s.sj_min == Approx(-0.8).epsilon(1e-12));
    CHECK(s.sj_below_0_3_pct == 100.0);
    CHECK(s.sj_hist.counts[2] == 1);  // -0.8 in [-0.8, -0.7)
    CHECK(quad_scaled_jacobian({0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {1.5, 0.5, 0}) == Approx(-0.8).epsilon(1e-15));
    // Same quad seen from below (reversed order): the rule does not depend on the orientation.
    CHECK(quad_scaled_jacobian({1.5, 0.5, 0}, {2, 2, 0}, {2, 0, 0}, {0, 0, 0}) == Approx(-0.8).epsilon(1e-15));
}

TEST_CASE("three collinear corners give sj 0, degenerate quads give 0", "[metrics]") {
    CHECK(quad_scaled_jacobian({0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 0}) == 0.0);
    CHECK(quad_scaled_jacobian({0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}) == 0.0);  // zero-length edge
    // A rectangle 2 x 1 in 3D, tilted: 1.
    CHECK(quad_scaled_jacobian({0, 0, 0}, {2, 0, 0}, {2, 0.6, 0.8}, {0, 0.6, 0.8}) == Approx(1).epsilon(1e-12));
    MeshStats s = compute_stats(make_soup({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 0}}, {{0, 1, 2, 3}}));
    CHECK(s.sj_min == 0.0);
    CHECK(s.degenerate_quads == 0);
    CHECK(s.angle_max == 180.0);
    CHECK(s.angle_hist.counts[17] == 1);  // the straight corner, 180, in the last bin
}

TEST_CASE("3x3 grid: valences, one boundary loop, ideal 75%", "[metrics]") {
    MeshStats s = compute_stats(grid(3, 3));
    CHECK(s.vertices == 16);
    CHECK(s.quads == 9);
    CHECK(s.edges == 24);
    CHECK(s.boundary_edges == 12);
    CHECK(s.boundary_loops == 1);
    CHECK(s.components == 1);
    CHECK(s.euler == 1);
    CHECK(s.genus == 0);
    // 4 corners (boundary valence 2: not ideal), 8 boundary valence 3, 4 interior valence 4.
    CHECK(s.boundary_vertices == 12);
    CHECK(s.critical == 4);
    CHECK(s.ideal_pct == 75.0);
    CHECK(s.worst_valence == 2);
    CHECK(s.max_valence == 4);
    CHECK(s.angle_hist.counts[9] == 36);
    CHECK(s.sj_hist.counts[19] == 9);
}

TEST_CASE("cube: eight valence-3 vertices, genus 0, ideal 0%", "[metrics]") {
    MeshStats s = compute_stats(cubes(1, 0));
    CHECK(s.vertices == 8);
    CHECK(s.quads == 6);
    CHECK(s.edges == 12);
    CHECK(s.boundary_edges == 0);
    CHECK(s.boundary_loops == 0);
    CHECK(s.components == 1);
    CHECK(s.euler == 2);
    CHECK(s.genus == 0);
    CHECK(s.orientable);
    CHECK(s.orientation_conflicts == 0);
    CHECK(s.ideal_pct == 0.0);
    CHECK(s.critical == 8);
    CHECK(s.worst_valence == 3);
    CHECK(s.sj_min == 1.0);
    CHECK(s.angle_hist.counts[9] == 24);
    CHECK(s.bbox_diagonal == Approx(std::sqrt(3.0)));
}

TEST_CASE("quad torus: genus 1, 100% ideal", "[metrics]") {
    MeshStats s = compute_stats(torus(8, 5));
    CHECK(s.vertices == 40);
    CHECK(s.quads == 40);
    CHECK(s.edges == 80);
    CHECK(s.boundary_loops == 0);
    CHECK(s.euler == 0);
    CHECK(s.genus == 1);
    CHECK(s.ideal_pct == 100.0);
    CHECK(s.critical == 0);
    CHECK(s.worst_valence == 4);
    CHECK(s.max_valence == 4);
    // Every torus quad is an isosceles trapezoid: convex, so 0 < sj < 1.
    CHECK(s.sj_min > 0.0);
    CHECK(s.sj_min < 1.0);
}

TEST_CASE("two disjoint cubes: two components, touching cubes: split fan", "[metrics]") {
    MeshStats s = compute_stats(cubes(2, 3));
    CHECK(s.components == 2);
    CHECK(s.euler == 4);
    CHECK(s.genus == 0);
    CHECK(s.nonmanifold_vertices == 0);

    // Cubes sharing one corner vertex: merge vertex 7 of the first with vertex 0 of the second
    // (cube 2 at offset (1,1,1)). The shared vertex has two fans: split, the genus stays 0.
    PolygonSoup two = cubes(2, 0);
    for (size_t i = 8; i < 16; ++i) two.positions[i] = {two.positions[i].x + 1, two.positions[i].y + 1, two.positions[i].z + 1};
    for (auto& c : two.corner_vert)
        if (c == 8) c = 7;
    MeshStats t = compute_stats(two);
    CHECK(t.unreferenced_vertices == 1);  // old vertex 8
    CHECK(t.nonmanifold_vertices == 1);
    CHECK(t.nonmanifold_edges == 0);
    CHECK(t.components == 2);
    CHECK(t.euler == 4);  // 16 fans - 24 edges + 12 faces
    CHECK(t.genus == 0);
    CHECK(t.critical == 15);  // 15 referenced vertices, none ideal (the shared one has valence 6)
    CHECK(t.worst_valence == 6);
}

TEST_CASE("two boundary loops: an open cylinder (annulus)", "[metrics]") {
    // 4 x 1 strip closed around: V 8, E 12, F 4 -> chi 0, two loops, genus 0.
    std::vector<Vec3f> pos;
    std::vector<std::vector<uint32_t>> faces;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 4; ++i) pos.push_back({float(std::cos(M_PI / 2 * i)), float(std::sin(M_PI / 2 * i)), float(j)});
    for (uint32_t i = 0; i < 4; ++i) faces.push_back({i, (i + 1) % 4, 4 + (i + 1) % 4, 4 + i});
    MeshStats s = compute_stats(make_soup(pos, faces));
    CHECK(s.boundary_loops == 2);
    CHECK(s.euler == 0);
    CHECK(s.genus == 0);
    CHECK(s.ideal_pct == 100.0);  // every vertex: boundary, valence 3
    CHECK(s.sj_min == Approx(1).epsilon(1e-6));
}

TEST_CASE("Moebius band is not orientable: genus undefined", "[metrics]") {
    // A strip of 5 quads whose ends are glued with a half twist.
    std::vector<Vec3f> pos;
    for (int i = 0; i < 5; ++i) {
        const double u = 2 * M_PI * i / 5;
        pos.push_back({float(std::cos(u)), float(std::sin(u)), -0.2f});
        pos.push_back({float(std::cos(u)), float(std::sin(u)), 0.2f});
    }
    std::vector<std::vector<uint32_t>> faces;
    for (uint32_t i = 0; i < 4; ++i) faces.push_back({2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1});
    faces.push_back({8, 1, 0, 9});  // bottom of the last column meets the top of the first
    MeshStats s = compute_stats(make_soup(pos, faces));
    CHECK(s.boundary_loops == 1);
    CHECK(s.euler == 0);
    CHECK_FALSE(s.orientable);
    CHECK(s.genus == -1);
}

TEST_CASE("flipped face: conflict counted, still orientable, genus 0", "[metrics]") {
    PolygonSoup g = grid(2, 1);
    std::swap(g.corner_vert[5], g.corner_vert[7]);  // second quad reversed
    MeshStats s = compute_stats(g);
    CHECK(s.orientation_conflicts == 1);
    CHECK(s.orientable);
    CHECK(s.boundary_loops == 1);
    CHECK(s.genus == 0);
}

TEST_CASE("edge shared by three quads: non-manifold, genus undefined", "[metrics]") {
    MeshStats s = compute_stats(make_soup(
        {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, 1, 0}, {0, 0, 1}, {0, 1, 1}},
        {{0, 2, 3, 1}, {1, 5, 4, 0}, {0, 1, 7, 6}}));
    CHECK(s.edges == 10);
    CHECK(s.nonmanifold_edges == 1);
    CHECK(s.boundary_edges == 9);
    CHECK(s.components == 1);
    CHECK(s.genus == -1);
}

TEST_CASE("mixed faces: triangles, quads, pentagons counted by size", "[metrics]") {
    // Pentagon 0-1-2-3-4, quad on its side 1-2 and triangle on its side 3-4, a degenerate quad.
    MeshStats s = compute_stats(make_soup(
        {{0, 0, 0}, {2, 0, 0}, {3, 1, 0}, {1, 2, 0}, {-1, 1, 0}, {3, -1, 0}, {4, 0, 0}, {0, 3, 0}, {5, 5, 0}},
        {{0, 1, 2, 3, 4}, {1, 5, 6, 2}, {4, 3, 7}, {8, 8, 6, 6}}));
    CHECK(s.faces == 4);
    CHECK(s.polygons == 1);
    CHECK(s.quads == 2);
    CHECK(s.triangles == 1);
    CHECK(s.degenerate_faces == 1);
    CHECK(s.degenerate_quads == 1);
    CHECK(s.edges == 5 + 3 + 2 + 1);  // the degenerate quad adds only 6-8
}

TEST_CASE("sj percentile, mean and share below 0.3 by hand", "[metrics]") {
    // 19 unit squares of a 19 x 1 grid plus one separate non-convex quad (sj -0.8).
    PolygonSoup g = grid(19, 1);
    const uint32_t b = uint32_t(g.num_vertices());
    for (Vec3f p : std::vector<Vec3f>{{0, 5, 0}, {2, 5, 0}, {2, 7, 0}, {1.5f, 5.5f, 0}}) g.positions.push_back(p);
    const uint32_t q[4] = {b, b + 1, b + 2, b + 3};
    g.add_face(q, 4);
    MeshStats s = compute_stats(g);
    REQUIRE(s.quads == 20);
    CHECK(s.sj_p5 == Approx(-0.8).epsilon(1e-12));  // ceil(0.05 * 20) = 1st smallest
    CHECK(s.sj_mean == Approx((19 - 0.8) / 20).epsilon(1e-12));
    CHECK(s.sj_below_0_3_pct == 5.0);
    CHECK(s.components == 2);
    // One more square: 21 quads, ceil(1.05) = 2nd smallest is a square.
    PolygonSoup h = grid(20, 1);
    const uint32_t c = uint32_t(h.num_vertices());
    for (Vec3f p : std::vector<Vec3f>{{0, 5, 0}, {2, 5, 0}, {2, 7, 0}, {1.5f, 5.5f, 0}}) h.positions.push_back(p);
    const uint32_t r[4] = {c, c + 1, c + 2, c + 3};
    h.add_face(r, 4);
    CHECK(compute_stats(h).sj_p5 == 1.0);
}

TEST_CASE("no quads: quality figures undefined, counts still there", "[metrics]") {
    MeshStats s = compute_stats(make_soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}}));
    CHECK(s.triangles == 4);
    CHECK(s.genus == 0);
    CHECK(s.euler == 2);
    CHECK(std::isnan(s.sj_min));
    CHECK(std::isnan(s.sj_p5));
    CHECK(s.angle_hist.counts[9] == 0);
    MeshStats e = compute_stats(PolygonSoup{});
    CHECK(e.faces == 0);
    CHECK(e.components == 0);
    CHECK(e.genus == 0);
}

TEST_CASE("stats are identical with one thread and with many", "[metrics]") {
    PolygonSoup quads = torus(60, 40), split;
    REQUIRE(catmull_clark_split(quads, split));
    MeshStats many = compute_stats(split);
    MeshStats one;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        one = compute_stats(split);
    }
    CHECK(one.sj_mean == many.sj_mean);
    CHECK(one.sj_p5 == many.sj_p5);
    CHECK(one.angle_hist.counts == many.angle_hist.counts);
    CHECK(one.sj_hist.counts == many.sj_hist.counts);
    CHECK(one.genus == 1);
    CHECK(many.genus == 1);
    CHECK(many.critical == one.critical);
}

// Shared models: counts from SOURCES.md.
namespace {
struct Expected {
    const char* file;
    uint64_t v, f, tris, quads, loops;
    int64_t genus;  // -1: undefined (non-manifold)
    double irr;     // share of interior vertices with valence other than 4, to 3 decimals; < 0: none given
};
}  // namespace

TEST_CASE("shared models: counts match SOURCES.md", "[metrics][models]") {
    const Expected models[] = {
        {"quad/blub_quadrangulated.obj", 7106, 7104, 0, 7104, 0, 0, 0.005},
        {"quad/spot_quadrangulated.obj", 2930, 2928, 0, 2928, 0, 0, 0.034},
        {"quad/gear.obj", 9934, 9934, 0, 9934, 0, 1, 0.027},
        {"quad/fandisk_quads.off", 766, 764, 0, 764, 0, 0, 0.039},
        {"quad/bigguyhalf.off", 739, 711, 0, 711, 1, 0, 0.133},
        {"quad/horse_quad.obj", 2400, 2398, 0, 2398, 0, 0, 0.057},
        {"quad_dominant/sword-quad-dominant.obj", 22293, 22465, 348, 22117, 0, 0, 0.016},
        {"quad_dominant/suzanne.obj", 507, 500, 32, 468, 4, 0, 0.150},
        {"tri/rocker-arm.obj", 10044, 20088, 20088, 0, 0, 1, -1},
        {"tri/amo_ascii.off", 90112, 180220, 180220, 0, 0, 0, -1},
        {"tri/dragon_vrip_res2.ply", 100250, 202520, 202520, 0, 0, -1, -1},
    };
    for (const Expected& e : models) {
        const std::string path = test::model(e.file);
        if (path.empty()) continue;
        INFO(e.file);
        PolygonSoup soup;
        REQUIRE(read_mesh(path, soup));
        MeshStats s = compute_stats(soup);
        CHECK(s.vertices == e.v);
        CHECK(s.faces == e.f);
        CHECK(s.triangles == e.tris);
        CHECK(s.quads == e.quads);
        CHECK(s.polygons == 0);
        CHECK(s.boundary_loops == e.loops);
        CHECK(s.genus == e.genus);
        if (e.irr >= 0) {
            const uint64_t interior = s.vertices - s.unreferenced_vertices - s.boundary_vertices;
            // Margin one unit in the 3rd decimal: suzanne lists 0.150 where an independent count
            // (a Python dict of edges) also gives 70 / 465 = 0.1505.
            CHECK(double(s.interior_irregular) / double(interior) == Approx(e.irr).margin(0.001));
        }
    }
}

TEST_CASE("dragon_vrip_res2: the 2534 edges with more than two faces are found", "[metrics][models]") {
    const std::string path = test::model("tri/dragon_vrip_res2.ply");
    if (path.empty()) return;
    PolygonSoup soup;
    REQUIRE(read_mesh(path, soup));
    MeshStats s = compute_stats(soup);
    CHECK(s.nonmanifold_edges == 2534);
    CHECK(s.genus == -1);
}

TEST_CASE("dragon_vrip: 151 pieces, 407 boundary loops, genus 46", "[metrics][models]") {
    const std::string path = test::model("tri/dragon_vrip.ply");
    if (path.empty()) return;
    PolygonSoup soup;
    REQUIRE(read_mesh(path, soup));
    MeshStats s = compute_stats(soup);
    CHECK(s.vertices == 437645);
    CHECK(s.triangles == 871414);
    CHECK(s.components == 151);
    CHECK(s.boundary_loops == 407);
    CHECK(s.genus == 46);
    CHECK(s.nonmanifold_edges == 0);
}
