// SPDX-License-Identifier: MIT
// Fixtures: tiny quad meshes drawn in code (see fixtures.h for the index conventions) and the topology
// summary. Method: positions and quads by formula, twins by a map from directed edge to half-edge
// (fixtures are tiny), vertex links by QuadStore::rebuild_vertex_links(). The self-adjacent and
// self-intersecting poly-chords are made from a torus by quad collapses, which splice poly-chords.
#include "fixtures.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <utility>

#include "ops.h"
#include "quad_collapse.h"

namespace qlod {

void make_store(QuadStore& out, const std::vector<Vec3f>& positions, const std::vector<std::array<uint32_t, 4>>& quads) {
    out = QuadStore();
    out.init();
    for (Vec3f p : positions) out.add_vertex(p);
    for (const auto& q : quads) out.add_quad(q[0], q[1], q[2], q[3]);
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> directed;
    for (uint32_t h = 0; h < out.num_halfedges(); ++h) {
        const bool fresh = directed.emplace(std::make_pair(out.he_vert[h], out.head(h)), h).second;
        assert(fresh && "fixture uses an edge twice in one direction");
        (void)fresh;
    }
    for (uint32_t h = 0; h < out.num_halfedges(); ++h) {
        auto it = directed.find({out.head(h), out.he_vert[h]});
        if (it != directed.end()) out.he_twin[h] = it->second;
    }
    out.rebuild_vertex_links();
}

namespace {

// The n x m unit grid of make_grid() as positions and quads: vertex (i, j) is j (n + 1) + i, quad (i, j) is
// j n + i, counter-clockwise.
void grid_mesh(uint32_t n, uint32_t m, std::vector<Vec3f>& pos, std::vector<std::array<uint32_t, 4>>& quads) {
    auto v = [&](uint32_t i, uint32_t j) { return j * (n + 1) + i; };
    for (uint32_t j = 0; j <= m; ++j)
        for (uint32_t i = 0; i <= n; ++i) pos.push_back({float(i), float(j), 0.0f});
    for (uint32_t j = 0; j < m; ++j)
        for (uint32_t i = 0; i < n; ++i) quads.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)});
}

}  // namespace

void make_grid(QuadStore& out, uint32_t n, uint32_t m) {
    std::vector<Vec3f> pos;
    std::vector<std::array<uint32_t, 4>> quads;
    grid_mesh(n, m, pos, quads);
    make_store(out, pos, quads);
}

void make_torus(QuadStore& out, uint32_t n, uint32_t m, float R, float r) {
    std::vector<Vec3f> pos;
    std::vector<std::array<uint32_t, 4>> quads;
    auto v = [&](uint32_t i, uint32_t j) { return (j % m) * n + (i % n); };
    const double pi = 3.14159265358979323846;
    for (uint32_t j = 0; j < m; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            const double u = 2 * pi * i / n, w = 2 * pi * j / m;
            pos.push_back(to_f(Vec3d{(R + r * std::cos(w)) * std::cos(u), (R + r * std::cos(w)) * std::sin(u), r * std::sin(w)}));
        }
    for (uint32_t j = 0; j < m; ++j)
        for (uint32_t i = 0; i < n; ++i) quads.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)});
    make_store(out, pos, quads);
}

void make_jittered_torus(QuadStore& out) {
    make_torus(out, 80, 40);
    for (uint32_t v = 0; v < out.num_vertices(); ++v) out.v_pos[v].z += 0.05f * float((v * 2654435761u) % 1000) / 1000.0f;
}

void make_cylinder(QuadStore& out, uint32_t n, uint32_t m) {
    std::vector<Vec3f> pos;
    std::vector<std::array<uint32_t, 4>> quads;
    auto v = [&](uint32_t i, uint32_t j) { return j * n + (i % n); };
    const double pi = 3.14159265358979323846;
    for (uint32_t j = 0; j <= m; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            const double u = 2 * pi * i / n;
            pos.push_back(to_f(Vec3d{std::cos(u), std::sin(u), double(j)}));
        }
    for (uint32_t j = 0; j < m; ++j)
        for (uint32_t i = 0; i < n; ++i) quads.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)});
    make_store(out, pos, quads);
}

void make_cube(QuadStore& out) {
    std::vector<Vec3f> pos;
    for (uint32_t v = 0; v < 8; ++v) pos.push_back({float(v & 1), float((v >> 1) & 1), float((v >> 2) & 1)});
    make_store(out, pos, {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}});
}

namespace {

// Tutte relaxation: every interior vertex moves to the mean of its edge neighbours (Gauss-Seidel).
void relax_interior(QuadStore& s, int iterations) {
    for (int it = 0; it < iterations; ++it)
        for (uint32_t v = 0; v < s.num_vertices(); ++v) {
            if (s.vertex_dead(v) || s.is_boundary_vertex(v)) continue;
            Vec3d sum{0, 0, 0};
            uint32_t n = 0;
            s.for_each_outgoing(v, [&](uint32_t h) {
                sum += to_d(s.v_pos[s.head(h)]);
                ++n;
            });
            s.v_pos[v] = to_f(sum * (1.0 / n));
        }
}

// Quad collapse of torus quad (i, j) along corners 0-2, the merged vertex at the torus point in the
// middle of the quad. Only topological legality is required: on a torus this coarse, some neighbouring
// quad gets a non-convex corner (check_quad_collapse says normal_flip), which a fixture accepts.
void collapse_torus_quad(QuadStore& s, uint32_t n, uint32_t m, uint32_t i, uint32_t j, float R, float r) {
    OpScratch sc;
    Touched t;
    const double pi = 3.14159265358979323846, u = 2 * pi * (i + 0.5) / n, w = 2 * pi * (j + 0.5) / m;
    const Vec3f target = to_f(Vec3d{(R + r * std::cos(w)) * std::cos(u), (R + r * std::cos(w)) * std::sin(u), r * std::sin(w)});
    const uint32_t f = j * n + i;
    [[maybe_unused]] const Reject why = check_quad_collapse(s, f, 0, target, sc);
    assert(why == Reject::none || why == Reject::normal_flip);
    apply_quad_collapse(s, f, 0, target, t, sc);
}

}  // namespace

void make_valence35(QuadStore& out) {
    const uint32_t n = 6, m = 6;
    std::vector<Vec3f> pos;
    std::vector<std::array<uint32_t, 4>> quads;
    grid_mesh(n, m, pos, quads);
    auto v = [&](uint32_t i, uint32_t j) { return j * (n + 1) + i; };
    // Rotate the edge p-q = v(3,3)-v(4,3) inside the hexagon q, a1, a2, p, b1, b2 of quads 21 and 15.
    const uint32_t p = v(3, 3), q = v(4, 3), a1 = v(4, 4), a2 = v(3, 4), b1 = v(3, 2), b2 = v(4, 2);
    quads[21] = {a1, a2, p, b1};
    quads[15] = {b1, b2, q, a1};
    make_store(out, pos, quads);
    relax_interior(out, 2000);
}

void make_doublet_cascade(QuadStore& out) {
    make_store(out, {{0.7f, 0.7f, 0}, {0.4f, 0.4f, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}},
               {{0, 1, 2, 3}, {0, 3, 4, 1}, {1, 4, 5, 2}});
}

void make_doublet_chord(QuadStore& out, float h) {
    make_store(out, {{0, 0, h}, {1, 0, h}, {1, 1, 0}, {0, 1, 0}, {0, -1, 0}, {1, -1, 0}, {-1, 0, 0}, {2, 0, 0}},
               {{0, 1, 2, 3}, {1, 0, 4, 5}, {0, 3, 6, 4}, {1, 5, 7, 2}});
}

void make_self_adjacent_torus(QuadStore& out) {
    make_torus(out, 6, 6);
    collapse_torus_quad(out, 6, 6, 1, 1, 2.0f, 1.0f);
}

void make_self_intersecting_torus(QuadStore& out) {
    make_torus(out, 6, 6);
    collapse_torus_quad(out, 6, 6, 1, 1, 2.0f, 1.0f);
    collapse_torus_quad(out, 6, 6, 4, 4, 2.0f, 1.0f);
    collapse_torus_quad(out, 6, 6, 1, 4, 2.0f, 1.0f);
}

Topology topology(const QuadStore& s) {
    Topology t;
    t.vertices = s.live_vertices;
    t.faces = s.live_faces;
    int64_t boundary_he = 0, interior_he = 0;
    const uint32_t nh = s.num_halfedges(), nv = s.num_vertices();
    for (uint32_t h = 0; h < nh; ++h) {
        if (s.he_vert[h] == kInvalid) continue;
        if (s.he_twin[h] == kInvalid)
            ++boundary_he;
        else
            ++interior_he;
    }
    t.edges = boundary_he + interior_he / 2;

    // Boundary loops: from a boundary half-edge u -> w the loop continues with w's boundary v_out.
    std::vector<uint8_t> seen(nh, 0);
    for (uint32_t h = 0; h < nh; ++h) {
        if (s.he_vert[h] == kInvalid || s.he_twin[h] != kInvalid || seen[h]) continue;
        ++t.boundary_loops;
        for (uint32_t g = h; !seen[g]; g = s.v_out[s.head(g)]) seen[g] = 1;
    }

    // Components: union-find over the vertices of every quad.
    std::vector<uint32_t> parent(nv);
    for (uint32_t v = 0; v < nv; ++v) parent[v] = v;
    auto find = [&](uint32_t v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    for (uint32_t f = 0; f < s.num_faces(); ++f) {
        if (s.face_dead(f)) continue;
        for (uint32_t k = 1; k < 4; ++k) {
            const uint32_t a = find(s.he_vert[4 * f]), b = find(s.he_vert[4 * f + k]);
            if (a != b) parent[std::max(a, b)] = std::min(a, b);
        }
    }
    for (uint32_t v = 0; v < nv; ++v)
        if (!s.vertex_dead(v) && find(v) == v) ++t.components;
    return t;
}

}  // namespace qlod
