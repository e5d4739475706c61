// SPDX-License-Identifier: MIT
// Quadrilateral collapse on meshes drawn in code: exact valences, twins and positions; refused cases.
#include <vector>

#include <catch2/catch.hpp>

#include "doublet_collapse.h"
#include "feature_curves.h"
#include "fixtures.h"
#include "quad_collapse.h"
#include "validate.h"

using namespace qlod;

namespace {

void collapse(QuadStore& s, uint32_t f, uint32_t diag, Vec3f target, OpScratch& sc, Touched& t) {
    const Topology before = topology(s);
    REQUIRE(check_quad_collapse(s, f, diag, target, sc) == Reject::none);
    apply_quad_collapse(s, f, diag, target, t, sc);
    REQUIRE(validate(s));
    REQUIRE(validate_local(s, t.vertices.data(), uint32_t(t.vertices.size())));
    const Topology after = topology(s);
    CHECK(after.euler() == before.euler());
    CHECK(after.boundary_loops == before.boundary_loops);
    CHECK(after.components == before.components);
}

}  // namespace

TEST_CASE("quad collapse: interior quad of a grid", "[quad_collapse]") {
    QuadStore s;
    make_grid(s, 4, 4);
    OpScratch sc;
    Touched t;
    // Quad 5 = (v(1,1), v(2,1), v(2,2), v(1,2)) = (6, 7, 12, 11); corners 0-2 merge.
    const QuadCorners q = quad_collapse_corners(s, 5, 0);
    CHECK(q.a == 6);
    CHECK(q.b == 7);
    CHECK(q.c == 12);
    CHECK(q.d == 11);
    collapse(s, 5, 0, {1.5f, 1.5f, 0}, sc, t);
    CHECK(s.face_dead(5));
    CHECK(s.vertex_dead(12));
    CHECK(s.live_faces == 15);
    CHECK(s.live_vertices == 24);
    CHECK(s.valence(6) == 6);  // 4 + 4 - 2
    CHECK(s.valence(7) == 3);
    CHECK(s.valence(11) == 3);
    CHECK(s.v_pos[6].x == 1.5f);
    CHECK(s.v_pos[6].y == 1.5f);
    // ab and cb became one edge: quad 1's top edge (7 -> 6) and quad 6's left edge (12 -> 7, now 6 -> 7).
    CHECK(s.he_twin[4 * 1 + 2] == 4 * 6 + 3);
    CHECK(s.he_twin[4 * 6 + 3] == 4 * 1 + 2);
    CHECK(s.he_vert[4 * 6 + 3] == 6);
    // ad and cd likewise: quad 4's right edge (6 -> 11) and quad 9's bottom edge (11 -> 6).
    CHECK(s.he_twin[4 * 4 + 1] == 4 * 9 + 0);
    CHECK(t.vertices == std::vector<uint32_t>{6, 7, 11});
    CHECK(t.quads.size() == 6);
    CHECK(t.removed_quads == 1);
    CHECK(t.removed_vertices == 1);
}

TEST_CASE("quad collapse: the other diagonal", "[quad_collapse]") {
    QuadStore s;
    make_grid(s, 4, 4);
    OpScratch sc;
    Touched t;
    const QuadCorners q = quad_collapse_corners(s, 5, 1);  // (7, 12, 11, 6): 7 and 11 merge
    CHECK(q.a == 7);
    CHECK(q.c == 11);
    collapse(s, 5, 1, {1.5f, 1.5f, 0}, sc, t);
    CHECK(s.vertex_dead(11));
    CHECK(s.valence(7) == 6);
    CHECK(s.valence(12) == 3);
    CHECK(s.valence(6) == 3);
}

TEST_CASE("quad collapse: corner quad of a grid, boundary merged vertex", "[quad_collapse]") {
    QuadStore s;
    make_grid(s, 4, 4);
    OpScratch sc;
    Touched t;
    // Quad 0 = (0, 1, 6, 5): the corner 0 merges with the interior vertex 6.
    collapse(s, 0, 0, {0.5f, 0.5f, 0}, sc, t);
    CHECK(s.is_boundary_vertex(0));
    CHECK(s.valence(0) == 4);  // 2 + 4 - 2
    CHECK(s.valence(1) == 2);  // boundary vertices of valence 3 left with one quad each
    CHECK(s.valence(5) == 2);
    CHECK(topology(s).boundary_loops == 1);
}

TEST_CASE("quad collapse: doublets it leaves are removed", "[quad_collapse]") {
    QuadStore s;
    make_grid(s, 4, 4);
    OpScratch sc;
    Touched t;
    collapse(s, 5, 0, {1.5f, 1.5f, 0}, sc, t);  // 7 = v(2,1) now has valence 3
    // Quad 6 is now (7, 8, 13, 6); merging 8 with 6 leaves 7 at valence 2.
    t.clear();
    collapse(s, 6, 1, {2.25f, 1.25f, 0}, sc, t);  // midpoint of 8 and 6
    CHECK(s.valence(7) == 2);
    CHECK(is_doublet(s, 7));
    const uint32_t removed = collapse_doublets(s, t.vertices.data(), uint32_t(t.vertices.size()), t, sc);
    CHECK(removed == 1);
    CHECK(s.vertex_dead(7));
    REQUIRE(validate(s));
    CHECK(s.live_faces == 16 - 3);
    for (uint32_t v = 0; v < s.num_vertices(); ++v) CHECK_FALSE(is_doublet(s, v));
}

TEST_CASE("quad collapse: refused cases", "[quad_collapse]") {
    QuadStore s;
    OpScratch sc;
    SECTION("both diagonal corners on the boundary") {
        make_grid(s, 4, 4);
        CHECK(check_quad_collapse(s, 0, 1, {0.5f, 0.5f, 0}, sc) == Reject::boundary);  // 1 and 5
    }
    SECTION("a cube: the cascade would end in two quads glued on all edges") {
        make_cube(s);
        CHECK(check_quad_collapse(s, 0, 0, {0.5f, 0.5f, 0}, sc) == Reject::link_condition);
        CHECK(check_quad_collapse(s, 3, 1, {0.5f, 1, 0.5f}, sc) == Reject::link_condition);
    }
    SECTION("a and c in another common quad") {
        make_doublet_cascade(s);
        // Quad 0 = (v, x, w, y); x and y are also corners of quad 1 = (v, y, z, x).
        CHECK(check_quad_collapse(s, 0, 1, {0.7f, 0.7f, 0}, sc) == Reject::link_condition);
    }
    SECTION("fold") {
        make_grid(s, 4, 4);
        CHECK(check_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0}, sc) == Reject::none);
        CHECK(check_quad_collapse(s, 5, 0, {3.5f, 3.5f, 0}, sc) == Reject::normal_flip);
        CHECK(check_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0.2f}, sc) == Reject::none);
    }
    SECTION("locks and features") {
        make_grid(s, 4, 4);
        s.v_flags[12] |= kVLocked;
        CHECK(check_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0}, sc) == Reject::locked);
        // A corner absorbs a non-feature vertex in place (quad 5 = v6, v7, v12, v11; diagonal 0 is v6-v12),
        // but never another feature vertex.
        s.v_flags[12] = kVFeature | kVCorner;
        CHECK(check_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0}, sc) == Reject::none);
        s.v_flags[6] = kVFeature;
        CHECK(check_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0}, sc) == Reject::feature);
        s.v_flags[6] = kVFeature | kVCorner;
        CHECK(check_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0}, sc) == Reject::feature);
        s.v_flags[6] = 0;
        {
            Touched t;
            apply_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0}, t, sc);
            const uint32_t kept = s.vertex_dead(6) ? 12 : 6;
            CHECK(s.v_pos[kept].x == 2.0f);  // at v12's place (2, 2), not at the asked (1.5, 1.5)
            CHECK(s.v_pos[kept].y == 2.0f);
            CHECK((s.v_flags[kept] & (kVFeature | kVCorner)) == (kVFeature | kVCorner));
            make_grid(s, 4, 4);
        }
        s.v_flags[12] = kVFeature;
        CHECK(check_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0}, sc) == Reject::none);
        s.v_flags[6] = kVFeature;
        CHECK(check_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0}, sc) == Reject::feature);
    }
    SECTION("stale") {
        make_grid(s, 4, 4);
        Touched t;
        apply_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0}, t, sc);
        CHECK(check_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0}, sc) == Reject::stale);
        CHECK(check_quad_collapse(s, 99, 0, {1.5f, 1.5f, 0}, sc) == Reject::stale);
    }
}

TEST_CASE("quad collapse: UVs of the two merged corners are blended", "[quad_collapse]") {
    QuadStore s;
    make_grid(s, 3, 3);
    // One UV per vertex (no seam): uv index = vertex index, uv = position / 2.
    for (uint32_t v = 0; v < s.num_vertices(); ++v) s.uv.push_back({s.v_pos[v].x / 2, s.v_pos[v].y / 2});
    s.he_uv.resize(s.num_halfedges());
    for (uint32_t h = 0; h < s.num_halfedges(); ++h) s.he_uv[h] = s.he_vert[h];
    OpScratch sc;
    Touched t;
    collapse(s, 4, 0, {1.5f, 1.5f, 0}, sc, t);  // vertex 5 (uv 0.5, 0.5) and 10 (uv 1, 1)
    REQUIRE(s.uv.size() == 17);
    CHECK(s.uv[16].x == 0.75f);
    CHECK(s.uv[16].y == 0.75f);
    uint32_t corners = 0;
    for (uint32_t h = 0; h < s.num_halfedges(); ++h)
        if (s.he_vert[h] == 5) {
            CHECK(s.he_uv[h] == 16);
            ++corners;
        }
    CHECK(corners == 6);
    SECTION("the UV of the placement point, not the mean") {
        make_grid(s, 3, 3);
        s.uv.clear();
        for (uint32_t v = 0; v < s.num_vertices(); ++v) s.uv.push_back({s.v_pos[v].x / 2, s.v_pos[v].y / 2});
        s.he_uv.resize(s.num_halfedges());
        for (uint32_t h = 0; h < s.num_halfedges(); ++h) s.he_uv[h] = s.he_vert[h];
        collapse(s, 4, 0, {1.2f, 1.4f, 0}, sc, t);  // the mean would be (0.75, 0.75)
        REQUIRE(s.uv.size() == 17);
        CHECK(s.uv[16].x == Approx(0.6));
        CHECK(s.uv[16].y == Approx(0.7));
    }
    SECTION("a seam through one of them: the other's corners take its UV of their chart") {
        make_grid(s, 3, 3);
        s.uv.clear();
        for (uint32_t v = 0; v < s.num_vertices(); ++v) s.uv.push_back({s.v_pos[v].x / 2, s.v_pos[v].y / 2});
        s.uv.push_back({9, 9});
        s.he_uv.resize(s.num_halfedges());
        for (uint32_t h = 0; h < s.num_halfedges(); ++h) s.he_uv[h] = s.he_vert[h];
        s.he_uv[4 * 0 + 2] = 16;  // vertex 5's corner in quad 0 has another UV: a seam through 5
        collapse(s, 4, 0, {1.5f, 1.5f, 0}, sc, t);
        CHECK(s.uv.size() == 17);
        CHECK(s.he_uv[4 * 0 + 2] == 16);
        CHECK(s.he_uv[4 * 8 + 0] == 5);  // vertex 10's corner in quad 8, now vertex 5's: 5's UV nearest to 10's
    }
    SECTION("a seam whose only quad on one side of the seam vertex is the collapsed one") {
        // Chart A = quads 4, 5, 7, 8 (the upper right 2 x 2), chart B = the other five; the seam is the
        // path 7 - 6 - 5 - 9 - 13, so vertex 5's only quad in chart A is quad 4 = (5, 6, 10, 9), which dies.
        // Its surviving corners all carry chart B's UV (index 5), the moved vertex 10's all chart A's: they
        // must take 5's UV in chart A (index 21, from the removed quad), not a projected UV on every corner
        // (which closed the seam: found on spot, two charts joined into one).
        make_grid(s, 3, 3);
        s.uv.clear();
        for (uint32_t k = 0; k < 2; ++k)
            for (uint32_t v = 0; v < s.num_vertices(); ++v) s.uv.push_back({s.v_pos[v].x / 2 + 5 * k, s.v_pos[v].y / 2});
        s.he_uv.resize(s.num_halfedges());
        for (uint32_t h = 0; h < s.num_halfedges(); ++h) {
            const uint32_t f = he_face(h);
            const bool in_a = f == 4 || f == 5 || f == 7 || f == 8;
            s.he_uv[h] = s.he_vert[h] + (in_a ? 16 : 0);
        }
        collapse(s, 4, 0, {1.2f, 1.2f, 0}, sc, t);
        CHECK(s.uv.size() == 32);  // no new UV
        uint32_t in_b = 0, in_a = 0;
        for (uint32_t h = 0; h < s.num_halfedges(); ++h) {
            if (s.face_dead(he_face(h)) || s.he_vert[h] != 5) continue;
            const uint32_t f = he_face(h);
            if (f == 0 || f == 1 || f == 3) {
                CHECK(s.he_uv[h] == 5);
                ++in_b;
            }
            if (f == 5 || f == 7 || f == 8) {
                CHECK(s.he_uv[h] == 21);
                ++in_a;
            }
        }
        CHECK(in_b == 3);
        CHECK(in_a == 3);
    }
}

namespace {

// Every column of the store, for "put back bit for bit" checks.
std::vector<uint8_t> store_bytes(const QuadStore& s) {
    std::vector<uint8_t> out;
    auto put = [&](const auto& col) {
        const auto* p = reinterpret_cast<const uint8_t*>(col.data());
        out.insert(out.end(), p, p + col.size() * sizeof(col[0]));
        out.push_back(0xAB);
    };
    put(s.he_vert);
    put(s.he_twin);
    put(s.he_flags);
    put(s.v_pos);
    put(s.v_out);
    put(s.v_flags);
    put(s.he_uv);
    put(s.uv);
    for (uint32_t n : {s.live_faces, s.live_vertices}) out.push_back(uint8_t(n)), out.push_back(uint8_t(n >> 8));
    return out;
}

}  // namespace

// The check applies the collapse and its doublet cascade for real and puts the store back (ops.h,
// trial application): accepted or refused, the store must be bit for bit what it was, UVs included.
TEST_CASE("quad collapse: the trial application puts the store back exactly", "[quad_collapse][inverted]") {
    QuadStore s;
    make_grid(s, 4, 4);
    s.he_uv.resize(s.num_halfedges());
    for (uint32_t h = 0; h < s.num_halfedges(); ++h) s.he_uv[h] = s.he_vert[h];
    s.uv.resize(s.num_vertices());
    for (uint32_t v = 0; v < s.num_vertices(); ++v) s.uv[v] = {s.v_pos[v].x / 4, s.v_pos[v].y / 4};
    OpScratch sc;
    Touched t;
    // First make valence-3 vertices 7 and 11 (quad 5 along 6-12): collapses of their quads that leave
    // them at valence 2 run the doublet cascade inside the trial. Then try every quad and diagonal.
    REQUIRE(check_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0}, sc) == Reject::none);
    apply_quad_collapse(s, 5, 0, {1.5f, 1.5f, 0}, t, sc);
    REQUIRE(validate(s));
    const std::vector<uint8_t> before = store_bytes(s);
    for (uint32_t f = 0; f < s.num_faces(); ++f) {
        if (s.face_dead(f)) continue;
        for (uint32_t diag = 0; diag < 2; ++diag) {
            const QuadCorners q = quad_collapse_corners(s, f, diag);
            const Vec3f mid = to_f((to_d(s.v_pos[q.a]) + to_d(s.v_pos[q.c])) * 0.5);
            const Vec3f far{mid.x + 3, mid.y - 2, 0};  // a placement that inverts quads
            for (Vec3f target : {mid, far}) {
                (void)check_quad_collapse(s, f, diag, target, sc);
                REQUIRE(store_bytes(s) == before);
            }
            // A quad with a boundary vertex on the diagonal goes to that vertex's place whatever is asked.
            const uint32_t ac[2] = {q.a, q.c};
            const Vec3f placed = feature_constrained_position(s, ac, 2, far);
            if (placed.x == far.x && placed.y == far.y) CHECK(check_quad_collapse(s, f, diag, far, sc) != Reject::none);
        }
    }
}

// On a flat grid every accepted collapse, cascade included, leaves no quad with a negative scaled
// Jacobian, whatever the placement asked for.
TEST_CASE("quad collapse: no inverted quad after the cascade on a grid", "[quad_collapse][inverted]") {
    QuadStore s;
    make_grid(s, 6, 6);
    OpScratch sc;
    Touched t;
    uint32_t applied = 0;
    for (uint32_t round = 0; round < 6; ++round)
        for (uint32_t f = 0; f < s.num_faces(); ++f) {
            if (s.face_dead(f)) continue;
            const uint32_t diag = (f + round) & 1;
            const QuadCorners q = quad_collapse_corners(s, f, diag);
            // Off-centre placement, towards a: the kind that makes a cascade quad reflex.
            const Vec3f target = to_f(to_d(s.v_pos[q.a]) * 0.8 + to_d(s.v_pos[q.c]) * 0.2);
            if (check_quad_collapse(s, f, diag, target, sc) != Reject::none) continue;
            t.clear();
            apply_quad_collapse(s, f, diag, target, t, sc);
            collapse_doublets(s, t.vertices.data(), uint32_t(t.vertices.size()), t, sc);
            ++applied;
            REQUIRE(validate(s));
            for (uint32_t g = 0; g < s.num_faces(); ++g)
                if (!s.face_dead(g)) REQUIRE_FALSE(negative_scaled_jacobian(s, g));
        }
    CHECK(applied > 10);
    CHECK(s.live_faces < 20);
}
