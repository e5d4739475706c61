// SPDX-License-Identifier: MIT
// Quad quadrics on a plane and on two planes (a fold): exact accumulated values in the local frame,
// the regularised minimiser on a crease, mean squared distances, and the fallback.
#include <cmath>

#include "build_store.h"
#include "fixtures.h"
#include "quadric.h"
#include "support.h"
#include "validate.h"

using namespace qlod;

namespace {

// Fold along the y axis: two quads on z = 0 (x in [0,2]) and one on x = 0 (z in [0,1]).
//   v0 (0,0,0) v1 (1,0,0) v2 (2,0,0) v3 (0,1,0) v4 (1,1,0) v5 (2,1,0) v6 (0,0,1) v7 (0,1,1)
void make_fold(QuadStore& s) {
    PolygonSoup soup;
    const Vec3f p[8] = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}, {0, 0, 1}, {0, 1, 1}};
    for (auto& q : p) soup.positions.push_back(q);
    const uint32_t f[3][4] = {{0, 1, 4, 3}, {1, 2, 5, 4}, {0, 3, 7, 6}};
    for (auto& q : f) soup.add_face(q, 4);
    BuildReport rep;
    REQUIRE(build_store(soup, s, rep));
    REQUIRE(validate(s));
    REQUIRE(s.num_vertices() == 8);
}

}  // namespace

TEST_CASE("quadric frame: bbox centre and diagonal", "[quadric]") {
    QuadStore s;
    make_fold(s);
    QuadricFrame fr = compute_quadric_frame(s);
    CHECK(fr.centre.x == 1.0);
    CHECK(fr.centre.y == 0.5);
    CHECK(fr.centre.z == 0.5);
    CHECK(fr.scale == Approx(std::sqrt(4.0 + 1.0 + 1.0)));
    Vec3d l = fr.to_local({2, 1, 1});
    CHECK(norm(l) == Approx(0.5));
}

TEST_CASE("quadrics of a plane and of a fold, exact", "[quadric]") {
    QuadStore s;
    make_fold(s);
    QuadricFrame fr = compute_quadric_frame(s);
    QuadricSettings qs;
    qs.boundary_weight = 0;
    qs.crease_weight = 0;  // the crease planes have their own test below
    compute_vertex_quadrics(s, fr, qs);
    const double k = 1.0 / 6.0;  // local units per world unit: 1 / sqrt(6)^2 for areas
    // v1 (1,0,0) lies in quads 0 and 1 (both on z = 0), two centroid triangles each, triangle area 1/4
    // world = k/4 local: weight 4 * k / 4 = k. Plane z_local = -0.5 / sqrt(6): n = (0,0,1), d = 0.5/sqrt(6).
    const QuadricD q1 = vertex_quadric(s, fr, 1);  // about the frame's origin (stored about its vertex)
    const double d = 0.5 / std::sqrt(6.0);
    CHECK(q1.a22 == Approx(k));
    CHECK(q1.a00 == Approx(0).margin(1e-7));
    CHECK(q1.a11 == Approx(0).margin(1e-7));
    CHECK(q1.a02 == Approx(0).margin(1e-7));
    CHECK(std::fabs(q1.b2) == Approx(k * d));
    CHECK(q1.c == Approx(k * d * d));
    CHECK(weight(q1) == Approx(k));
    // v0 is on both planes: k/2 from quad 0 (z plane) and k/2 from quad 2 (x plane, x_local = -1/sqrt(6)).
    const QuadricD q0 = vertex_quadric(s, fr, 0);
    CHECK(q0.a22 == Approx(k / 2));
    CHECK(q0.a00 == Approx(k / 2));
    CHECK(q0.a01 == Approx(0).margin(1e-7));
    CHECK(q0.c == Approx(k / 2 * d * d + k / 2 * (1.0 / 6.0)));
    // Every vertex's quadric vanishes at the vertex itself.
    for (uint32_t v = 0; v < 8; ++v)
        CHECK(evaluate(vertex_quadric(s, fr, v), fr.to_local(s.v_pos[v])) == Approx(0).margin(1e-7));
}

TEST_CASE("merge placement: crease minimiser, midpoint, mean squared distance", "[quadric]") {
    QuadStore s;
    make_fold(s);
    QuadricFrame fr = compute_quadric_frame(s);
    QuadricSettings qs;
    qs.boundary_weight = 0;
    qs.crease_weight = 0;
    qs.regularization = 1e-12;  // (the default 1e-3 pulls 0.1% of the way back to the centroid)
    compute_vertex_quadrics(s, fr, qs);
    const uint32_t g[2] = {0, 1};  // crease vertex + plane vertex
    MergeResult m = evaluate_merge(s, fr, g, 2, Placement::quadric, qs);
    CHECK_FALSE(m.fallback);
    // Rank 2 (two planes): the point of the crease line closest to the centroid (0.5, 0, 0).
    CHECK(m.position.x == Approx(0).margin(1e-6));
    CHECK(m.position.y == Approx(0).margin(1e-6));
    CHECK(m.position.z == Approx(0).margin(1e-6));
    CHECK(m.error == Approx(0).margin(1e-9));
    // Midpoint: 0.5 world from the x plane, which carries 1/4 of the weight (k/2 of 2k):
    // mean squared distance = 1/4 * (0.5 / sqrt 6)^2 = 1/96 in diagonal^2 units.
    MergeResult mid = evaluate_merge(s, fr, g, 2, Placement::midpoint, qs);
    CHECK(mid.position.x == Approx(0.5));
    CHECK(mid.mean_sq == Approx(1.0 / 96.0));
    CHECK(mid.error == Approx((1.0 / 12.0) * (0.25 / 6.0)));
    // A flat pair (rank 1): the minimiser is the centroid itself.
    const uint32_t g2[2] = {1, 2};
    MergeResult flat = evaluate_merge(s, fr, g2, 2, Placement::quadric, qs);
    CHECK(flat.position.x == Approx(1.5));
    CHECK(flat.position.y == Approx(0).margin(1e-6));
    CHECK(flat.position.z == Approx(0).margin(1e-6));
    CHECK(flat.error == Approx(0).margin(1e-9));
}

TEST_CASE("minimiser: full rank solve and refusal when far away", "[quadric]") {
    // Three orthogonal planes through (1, 2, 3): the minimiser is that point.
    QuadricD q;
    add(q, plane_quadric({1, 0, 0}, -1, 1));
    add(q, plane_quadric({0, 1, 0}, -2, 2));
    add(q, plane_quadric({0, 0, 1}, -3, 3));
    CHECK(weight(q) == 6.0);
    QuadricSettings qs;
    qs.regularization = 1e-12;
    Vec3d p;
    REQUIRE(minimize(q, {1.1, 2.1, 2.9}, 1.0, qs, p));
    CHECK(p.x == Approx(1));
    CHECK(p.y == Approx(2));
    CHECK(p.z == Approx(3));
    CHECK(evaluate(q, p) == Approx(0).margin(1e-12));
    CHECK(evaluate(q, {0, 2, 3}) == Approx(1.0));
    // The same optimum seen from a centroid far away with a small group radius: refused.
    CHECK_FALSE(minimize(q, {10, 10, 10}, 0.1, qs, p));
    CHECK(p.x == 10);
    // Empty quadric: the centroid.
    REQUIRE(minimize(QuadricD{}, {4, 5, 6}, 1.0, qs, p));
    CHECK(p.y == 5);
}

TEST_CASE("boundary planes keep an open edge in place", "[quadric]") {
    QuadStore s;
    make_fold(s);
    QuadricFrame fr = compute_quadric_frame(s);
    compute_vertex_quadrics(s, fr);  // boundary_weight 1
    // v2 (2,0,0) is a corner of the open sheet: its quadric now has weight along x and y too.
    QuadricD q = vertex_quadric(s, fr, 2);
    CHECK(q.a00 > 0);
    CHECK(q.a11 > 0);
    CHECK(evaluate(q, fr.to_local(s.v_pos[2])) == Approx(0).margin(1e-7));
    CHECK(evaluate(q, fr.to_local({2.5f, 0, 0})) > 0);
}

TEST_CASE("crease planes: exact on a right-angle fold, a boundary plane on a thin sheet's rim", "[quadric]") {
    QuadStore s;
    make_fold(s);
    QuadricFrame fr = compute_quadric_frame(s);
    QuadricSettings qs;
    qs.boundary_weight = 0;
    qs.crease_weight = 1;
    compute_vertex_quadrics(s, fr, qs);
    // Crease v0-v3 (along y) between quad 0 (normal +z) and quad 2 (+x): theta 90 degrees, (1 - cos) / 2 =
    // 1/2, length^2 1/6 in local units: weight 1/12 on the plane of normal (1, 0, 1) / sqrt 2 through the
    // edge; the planes of the quads alone gave v0 a00 = a22 = 1/12 and a02 = 0.
    for (uint32_t v : {0u, 3u}) {
        const Quadric& q = s.v_quadric[v];
        CHECK(q.a00 == Approx(1.0 / 12 + 1.0 / 24));
        CHECK(q.a22 == Approx(1.0 / 12 + 1.0 / 24));
        CHECK(q.a02 == Approx(1.0 / 24));
        CHECK(q.a11 == Approx(0).margin(1e-7));
        CHECK(evaluate(vertex_quadric(s, fr, v), fr.to_local(s.v_pos[v])) == Approx(0).margin(1e-7));
    }
    // The flat edge v1-v4 adds nothing: v1 has its plane z = 0 only.
    CHECK(s.v_quadric[1].a00 == Approx(0).margin(1e-7));
    CHECK(s.v_quadric[1].a02 == Approx(0).margin(1e-7));

    // A sheet of no thickness: two unit quads back to back along the edge v0-v3 (normals +z and -z). Both
    // quads give the plane z = 0, so moving the rim inwards along x costs nothing without crease planes;
    // with them the edge is a boundary plane x = 0 of weight 1 * 1 * length^2 (1/2 in local units, the
    // diagonal being sqrt 2): moving v0 by 0.5 costs 1/2 * (0.5 / sqrt 2)^2 = 1/16.
    QuadStore sheet;
    make_store(sheet, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}, {{0, 1, 2, 3}, {0, 3, 4, 5}});
    REQUIRE(validate(sheet));
    QuadricFrame fs = compute_quadric_frame(sheet);
    const Vec3f inwards{0.5f, 0, 0};
    qs.crease_weight = 0;
    compute_vertex_quadrics(sheet, fs, qs);
    CHECK(evaluate(vertex_quadric(sheet, fs, 0), fs.to_local(inwards)) == Approx(0).margin(1e-7));
    qs.crease_weight = 1;
    compute_vertex_quadrics(sheet, fs, qs);
    CHECK(evaluate(vertex_quadric(sheet, fs, 0), fs.to_local(inwards)) == Approx(1.0 / 16));
    CHECK(evaluate(vertex_quadric(sheet, fs, 0), fs.to_local(sheet.v_pos[0])) == Approx(0).margin(1e-7));
}

// The stored quadrics are about their vertices (Quadric, store.h): a fine grid in one corner of its
// bounding box (a far quad sets the box: the grid's local coordinates are about -0.5) keeps every vertex's own
// quadric at its own position, exactly 0, at 0 to within 1e-7 of the diagonal. Stored about the frame's
// origin (before session 16) its c was up to a quarter of its weight and the float sum cancelled to about
// 1e-4 (dragon_split1: q90 6.4e-5, q99 1.2e-4, mean edge 6.3e-4), which then acted as an error floor.
TEST_CASE("quadrics keep their precision far from the frame's origin", "[quadric]") {
    std::vector<Vec3f> pos;
    std::vector<std::array<uint32_t, 4>> quads;
    const uint32_t n = 100;
    for (uint32_t j = 0; j <= n; ++j)
        for (uint32_t i = 0; i <= n; ++i)
            pos.push_back({float(i) / n, float(j) / n, 0.01f * std::sin(float(i) * 0.7f) * std::cos(float(j) * 0.3f)});
    for (uint32_t j = 0; j < n; ++j)
        for (uint32_t i = 0; i < n; ++i)
            quads.push_back({j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i});
    const uint32_t far = uint32_t(pos.size());
    for (Vec3f p : {Vec3f{60, 60, 60}, Vec3f{61, 60, 60}, Vec3f{61, 61, 60}, Vec3f{60, 61, 60}}) pos.push_back(p);
    quads.push_back({far, far + 1, far + 2, far + 3});
    QuadStore s;
    make_store(s, pos, quads);
    const QuadricFrame fr = compute_quadric_frame(s);
    compute_vertex_quadrics(s, fr);
    double worst = 0;
    for (uint32_t v = 0; v < far; ++v) {
        const QuadricD q = vertex_quadric(s, fr, v);
        REQUIRE(weight(q) > 0);
        worst = std::max(worst, std::sqrt(std::max(0.0, evaluate(q, fr.to_local(s.v_pos[v]))) / weight(q)));
    }
    INFO("worst own-position residual " << worst << " of the diagonal; grid spacing " << 0.01 * fr.inv_scale);
    CHECK(worst < 1e-7);  // (the float coefficients about the vertex: their rounding is the floor)
    // A merged pair's sum, stored about the merged vertex and read back, evaluates as the double sum does.
    QuadricD sum = vertex_quadric(s, fr, 0);
    add(sum, vertex_quadric(s, fr, 1));
    const Vec3d mid = (fr.to_local(s.v_pos[0]) + fr.to_local(s.v_pos[1])) * 0.5;
    const Quadric stored = to_float(sum, mid);
    const double e = evaluate(sum, mid), f = evaluate(to_double(stored, mid), mid);
    CHECK(f == Approx(e).epsilon(1e-4));
}
