// SPDX-License-Identifier: MIT
// decimate_triangles() (tri_decimate.h): a flat triangulated grid keeps its square (area, boundary,
// orientation) down to a few triangles; rocker-arm stays a closed two-manifold of the same Euler
// characteristic whose vertices are input vertices; non-triangles are refused.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <utility>

#include "mesh_io.h"
#include "support.h"
#include "tri_decimate.h"

using namespace qlod;

namespace {

// n x n unit squares on [0, n]^2, each cut along the same diagonal, counter-clockwise seen from +z.
PolygonSoup triangulated_grid(uint32_t n) {
    PolygonSoup s;
    for (uint32_t y = 0; y <= n; ++y)
        for (uint32_t x = 0; x <= n; ++x) s.positions.push_back({float(x), float(y), 0});
    auto id = [&](uint32_t x, uint32_t y) { return y * (n + 1) + x; };
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
            const uint32_t a[3] = {id(x, y), id(x + 1, y), id(x + 1, y + 1)};
            const uint32_t b[3] = {id(x, y), id(x + 1, y + 1), id(x, y + 1)};
            s.add_face(a, 3);
            s.add_face(b, 3);
        }
    return s;
}

// Directed edges: every one at most once, and the number without their reverse (open boundary).
struct EdgeFigures {
    bool manifold = true;
    size_t edges = 0, boundary = 0;
};
EdgeFigures edge_figures(const PolygonSoup& m) {
    std::set<std::pair<uint32_t, uint32_t>> directed;
    EdgeFigures e;
    for (size_t f = 0; f < m.num_faces(); ++f)
        for (uint32_t k = 0; k < 3; ++k) {
            const uint32_t a = m.face(f)[k], b = m.face(f)[(k + 1) % 3];
            e.manifold &= a != b && directed.insert({a, b}).second;
        }
    for (const auto& [a, b] : directed) {
        const bool twin = directed.count({b, a}) != 0;
        e.boundary += !twin;
        e.edges += twin ? (a < b) : 1;
    }
    return e;
}

}  // namespace

TEST_CASE("tri_decimate: a flat grid keeps its square", "[tri_decimate]") {
    const PolygonSoup in = triangulated_grid(6);  // 72 triangles, 49 vertices
    PolygonSoup out;
    TriDecimateSettings ds;
    ds.target_triangles = 12;
    TriDecimateResult r;
    REQUIRE(decimate_triangles(in, out, ds, &r));
    CHECK(r.triangles == out.num_faces());
    CHECK(r.vertices == out.num_vertices());
    CHECK(r.triangles <= 12);
    CHECK(r.triangles >= 2);
    double area = 0;
    for (size_t f = 0; f < out.num_faces(); ++f) {
        const Vec3f a = out.positions[out.face(f)[0]], b = out.positions[out.face(f)[1]], c = out.positions[out.face(f)[2]];
        const double z = double(b.x - a.x) * (c.y - a.y) - double(b.y - a.y) * (c.x - a.x);
        CHECK(z > 0);  // orientation kept, nothing folded
        area += 0.5 * z;
    }
    CHECK(area == Approx(36.0).epsilon(1e-9));  // boundary vertices slid along the boundary only
    for (size_t v = 0; v < out.num_vertices(); ++v) {  // input vertices, unmoved
        const Vec3f p = out.positions[v];
        CHECK(p.x == std::round(p.x));
        CHECK(p.y == std::round(p.y));
    }
    // The four corners stay: moving one along its boundary would cut the square.
    std::set<std::pair<float, float>> at;
    for (size_t v = 0; v < out.num_vertices(); ++v) at.insert({out.positions[v].x, out.positions[v].y});
    for (auto c : {std::pair<float, float>{0, 0}, {6, 0}, {6, 6}, {0, 6}}) CHECK(at.count(c) == 1);
    const EdgeFigures e = edge_figures(out);
    CHECK(e.manifold);
    CHECK(int64_t(out.num_vertices()) - int64_t(e.edges) + int64_t(out.num_faces()) == 1);  // still a disc
}

TEST_CASE("tri_decimate: rocker-arm stays a closed manifold of input vertices", "[tri_decimate][models]") {
    const std::string path = test::model("tri/rocker-arm.obj");
    if (path.empty()) return;
    PolygonSoup in, out;
    REQUIRE(read_mesh(path, in));
    const EdgeFigures ein = edge_figures(in);
    REQUIRE(ein.manifold);
    REQUIRE(ein.boundary == 0);
    const int64_t chi = int64_t(in.num_vertices()) - int64_t(ein.edges) + int64_t(in.num_faces());
    TriDecimateSettings ds;
    ds.target_triangles = 2000;
    TriDecimateResult r;
    REQUIRE(decimate_triangles(in, out, ds, &r));
    CHECK(out.num_faces() <= 2000);
    CHECK(out.num_faces() >= 1990);  // two per collapse: it stops right at the target
    const EdgeFigures e = edge_figures(out);
    CHECK(e.manifold);
    CHECK(e.boundary == 0);
    CHECK(int64_t(out.num_vertices()) - int64_t(e.edges) + int64_t(out.num_faces()) == chi);
    std::set<std::tuple<float, float, float>> input;
    for (size_t v = 0; v < in.num_vertices(); ++v) input.insert({in.positions[v].x, in.positions[v].y, in.positions[v].z});
    size_t foreign = 0;
    for (size_t v = 0; v < out.num_vertices(); ++v)
        foreign += !input.count({out.positions[v].x, out.positions[v].y, out.positions[v].z});
    CHECK(foreign == 0);
}

TEST_CASE("tri_decimate: faces other than triangles are refused", "[tri_decimate]") {
    PolygonSoup in = triangulated_grid(1);
    const uint32_t quad[4] = {0, 1, 3, 2};
    in.add_face(quad, 4);
    PolygonSoup out;
    const Status s = decimate_triangles(in, out, TriDecimateSettings{});
    CHECK_FALSE(s);
    CHECK(s.message() == "decimate_triangles: a face is not a triangle");
}
