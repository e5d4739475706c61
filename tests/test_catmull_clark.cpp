// SPDX-License-Identifier: MIT
// catmull_clark_split(): tiny meshes drawn in code with exact (hand-computed) output: index layout,
// on-surface and smooth points (cube, tetrahedron, open grid), features, UV seams, normals,
// materials, non-manifold edges, bad input; counts and Euler characteristic on shared models.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "catmull_clark.h"
#include "mesh_io.h"
#include "support.h"

using namespace qlod;

namespace {

PolygonSoup make_soup(const std::vector<Vec3f>& pos, const std::vector<std::vector<uint32_t>>& faces) {
    PolygonSoup s;
    for (Vec3f p : pos) s.positions.push_back(p);
    for (const auto& f : faces) s.add_face(f.data(), uint32_t(f.size()));
    return s;
}

std::vector<uint32_t> corners(const PolygonSoup& s) { return {s.corner_vert.begin(), s.corner_vert.end()}; }

// Unique undirected edges of a soup, sorted, computed independently of the split.
std::vector<std::pair<uint32_t, uint32_t>> edges_of(const PolygonSoup& s) {
    std::vector<std::pair<uint32_t, uint32_t>> e;
    for (size_t f = 0; f < s.num_faces(); ++f) {
        const uint32_t* v = s.face(f);
        const uint32_t n = s.face_size(f);
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t a = v[i], b = v[(i + 1) % n];
            e.push_back({std::min(a, b), std::max(a, b)});
        }
    }
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
    return e;
}

long euler(const PolygonSoup& s) {
    return long(s.num_vertices()) - long(edges_of(s).size()) + long(s.num_faces());
}

// Output index of the edge point of (a, b): V + rank of the edge among the sorted input edges.
uint32_t edge_point(const PolygonSoup& in, uint32_t a, uint32_t b) {
    auto e = edges_of(in);
    auto it = std::lower_bound(e.begin(), e.end(), std::make_pair(std::min(a, b), std::max(a, b)));
    REQUIRE(it != e.end());
    return uint32_t(in.num_vertices() + (it - e.begin()));
}

void check_pos(Vec3f p, double x, double y, double z) {
    CHECK(p.x == Approx(x).margin(1e-6));
    CHECK(p.y == Approx(y).margin(1e-6));
    CHECK(p.z == Approx(z).margin(1e-6));
}

// Twice the signed area of a planar polygon in the xy plane.
double signed_area_xy(const PolygonSoup& s, size_t f) {
    const uint32_t* v = s.face(f);
    const uint32_t n = s.face_size(f);
    double a = 0;
    for (uint32_t i = 0; i < n; ++i) {
        Vec3f p = s.positions[v[i]], q = s.positions[v[(i + 1) % n]];
        a += double(p.x) * q.y - double(q.x) * p.y;
    }
    return a;
}

// The unit cube, vertex x + 2y + 4z at (x, y, z), faces counter-clockwise seen from outside.
PolygonSoup unit_cube() {
    std::vector<Vec3f> pos;
    for (int i = 0; i < 8; ++i) pos.push_back({float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)});
    return make_soup(pos, {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}});
}

// A 2 x 2 grid of quads on vertices i + 3j at (i, j, z), z = 2 at (1, 0), 1 at (1, 1), else 0.
PolygonSoup bumped_grid() {
    std::vector<Vec3f> pos;
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) pos.push_back({float(i), float(j), i == 1 ? (j == 0 ? 2.f : j == 1 ? 1.f : 0.f) : 0.f});
    return make_soup(pos, {{0, 1, 4, 3}, {1, 2, 5, 4}, {3, 4, 7, 6}, {4, 5, 8, 7}});
}

}  // namespace

TEST_CASE("split: a triangle becomes three quads", "[catmull_clark]") {
    PolygonSoup in = make_soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
    PolygonSoup out;
    REQUIRE(catmull_clark_split(in, out));
    // Edges (0,1) (0,2) (1,2) -> 3 4 5, face point 6; child i = (v_i, e(i,i+1), face, e(i-1,i)).
    CHECK(corners(out) == std::vector<uint32_t>{0, 3, 6, 4, 1, 5, 6, 3, 2, 4, 6, 5});
    REQUIRE(out.num_faces() == 3);
    REQUIRE(out.num_vertices() == 7);
    check_pos(out.positions[0], 0, 0, 0);
    check_pos(out.positions[3], 0.5, 0, 0);
    check_pos(out.positions[4], 0, 0.5, 0);
    check_pos(out.positions[5], 0.5, 0.5, 0);
    check_pos(out.positions[6], 1.0 / 3, 1.0 / 3, 0);
    for (size_t f = 0; f < 3; ++f) CHECK(signed_area_xy(out, f) > 0);  // counter-clockwise kept
    CHECK(out.corner_uv.empty());
    CHECK(out.corner_nrm.empty());
    CHECK(out.face_material.empty());
}

TEST_CASE("split: a quad becomes four quads", "[catmull_clark]") {
    PolygonSoup in = make_soup({{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}}, {{0, 1, 2, 3}});
    PolygonSoup out;
    REQUIRE(catmull_clark_split(in, out));
    // Edges (0,1) (0,3) (1,2) (2,3) -> 4 5 6 7, face point 8.
    CHECK(corners(out) == std::vector<uint32_t>{0, 4, 8, 5, 1, 6, 8, 4, 2, 7, 8, 6, 3, 5, 8, 7});
    check_pos(out.positions[4], 1, 0, 0);
    check_pos(out.positions[5], 0, 1, 0);
    check_pos(out.positions[6], 2, 1, 0);
    check_pos(out.positions[7], 1, 2, 0);
    check_pos(out.positions[8], 1, 1, 0);
    for (size_t f = 0; f < 4; ++f) CHECK(signed_area_xy(out, f) == Approx(2.0));  // 1 x 1 squares
}

TEST_CASE("split: a pentagon becomes five quads", "[catmull_clark]") {
    std::vector<Vec3f> pos;
    for (int i = 0; i < 5; ++i) pos.push_back({float(std::cos(2 * M_PI * i / 5)), float(std::sin(2 * M_PI * i / 5)), 0});
    PolygonSoup in = make_soup(pos, {{0, 1, 2, 3, 4}});
    PolygonSoup out;
    REQUIRE(catmull_clark_split(in, out));
    // Edges (0,1) (0,4) (1,2) (2,3) (3,4) -> 5..9, face point 10.
    CHECK(corners(out) == std::vector<uint32_t>{0, 5, 10, 6, 1, 7, 10, 5, 2, 8, 10, 7, 3, 9, 10, 8, 4, 6, 10, 9});
    check_pos(out.positions[10], 0, 0, 0);
    check_pos(out.positions[6], (1 + std::cos(8 * M_PI / 5)) / 2, std::sin(8 * M_PI / 5) / 2, 0);
    for (size_t f = 0; f < 5; ++f) CHECK(signed_area_xy(out, f) > 0);
}

TEST_CASE("split: cube, smooth rules, exact points", "[catmull_clark]") {
    PolygonSoup in = unit_cube();
    PolygonSoup out;
    SplitSettings s;
    s.points = SplitSettings::Points::smooth;
    REQUIRE(catmull_clark_split(in, out, s));
    REQUIRE(out.num_faces() == 24);
    REQUIRE(out.num_vertices() == 8 + 12 + 6);
    CHECK(euler(in) == 2);
    CHECK(euler(out) == 2);
    // Hand-computed on the cube [-1,1]^3 (vertex (5/9)(+-1,+-1,+-1), edge point (3/4, 3/4, 0) for the
    // edge (1,1,+-1), face point the face centre), mapped to [0,1]^3: a vertex coordinate 0 -> 2/9 and
    // 1 -> 7/9; an edge point has 1/2 along the edge and 1/8 or 7/8 across; a face point 1/2 in-plane.
    auto vtx = [](float c) { return c == 0 ? 2.0 / 9 : 7.0 / 9; };
    auto across = [](float c) { return c == 0 ? 1.0 / 8 : 7.0 / 8; };
    for (uint32_t v = 0; v < 8; ++v) {
        Vec3f p = in.positions[v];
        check_pos(out.positions[v], vtx(p.x), vtx(p.y), vtx(p.z));
    }
    for (size_t f = 0; f < in.num_faces(); ++f) {
        const uint32_t* v = in.face(f);
        for (uint32_t i = 0; i < 4; ++i) {
            const uint32_t c = in.face_start[f] + i, a = v[i], b = v[(i + 1) % 4];
            REQUIRE(out.corner_vert[4 * c] == a);
            REQUIRE(out.corner_vert[4 * c + 1] == edge_point(in, a, b));
            REQUIRE(out.corner_vert[4 * c + 2] == 8 + 12 + f);
            Vec3f pa = in.positions[a], pb = in.positions[b];
            check_pos(out.positions[out.corner_vert[4 * c + 1]], pa.x == pb.x ? across(pa.x) : 0.5,
                      pa.y == pb.y ? across(pa.y) : 0.5, pa.z == pb.z ? across(pa.z) : 0.5);
        }
        // Face point: the centroid of the face.
        Vec3d cen{0, 0, 0};
        for (uint32_t i = 0; i < 4; ++i) cen += to_d(in.positions[v[i]]) * 0.25;
        check_pos(out.positions[8 + 12 + f], cen.x, cen.y, cen.z);
    }
}

TEST_CASE("split: tetrahedron, smooth and on-surface", "[catmull_clark]") {
    PolygonSoup in = make_soup({{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}},
                               {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}});
    PolygonSoup out;
    REQUIRE(catmull_clark_split(in, out));
    REQUIRE(out.num_faces() == 12);
    REQUIRE(out.num_vertices() == 4 + 6 + 4);
    CHECK(euler(out) == 2);
    check_pos(out.positions[0], 1, 1, 1);
    check_pos(out.positions[edge_point(in, 0, 1)], 1, 0, 0);
    check_pos(out.positions[10], 1.0 / 3, 1.0 / 3, -1.0 / 3);

    // Smooth, by hand: face point -v_missing/3; edge point (v_i + v_j + F + F')/4 = (v_i + v_j)/3;
    // vertex (Q + 2R)/3 with Q = v/9, R = v/3: 7v/27.
    SplitSettings s;
    s.points = SplitSettings::Points::smooth;
    REQUIRE(catmull_clark_split(in, out, s));
    for (uint32_t v = 0; v < 4; ++v) {
        Vec3f p = in.positions[v];
        check_pos(out.positions[v], 7.0 * p.x / 27, 7.0 * p.y / 27, 7.0 * p.z / 27);
        for (uint32_t w = v + 1; w < 4; ++w) {
            Vec3f q = in.positions[w];
            check_pos(out.positions[edge_point(in, v, w)], (p.x + q.x) / 3.0, (p.y + q.y) / 3.0, (p.z + q.z) / 3.0);
        }
    }
    check_pos(out.positions[10], 1.0 / 3, 1.0 / 3, -1.0 / 3);   // face (0,1,2): -v3/3
    check_pos(out.positions[13], -1.0 / 3, -1.0 / 3, -1.0 / 3);  // face (1,3,2): -v0/3
}

TEST_CASE("split: open grid, boundary rules", "[catmull_clark]") {
    PolygonSoup in = bumped_grid();
    PolygonSoup out;
    REQUIRE(catmull_clark_split(in, out));
    REQUIRE(out.num_faces() == 16);
    REQUIRE(out.num_vertices() == 9 + 12 + 4);
    CHECK(euler(in) == 1);
    CHECK(euler(out) == 1);
    check_pos(out.positions[1], 1, 0, 2);  // on-surface keeps the originals
    check_pos(out.positions[edge_point(in, 1, 4)], 1, 0.5, 1.5);

    SplitSettings s;
    s.points = SplitSettings::Points::smooth;
    REQUIRE(catmull_clark_split(in, out, s));
    // Face points: z = 3/4 for the two faces at (1,0), 1/4 for the other two.
    check_pos(out.positions[21], 0.5, 0.5, 0.75);
    check_pos(out.positions[22], 1.5, 0.5, 0.75);
    check_pos(out.positions[23], 0.5, 1.5, 0.25);
    check_pos(out.positions[24], 1.5, 1.5, 0.25);
    check_pos(out.positions[0], 0, 0, 0);       // grid corner, one face: kept
    check_pos(out.positions[1], 1, 0, 1.5);     // boundary: 1/8 (0,0,0) + 6/8 (1,0,2) + 1/8 (2,0,0)
    check_pos(out.positions[4], 1, 1, 0.75);    // interior valence 4: (Q + 2R + S)/4, Q.z 1/2, R.z 3/4
    check_pos(out.positions[3], 0, 1, 0);       // boundary, flat
    check_pos(out.positions[edge_point(in, 0, 1)], 0.5, 0, 1);       // boundary edge: midpoint
    check_pos(out.positions[edge_point(in, 1, 4)], 1, 0.5, 1.125);   // (p1 + p4 + F_A + F_B)/4
    check_pos(out.positions[edge_point(in, 4, 7)], 1, 1.5, 0.375);   // (1 + 0 + 1/4 + 1/4)/4
}

TEST_CASE("split: feature edges are split and act as creases", "[catmull_clark]") {
    PolygonSoup in = bumped_grid();
    in.feature_edges = {4, 3, 3, 4, 0, 8};  // (3,4) twice, and (0,8) which is no edge of the mesh
    PolygonSoup out;
    REQUIRE(catmull_clark_split(in, out));
    const uint32_t m = edge_point(in, 3, 4);
    CHECK(out.feature_edges == std::vector<uint32_t>{3, m, m, 4, 0, 8});

    SplitSettings s;
    s.points = SplitSettings::Points::smooth;
    REQUIRE(catmull_clark_split(in, out, s));
    check_pos(out.positions[m], 0.5, 1, 0.5);          // feature edge: midpoint
    check_pos(out.positions[4], 1, 1, 1);              // one sharp edge: a corner, kept (smooth: 0.75)
    check_pos(out.positions[3], 0, 1, 0);              // three sharp edges: kept
    check_pos(out.positions[1], 1, 0, 1.5);            // unchanged boundary rule
    check_pos(out.positions[edge_point(in, 1, 4)], 1, 0.5, 1.125);
}

TEST_CASE("split: UVs on a two-triangle square, with and without a seam", "[catmull_clark]") {
    PolygonSoup in = make_soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {});
    for (Vec2f t : {Vec2f{0, 0}, Vec2f{1, 0}, Vec2f{1, 1}, Vec2f{2, 0}, Vec2f{3, 1}, Vec2f{2, 1}}) in.uvs.push_back(t);
    const uint32_t f0[3] = {0, 1, 2}, t0[3] = {0, 1, 2};
    const uint32_t f1[3] = {0, 2, 3}, t1[3] = {3, 4, 5};  // the diagonal (0,2) is a seam
    in.add_face(f0, 3, t0);
    in.add_face(f1, 3, t1);
    PolygonSoup out;
    REQUIRE(catmull_clark_split(in, out));
    // Edges (0,1) (0,2) (0,3) (1,2) (2,3) -> vertices 4..8, one point for the diagonal, faces 9, 10.
    REQUIRE(out.num_vertices() == 11);
    CHECK(corners(out) == std::vector<uint32_t>{0, 4, 9, 5, 1, 7, 9, 4, 2, 5, 9, 7,
                                                 0, 5, 10, 6, 2, 8, 10, 5, 3, 6, 10, 8});
    // UVs: the 6 old, then side midpoints by edge (two for the seam: 7 from face 0, 8 from face 1),
    // then the face centres 12 and 13.
    REQUIRE(out.uvs.size() == 14);
    CHECK(std::vector<uint32_t>(out.corner_uv.begin(), out.corner_uv.end()) ==
          std::vector<uint32_t>{0, 6, 12, 7, 1, 10, 12, 6, 2, 7, 12, 10,
                                3, 8, 13, 9, 4, 11, 13, 8, 5, 9, 13, 11});
    auto uv = [&](uint32_t i) { return std::make_pair(out.uvs[i].x, out.uvs[i].y); };
    CHECK(uv(6) == std::make_pair(0.5f, 0.0f));
    CHECK(uv(7) == std::make_pair(0.5f, 0.5f));
    CHECK(uv(8) == std::make_pair(2.5f, 0.5f));
    CHECK(uv(9) == std::make_pair(2.0f, 0.5f));
    CHECK(uv(10) == std::make_pair(1.0f, 0.5f));
    CHECK(uv(11) == std::make_pair(2.5f, 1.0f));
    CHECK(out.uvs[12].x == Approx(2.0 / 3));
    CHECK(out.uvs[12].y == Approx(1.0 / 3));
    CHECK(out.uvs[13].x == Approx(7.0 / 3));
    CHECK(out.uvs[13].y == Approx(2.0 / 3));

    // Without the seam the diagonal gets one shared midpoint UV.
    PolygonSoup joined = make_soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {});
    for (Vec2f t : {Vec2f{0, 0}, Vec2f{1, 0}, Vec2f{1, 1}, Vec2f{0, 1}}) joined.uvs.push_back(t);
    const uint32_t u1[3] = {0, 2, 3};
    joined.add_face(f0, 3, t0);
    joined.add_face(f1, 3, u1);
    REQUIRE(catmull_clark_split(joined, out));
    REQUIRE(out.uvs.size() == 4 + 5 + 2);
    CHECK(out.corner_uv[4 * 2 + 1] == 5);  // face 0, side 2 -> 0
    CHECK(out.corner_uv[4 * 3 + 1] == 5);  // face 1, side 0 -> 2
}

TEST_CASE("split: normals and materials are carried", "[catmull_clark]") {
    PolygonSoup in = make_soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {});
    in.normals.push_back({1, 0, 0});
    in.normals.push_back({0, 1, 0});
    in.normals.push_back({0, 0, 1});
    const uint32_t f[3] = {0, 1, 2}, n[3] = {0, 1, 2};
    in.add_face(f, 3, nullptr, n);
    in.face_material.push_back(7);
    in.materials = {"a", "b", "c", "d", "e", "f", "g", "h"};
    PolygonSoup out;
    REQUIRE(catmull_clark_split(in, out));
    REQUIRE(out.normals.size() == 3 + 3 + 1);
    CHECK(std::vector<uint16_t>(out.face_material.begin(), out.face_material.end()) == std::vector<uint16_t>{7, 7, 7});
    CHECK(out.materials == in.materials);
    CHECK(out.corner_uv.empty());
    // Side (0,1) of corner 0: normalised (1,1,0); the face centre: normalised (1,1,1).
    Vec3f e01 = out.normals[out.corner_nrm[1]];
    check_pos(e01, std::sqrt(0.5), std::sqrt(0.5), 0);
    check_pos(out.normals[out.corner_nrm[2]], 1 / std::sqrt(3.0), 1 / std::sqrt(3.0), 1 / std::sqrt(3.0));
    CHECK(out.corner_nrm[0] == 0);
    CHECK(out.corner_nrm[4] == 1);
}

TEST_CASE("split: a non-manifold edge gets one shared point", "[catmull_clark]") {
    // Three triangles on the edge (0,1).
    PolygonSoup in = make_soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
    PolygonSoup out;
    SplitSettings s;
    s.points = SplitSettings::Points::smooth;
    REQUIRE(catmull_clark_split(in, out, s));
    REQUIRE(out.num_faces() == 9);
    REQUIRE(out.num_vertices() == 5 + 7 + 3);
    const uint32_t m = edge_point(in, 0, 1);
    CHECK(m == 5);
    CHECK(out.corner_vert[4 * 0 + 1] == m);  // face 0 side 0 -> 1
    CHECK(out.corner_vert[4 * 3 + 1] == m);  // face 1 side 1 -> 0
    CHECK(out.corner_vert[4 * 6 + 1] == m);  // face 2 side 0 -> 1
    check_pos(out.positions[m], 0.5, 0, 0);  // non-manifold edges are sharp: midpoint
}

TEST_CASE("split: bad input is a status, not a crash", "[catmull_clark]") {
    PolygonSoup in = make_soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 5}});
    PolygonSoup out;
    REQUIRE(catmull_clark_split(make_soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}), out));
    Status st = catmull_clark_split(in, out);
    CHECK(st.kind() == ErrorKind::bad_input);
    CHECK(st.message() == "catmull_clark_split: face 0: vertex index 5 is out of range (3 vertices)");
    CHECK(out.num_faces() == 0);
    CHECK(out.num_vertices() == 0);
    PolygonSoup bad_feature = make_soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
    bad_feature.feature_edges = {0, 3};
    CHECK(catmull_clark_split(bad_feature, out).kind() == ErrorKind::bad_input);
    PolygonSoup empty;
    REQUIRE(catmull_clark_split(empty, out));
    CHECK(out.num_faces() == 0);
    CHECK(out.num_vertices() == 0);
}

// Counts on shared models: F' = corners, V' = V + E + F, all quads, Euler characteristic kept.
// (V - E + F is kept by any split: V' = V + E + F, E' = 2E + corners, F' = corners.)
static void check_model_split(const std::string& rel, size_t expect_quads, long expect_euler, bool known_euler = true) {
    const std::string path = test::model(rel);
    if (path.empty()) return;
    PolygonSoup in;
    REQUIRE(read_mesh(path, in));
    const size_t e = edges_of(in).size();
    if (known_euler) CHECK(euler(in) == expect_euler);
    expect_euler = euler(in);
    for (auto points : {SplitSettings::Points::on_surface, SplitSettings::Points::smooth}) {
        SplitSettings s;
        s.points = points;
        PolygonSoup out;
        REQUIRE(catmull_clark_split(in, out, s));
        CHECK(out.num_faces() == expect_quads);
        CHECK(out.num_faces() == in.num_corners());
        CHECK(out.num_vertices() == in.num_vertices() + e + in.num_faces());
        size_t non_quads = 0;
        for (size_t f = 0; f < out.num_faces(); ++f) non_quads += out.face_size(f) != 4;
        CHECK(non_quads == 0);
        CHECK(euler(out) == expect_euler);
        CHECK(out.corner_uv.empty() == in.corner_uv.empty());
        CHECK(out.corner_nrm.empty() == in.corner_nrm.empty());
    }
}

TEST_CASE("split: tri/rocker-arm.obj", "[catmull_clark][models]") {
    check_model_split("tri/rocker-arm.obj", 60264, 0);  // 20088 triangles, genus 1
}

TEST_CASE("split: quad_dominant/suzanne.obj", "[catmull_clark][models]") {
    // 32 triangles and 468 quads: 32 * 3 + 468 * 4 quads; open, 3 pieces, 4 boundary loops.
    check_model_split("quad_dominant/suzanne.obj", 1968, 3 * 2 - 4);
}

TEST_CASE("split: tri/dragon_vrip_res2.ply, non-manifold edges", "[catmull_clark][models]") {
    // 202520 triangles with 2534 edges shared by more than two faces: one point per edge all the same.
    check_model_split("tri/dragon_vrip_res2.ply", 607560, 0, false);
}
