// SPDX-License-Identifier: MIT
// Poly-chord collapse on meshes drawn in code (fixtures.h), with exact expected groups, counts,
// valences and positions; "stuck" chords that must be refused with the right reason.
#include <algorithm>
#include <set>
#include <vector>

#include <catch2/catch.hpp>

#include "doublet_collapse.h"
#include "feature_curves.h"
#include "fixtures.h"
#include "polychord_collapse.h"
#include "validate.h"

using namespace qlod;

namespace {

std::vector<uint32_t> group_of(const PolyChord& c, uint32_t g) { return {c.group(g), c.group(g) + c.group_size(g)}; }

std::set<uint32_t> group_set(const PolyChord& c, uint32_t g) { return {c.group(g), c.group(g) + c.group_size(g)}; }

// The group holding vertex v, or kInvalid.
uint32_t find_group(const PolyChord& c, uint32_t v) {
    for (uint32_t g = 0; g < c.num_groups(); ++g)
        if (group_set(c, g).count(v)) return g;
    return kInvalid;
}

std::vector<Vec3f> centroids(const QuadStore& s, const PolyChord& c) {
    std::vector<Vec3f> p;
    for (uint32_t g = 0; g < c.num_groups(); ++g) {
        Vec3d sum{0, 0, 0};
        for (uint32_t i = 0; i < c.group_size(g); ++i) sum += to_d(s.v_pos[c.group(g)[i]]);
        p.push_back(to_f(sum * (1.0 / c.group_size(g))));
    }
    return p;
}

uint32_t count_valence(const QuadStore& s, uint32_t val) {
    uint32_t n = 0;
    for (uint32_t v = 0; v < s.num_vertices(); ++v) n += !s.vertex_dead(v) && s.valence(v) == val;
    return n;
}

// Collapses the traced chord (which must be legal), checks the invariants and the predicted valences.
void collapse(QuadStore& s, const PolyChord& c, const std::vector<Vec3f>& pos, OpScratch& sc) {
    const Topology before = topology(s);
    // Where each group goes: the position asked for, unless it holds feature or boundary vertices.
    std::vector<Vec3f> expected(c.num_groups());
    for (uint32_t g = 0; g < c.num_groups(); ++g)
        expected[g] = feature_constrained_position(s, c.group(g), c.group_size(g), pos[g]);
    REQUIRE(check_polychord_collapse(s, c, sc, pos.data()) == Reject::none);
    Touched t;
    apply_polychord_collapse(s, c, pos.data(), t, sc);
    REQUIRE(validate(s));
    REQUIRE(validate_local(s, t.vertices.data(), uint32_t(t.vertices.size())));
    const Topology after = topology(s);
    CHECK(after.euler() == before.euler());
    CHECK(after.boundary_loops == before.boundary_loops);
    CHECK(after.components == before.components);
    CHECK(t.removed_quads == c.num_distinct_quads());
    REQUIRE(t.vertices.size() == c.num_groups());
    for (uint32_t g = 0; g < c.num_groups(); ++g) {
        const uint32_t sv = c.group(g)[0];
        CHECK(t.vertices[g] == sv);
        CHECK(s.valence(sv) == c.group_valence_after[g]);
        CHECK(s.is_boundary_vertex(sv) == bool(c.group_boundary[g]));
        CHECK(s.v_pos[sv].x == expected[g].x);
        CHECK(s.v_pos[sv].y == expected[g].y);
        CHECK(s.v_pos[sv].z == expected[g].z);
    }
}

}  // namespace

TEST_CASE("polychord: grid 4x4, row 1 collapses to a 4x3 grid", "[polychord]") {
    QuadStore s;
    make_grid(s, 4, 4);
    OpScratch sc;
    PolyChord c;
    // Quad (0,1) = 4, its right edge v(1,1) -> v(1,2) (corner 1): the chord of row 1.
    REQUIRE(trace_polychord(s, 4 * 4 + 1, c, sc));
    CHECK_FALSE(c.closed);
    CHECK_FALSE(c.self_intersecting);
    CHECK(c.quads == std::vector<uint32_t>{7, 6, 5, 4});          // traced back to the right border first
    CHECK(c.edges == std::vector<uint32_t>{29, 25, 21, 17, 19});  // entries, then quad 4's left edge
    CHECK(c.cycle_rank == 0);
    REQUIRE(c.num_groups() == 5);
    // v(i,j) = 5j + i: groups {v(i,1), v(i,2)} from i = 4 down to 0 (quad 4's left edge runs 10 -> 5).
    CHECK(group_of(c, 0) == std::vector<uint32_t>{9, 14});
    CHECK(group_of(c, 1) == std::vector<uint32_t>{8, 13});
    CHECK(group_of(c, 2) == std::vector<uint32_t>{7, 12});
    CHECK(group_of(c, 3) == std::vector<uint32_t>{6, 11});
    CHECK(group_of(c, 4) == std::vector<uint32_t>{10, 5});
    CHECK(c.vert_valence == std::vector<uint32_t>{3, 3, 4, 4, 4, 4, 4, 4, 3, 3});
    CHECK(c.group_valence_after == std::vector<uint32_t>{3, 4, 4, 4, 3});
    CHECK(c.group_boundary == std::vector<uint8_t>{1, 0, 0, 0, 1});
    CHECK(c.max_edge_length == 1.0f);
    CHECK(c.group_edge_length[2] == 1.0f);

    std::vector<Vec3f> pos = {{4, 1.5f, 0}, {3, 1.5f, 0}, {2, 1.25f, 0}, {1, 1.5f, 0}, {0, 1.5f, 0}};
    collapse(s, c, pos, sc);
    CHECK(s.live_vertices == 20);  // 5 x 4
    CHECK(s.live_faces == 12);     // 4 x 3
    CHECK(count_valence(s, 2) == 4);
    CHECK(count_valence(s, 3) == 10);
    CHECK(count_valence(s, 4) == 6);
    CHECK(s.v_pos[7].y == 1.25f);
    for (uint32_t v : {12u, 13u, 14u, 11u, 5u}) CHECK(s.vertex_dead(v));
    for (uint32_t q : {4u, 5u, 6u, 7u}) CHECK(s.face_dead(q));
    // Row 0 now meets row 2: quad 1's top edge v(2,1) -> v(1,1) is twinned with quad 9's bottom edge.
    CHECK(s.he_twin[4 * 1 + 2] == 4 * 9 + 0);
    CHECK(s.he_vert[4 * 9 + 0] == 6);  // v(1,2) became v(1,1)
}

TEST_CASE("polychord: the trial measures what the doublet cascade takes away", "[polychord][doublet]") {
    QuadStore s;
    make_doublet_chord(s, 0.25f);
    REQUIRE(validate(s));
    CHECK(s.valence(0) == 3);
    CHECK(s.valence(1) == 3);
    OpScratch sc;
    PolyChord c;
    REQUIRE(trace_polychord(s, 4 * 0 + 0, c, sc));  // quad 0's edge 0 -> 1
    CHECK(c.quads.size() == 2);
    REQUIRE(c.num_groups() == 3);
    const uint32_t g = find_group(c, 0);
    CHECK(group_set(c, g) == std::set<uint32_t>{0, 1});
    CHECK(c.group_valence_after[g] == 2);
    // The ridge at height 0.25 merged at its middle: the merged vertex becomes a doublet, whose removal
    // leaves the flat quad (3~2, 6, 4~5, 7); A and B lay 0.25 above it.
    std::vector<Vec3f> pos = centroids(s, c);
    CHECK(check_polychord_collapse(s, c, sc, pos.data()) == Reject::none);
    CHECK(sc.trial.doublet_loss == Approx(0.25).margin(1e-7));
    REQUIRE(validate(s));  // put back
    CHECK(s.live_faces == 4);
    // Without positions there is no trial and nothing measured; a flat ridge loses nothing.
    CHECK(check_polychord_collapse(s, c, sc) == Reject::none);
    CHECK(sc.trial.doublet_loss == 0);
    QuadStore flat;
    make_doublet_chord(flat, 0);
    PolyChord cf;
    REQUIRE(trace_polychord(flat, 0, cf, sc));
    pos = centroids(flat, cf);
    CHECK(check_polychord_collapse(flat, cf, sc, pos.data()) == Reject::none);
    CHECK(sc.trial.doublet_loss == Approx(0).margin(1e-7));
    // Applied with its cascade: one quad is left.
    pos = centroids(s, c);
    Touched t;
    apply_polychord_collapse(s, c, pos.data(), t, sc);
    collapse_doublets(s, t.vertices.data(), uint32_t(t.vertices.size()), t, sc);
    REQUIRE(validate(s));
    CHECK(s.live_faces == 1);
    // A grid's chord leaves no doublet: nothing lost.
    QuadStore grid;
    make_grid(grid, 4, 4);
    PolyChord cg;
    REQUIRE(trace_polychord(grid, 4 * 4 + 1, cg, sc));
    pos = centroids(grid, cg);
    CHECK(check_polychord_collapse(grid, cg, sc, pos.data()) == Reject::none);
    CHECK(sc.trial.doublet_loss == 0);
}

TEST_CASE("polychord: boundary row of a grid", "[polychord]") {
    QuadStore s;
    make_grid(s, 4, 4);
    OpScratch sc;
    PolyChord c;
    REQUIRE(trace_polychord(s, 4 * 0 + 1, c, sc));  // quad 0, row 0
    CHECK(c.group_valence_after == std::vector<uint32_t>{2, 3, 3, 3, 2});
    CHECK(check_polychord_collapse(s, c, sc) == Reject::none);
    collapse(s, c, centroids(s, c), sc);
    CHECK(s.live_faces == 12);
    CHECK(count_valence(s, 2) == 4);
}

TEST_CASE("polychord: torus 5x4 loop collapses to a 5x3 torus", "[polychord]") {
    QuadStore s;
    make_torus(s, 5, 4);
    OpScratch sc;
    PolyChord c;
    REQUIRE(trace_polychord(s, 4 * 7 + 1, c, sc));  // quad (2,1): the loop of row 1
    CHECK(c.closed);
    CHECK(c.quads == std::vector<uint32_t>{7, 6, 5, 9, 8});
    REQUIRE(c.num_groups() == 5);
    CHECK(group_of(c, 0) == std::vector<uint32_t>{8, 13});  // v(3,1), v(3,2)
    CHECK(c.group_valence_after == std::vector<uint32_t>{4, 4, 4, 4, 4});
    collapse(s, c, centroids(s, c), sc);
    CHECK(s.live_vertices == 15);
    CHECK(s.live_faces == 15);
    CHECK(count_valence(s, 4) == 15);
    CHECK(topology(s).euler() == 0);

    // Again: 5x2 would join each pair of vertices by two edges.
    REQUIRE(trace_polychord(s, 4 * 12 + 1, c, sc));  // a quad of row 2
    CHECK(check_polychord_collapse(s, c, sc) == Reject::link_condition);
}

TEST_CASE("polychord: valence 3/5 pair merges into a valence-4 vertex", "[polychord]") {
    QuadStore s;
    make_valence35(s);
    REQUIRE(validate(s));
    auto v = [](uint32_t i, uint32_t j) { return j * 7 + i; };
    CHECK(s.valence(v(3, 3)) == 3);
    CHECK(s.valence(v(4, 3)) == 3);
    CHECK(s.valence(v(4, 4)) == 5);
    CHECK(s.valence(v(3, 2)) == 5);
    OpScratch sc;
    PolyChord c;
    // Quad 21 = (v(4,4), v(3,4), v(3,3), v(3,2)); its corner 2 runs v(3,3) -> v(3,2), the 3/5 edge.
    REQUIRE(s.he_vert[4 * 21 + 2] == v(3, 3));
    REQUIRE(trace_polychord(s, 4 * 21 + 2, c, sc));
    CHECK_FALSE(c.closed);
    // Row 2 from the left border, quad 21 (turning up), column 3 to the top border.
    CHECK(c.quads == std::vector<uint32_t>{12, 13, 14, 21, 27, 33});
    REQUIRE(c.num_groups() == 7);
    const uint32_t g35 = find_group(c, v(3, 3));
    REQUIRE(g35 != kInvalid);
    CHECK(group_set(c, g35) == std::set<uint32_t>{v(3, 3), v(3, 2)});
    CHECK(c.group_valence_after[g35] == 4);  // 3 + 5 - 4
    const uint32_t g54 = find_group(c, v(4, 4));
    CHECK(group_set(c, g54) == std::set<uint32_t>{v(4, 4), v(3, 4)});
    CHECK(c.group_valence_after[g54] == 5);  // 5 + 4 - 4
    collapse(s, c, centroids(s, c), sc);
    CHECK(s.live_faces == 30);
    CHECK(s.live_vertices == 42);
}

TEST_CASE("polychord: self-adjacent chord merges a group of three", "[polychord]") {
    QuadStore s;
    make_self_adjacent_torus(s);
    REQUIRE(validate(s));
    OpScratch sc;
    PolyChord c;
    REQUIRE(trace_polychord(s, 4 * 6 + 1, c, sc));  // quad (0,1), right edge v(1,1) -> v(1,2)
    CHECK(c.closed);
    CHECK_FALSE(c.self_intersecting);
    CHECK(c.quads.size() == 10);  // row 1 and column 1 without the collapsed quad
    REQUIRE(c.num_groups() == 9);
    // v(i,j) = 6j + i: v(1,1) = 7 (the merged vertex of the quad collapse), v(1,2) = 13, v(2,1) = 8.
    CHECK(group_of(c, 0) == std::vector<uint32_t>{7, 13, 8});
    CHECK(c.group_valence_after[0] == 4);  // 6 + 3 + 3 - 2*2 - 4
    for (uint32_t g = 1; g < 9; ++g) CHECK(c.group_size(g) == 2);
    collapse(s, c, centroids(s, c), sc);
    CHECK(s.live_vertices == 25);
    CHECK(s.live_faces == 25);
    CHECK(count_valence(s, 4) == 25);  // a regular 5 x 5 torus
}

TEST_CASE("polychord: self-intersecting chord", "[polychord]") {
    QuadStore s;
    make_self_intersecting_torus(s);
    REQUIRE(validate(s));
    REQUIRE(s.live_faces == 33);
    OpScratch sc;
    PolyChord c;
    REQUIRE(trace_polychord(s, 4 * 10 + 1, c, sc));  // quad (4,1), horizontally
    CHECK(c.closed);
    CHECK(c.self_intersecting);
    CHECK(c.self_intersections == 1);
    CHECK(c.cycle_rank == 1);
    CHECK(c.quads.size() == 18);
    CHECK(std::count(c.quads.begin(), c.quads.end(), 10u) == 2);
    CHECK(c.num_distinct_quads() == 17);
    REQUIRE(c.num_groups() == 12);
    // The crossing quad's four corners v(4,1), v(5,1), v(5,2), v(4,2) form one group.
    const uint32_t gx = find_group(c, 10);
    CHECK(group_set(c, gx) == std::set<uint32_t>{10, 11, 16, 17});
    // The three quad collapses left groups of three around their merged vertices.
    CHECK(group_set(c, find_group(c, 7)) == std::set<uint32_t>{7, 8, 13});
    CHECK(group_set(c, find_group(c, 28)) == std::set<uint32_t>{28, 29, 34});
    CHECK(group_set(c, find_group(c, 25)) == std::set<uint32_t>{25, 26, 31});
    uint32_t pairs = 0;
    for (uint32_t g = 0; g < c.num_groups(); ++g) pairs += c.group_size(g) == 2;
    CHECK(pairs == 8);
    CHECK(c.group_valence_after[gx] == 4);
    collapse(s, c, centroids(s, c), sc);
    CHECK(s.live_vertices == 16);
    CHECK(s.live_faces == 16);
    CHECK(count_valence(s, 4) == 16);  // a regular 4 x 4 torus
}

TEST_CASE("polychord: stuck chords are refused with their reason", "[polychord]") {
    OpScratch sc;
    PolyChord c;
    QuadStore s;

    SECTION("a ring one quad high would merge its two boundary loops") {
        make_cylinder(s, 6, 1);
        REQUIRE(trace_polychord(s, 4 * 0 + 1, c, sc));  // around the ring
        CHECK(c.closed);
        CHECK(check_polychord_collapse(s, c, sc) == Reject::boundary);
    }
    SECTION("a ring two quads high loses one row") {
        make_cylinder(s, 6, 2);
        REQUIRE(trace_polychord(s, 4 * 0 + 1, c, sc));
        CHECK(c.group_valence_after == std::vector<uint32_t>{3, 3, 3, 3, 3, 3});
        collapse(s, c, centroids(s, c), sc);
        CHECK(s.live_faces == 6);
    }
    SECTION("a tube three quads around cannot lose a column (double edges)") {
        make_cylinder(s, 3, 1);
        REQUIRE(trace_polychord(s, 4 * 0 + 0, c, sc));  // up through quad 0
        CHECK_FALSE(c.closed);
        CHECK(c.quads.size() == 1);
        CHECK(check_polychord_collapse(s, c, sc) == Reject::link_condition);
    }
    SECTION("a tube four quads around can") {
        make_cylinder(s, 4, 1);
        REQUIRE(trace_polychord(s, 4 * 0 + 0, c, sc));
        collapse(s, c, centroids(s, c), sc);
        CHECK(s.live_faces == 3);
    }
    SECTION("the belt of a cube would leave two quads glued on all four edges") {
        make_cube(s);
        REQUIRE(trace_polychord(s, 4 * 2 + 1, c, sc));  // front quad, horizontally: the belt
        CHECK(c.closed);
        CHECK(c.quads.size() == 4);
        CHECK(check_polychord_collapse(s, c, sc) == Reject::non_manifold);
    }
    SECTION("a single-row grid would vanish") {
        make_grid(s, 4, 1);
        REQUIRE(trace_polychord(s, 4 * 0 + 1, c, sc));
        CHECK(check_polychord_collapse(s, c, sc) == Reject::boundary);
    }
    SECTION("torus 5x3 cannot lose a row") {
        make_torus(s, 5, 3);
        REQUIRE(trace_polychord(s, 1, c, sc));
        CHECK(check_polychord_collapse(s, c, sc) == Reject::link_condition);
    }
    SECTION("locked and corner vertices refuse") {
        make_grid(s, 4, 4);
        REQUIRE(trace_polychord(s, 4 * 4 + 1, c, sc));
        s.v_flags[12] |= kVLocked;
        CHECK(check_polychord_collapse(s, c, sc) == Reject::locked);
        s.v_flags[12] &= uint8_t(~kVLocked);
        // A corner absorbs the rest of its group (non-feature vertices) in place; two corners never merge.
        s.v_flags[12] |= kVCorner | kVFeature;
        CHECK(check_polychord_collapse(s, c, sc) == Reject::none);
        uint32_t partner = kInvalid;
        for (uint32_t g = 0; g < c.num_groups(); ++g)
            for (uint32_t i = 0; i < c.group_size(g); ++i)
                if (c.group(g)[i] == 12) partner = c.group(g)[i == 0 ? 1 : 0];
        REQUIRE(partner != kInvalid);
        s.v_flags[partner] |= kVCorner | kVFeature;
        CHECK(check_polychord_collapse(s, c, sc) == Reject::feature);
    }
    SECTION("a fold is a normal flip") {
        make_grid(s, 4, 4);
        REQUIRE(trace_polychord(s, 4 * 4 + 1, c, sc));
        std::vector<Vec3f> pos = centroids(s, c);
        pos[2] = {2.0f, 3.5f, 0.0f};  // v(2,1) pulled past row 3
        CHECK(check_polychord_collapse(s, c, sc) == Reject::none);
        CHECK(check_polychord_collapse(s, c, sc, pos.data()) == Reject::normal_flip);
    }
    SECTION("a stale chord") {
        make_grid(s, 4, 4);
        REQUIRE(trace_polychord(s, 4 * 4 + 1, c, sc));
        PolyChord other;
        REQUIRE(trace_polychord(s, 4 * 5 + 0, other, sc));  // column 1 crosses row 1 in quad 5
        Touched t;
        apply_polychord_collapse(s, other, nullptr, t, sc);
        CHECK(check_polychord_collapse(s, c, sc) == Reject::stale);
    }
    SECTION("max_quads") {
        make_torus(s, 5, 4);
        CHECK_FALSE(trace_polychord(s, 1, c, sc, 4));
        CHECK(trace_polychord(s, 1, c, sc, 5));
    }
}

TEST_CASE("polychord: two parallel feature curves are not merged", "[polychord]") {
    QuadStore s;
    make_grid(s, 4, 4);
    s.he_flags.assign(s.num_halfedges(), 0);
    // Feature edges along y = 1 and y = 2 (the two sides of row 1), on both half-edges.
    for (uint32_t h = 0; h < s.num_halfedges(); ++h) {
        const Vec3f a = s.v_pos[s.he_vert[h]], b = s.v_pos[s.head(h)];
        if (a.y == b.y && (a.y == 1.0f || a.y == 2.0f)) s.he_flags[h] |= kHFeature;
    }
    OpScratch sc;
    PolyChord c;
    REQUIRE(trace_polychord(s, 4 * 4 + 1, c, sc));  // row 1: its sides are both features
    CHECK(check_polychord_collapse(s, c, sc) == Reject::feature);
    REQUIRE(trace_polychord(s, 4 * 0 + 1, c, sc));  // row 0: one feature side, kept on the new edge
    collapse(s, c, centroids(s, c), sc);
    uint32_t flagged = 0;
    for (uint32_t h = 0; h < s.num_halfedges(); ++h) flagged += s.he_vert[h] != kInvalid && (s.he_flags[h] & kHFeature);
    CHECK(flagged == 2 * 4 + 4);  // the y = 2 line (interior: 2 half-edges per edge), the y = 1 line (now border)
}
