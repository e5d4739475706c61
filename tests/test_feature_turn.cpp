// SPDX-License-Identifier: MIT
// Feature-turn collapse (feature_turn_collapse.h, issue 5): fixtures drawn in code with exact results, and
// the cases that must be refused.
#include <cmath>
#include <cstring>
#include <vector>

#include <catch2/catch.hpp>

#include "build_store.h"
#include "catmull_clark.h"
#include "feature_curves.h"
#include "feature_turn_collapse.h"
#include "fixtures.h"
#include "mesh_io.h"
#include "quadric.h"
#include "validate.h"

using namespace qlod;

namespace {

// The unit cube split once (24 quads, 26 vertices: 8 cube corners of valence 3, 12 edge midpoints and 6
// face centres of valence 4).
void split_cube(QuadStore& s) {
    QuadStore c;
    make_cube(c);
    PolygonSoup soup, split;
    store_to_soup(c, soup);
    REQUIRE(catmull_clark_split(soup, split));
    BuildReport br;
    REQUIRE(build_store(split, s, br));
    REQUIRE(s.live_faces == 24);
    REQUIRE(s.live_vertices == 26);
}

uint32_t vertex_at(const QuadStore& s, float x, float y, float z) {
    for (uint32_t v = 0; v < s.num_vertices(); ++v)
        if (!s.vertex_dead(v) && s.v_pos[v].x == x && s.v_pos[v].y == y && s.v_pos[v].z == z) return v;
    return kInvalid;
}

// Flags as features the edges whose two ends satisfy on(p), then the vertex flags.
template <class F>
void mark_edges(QuadStore& s, F&& on) {
    s.he_flags.assign(s.num_halfedges(), 0);
    for (uint32_t h = 0; h < s.num_halfedges(); ++h)
        if (!s.face_dead(h / 4) && on(s.v_pos[s.he_vert[h]]) && on(s.v_pos[s.head(h)])) s.he_flags[h] = kHFeature;
    mark_feature_vertices(s);
}

// The top face's border (z = 1, not its centre): a closed loop through 4 cube corners and 4 midpoints.
bool top_border(Vec3f p) { return p.z == 1 && !(p.x == 0.5f && p.y == 0.5f); }

uint32_t feature_edges(const QuadStore& s) {
    uint32_t n = 0;
    for (uint32_t h = 0; h < s.num_halfedges(); ++h)
        if (!s.face_dead(h / 4) && (s.he_flags[h] & kHFeature) && (s.he_twin[h] == kInvalid || h < s.he_twin[h])) ++n;
    return n;
}

uint32_t feature_valence(const QuadStore& s, uint32_t v) {
    uint32_t n = 0;
    s.for_each_outgoing(v, [&](uint32_t h) { n += (s.he_flags[h] & kHFeature) != 0; });
    return n;
}

}  // namespace

TEST_CASE("feature turn: a loop around the top of a split cube loses a corner turn", "[feature_turn]") {
    QuadStore s;
    split_cube(s);
    mark_edges(s, top_border);
    FeatureReport r;
    mark_feature_vertices(s, &r);
    REQUIRE(r.vertices == 8);
    REQUIRE(r.corners == 0);  // one closed loop
    REQUIRE(feature_edges(s) == 8);
    const uint32_t w = vertex_at(s, 0, 0, 1), u = vertex_at(s, 0.5f, 0, 1), x = vertex_at(s, 0, 0.5f, 1);
    const uint32_t b = vertex_at(s, 0.5f, 0.5f, 1), q = vertex_at(s, 0, 0, 0.5f);
    const FeatureTurn t = find_feature_turn(s, w);
    REQUIRE(t.b_quad != kInvalid);
    CHECK(t.w == w);
    CHECK(((t.u == u && t.x == x) || (t.u == x && t.x == u)));
    CHECK(t.b == b);
    CHECK(t.q == q);
    // A midpoint of the loop has valence 4, two quads on each side: no turn there; nor at the centre.
    CHECK(find_feature_turn(s, u).b_quad == kInvalid);
    CHECK(find_feature_turn(s, b).b_quad == kInvalid);

    OpScratch sc;
    CHECK(check_feature_turn(s, w, {0.25f, 0.25f, 1}, sc) == Reject::feature);  // off the curve's vertices
    const Vec3f place = s.v_pos[w];
    REQUIRE(check_feature_turn(s, w, place, sc) == Reject::none);
    CHECK(validate(s));  // the check put everything back
    CHECK(s.live_faces == 24);

    Touched touched;
    const uint32_t m = apply_feature_turn(s, w, place, touched, sc);
    REQUIRE(validate(s));
    CHECK(s.live_faces == 22);
    CHECK(s.live_vertices == 24);
    CHECK(s.vertex_dead(w));
    CHECK((m == u || m == x));
    CHECK(s.vertex_dead(m == u ? x : u));
    CHECK(s.v_pos[m].x == 0);
    CHECK(s.v_pos[m].y == 0);
    CHECK(s.v_pos[m].z == 1);
    CHECK((s.v_flags[m] & (kVFeature | kVCorner)) == kVFeature);
    CHECK(feature_valence(s, m) == 2);
    CHECK(feature_edges(s) == 6);
    FeatureReport after;
    mark_feature_vertices(s, &after);
    CHECK(after.vertices == 6);
    CHECK(after.corners == 0);
    CHECK(s.valence(b) == 3);  // b lost the edge u-b (merged with x-b)
    CHECK(s.valence(m) == 5);  // 4 + 4 - 2 after B, - 1 after the doublet at w
    // Euler characteristic kept: 24 - 44 + 22 = 2.
    const Topology top = topology(s);
    CHECK(top.euler() == 2);
}

TEST_CASE("feature turn: with the relaxation, free neighbours slide within their quadrics", "[feature_turn]") {
    QuadStore s;
    split_cube(s);
    mark_edges(s, top_border);
    const QuadricFrame frame = compute_quadric_frame(s);
    const QuadricSettings qs;
    compute_vertex_quadrics(s, frame, qs);
    const TurnRelax relax{&frame, &qs};
    const uint32_t w = vertex_at(s, 0, 0, 1), u = vertex_at(s, 0.5f, 0, 1), x = vertex_at(s, 0, 0.5f, 1);
    // Free vertices around the merged vertex after the turn: the centres of the faces y = 0 and x = 0 (their
    // quadrics: the face's plane) and the midpoint (0, 0, 0.5) of the vertical edge below w (on the cube's
    // edge: two planes, it may only slide along the edge).
    const uint32_t cy = vertex_at(s, 0.5f, 0, 0.5f), cx = vertex_at(s, 0, 0.5f, 0.5f), q = vertex_at(s, 0, 0, 0.5f);
    const Vec3f place = s.v_pos[w];
    const std::vector<Quadric> quadrics(s.v_quadric.begin(), s.v_quadric.end());
    const QuadricD qcy = vertex_quadric(s, frame, cy);
    OpScratch sc;
    REQUIRE(check_feature_turn(s, w, place, sc, &relax) == Reject::none);
    CHECK(s.v_pos[cy].x == 0.5f);  // put back by the check
    CHECK(s.v_pos[cy].z == 0.5f);
    // The quadrics too (stored about their vertices, so the relaxation re-wrote the moved ones): bit for bit.
    for (uint32_t v = 0; v < s.num_vertices(); ++v) CHECK(std::memcmp(&quadrics[v], &s.v_quadric[v], sizeof(Quadric)) == 0);
    Touched touched;
    const uint32_t m = apply_feature_turn(s, w, place, touched, sc, &relax);
    REQUIRE(validate(s));
    CHECK(s.live_faces == 22);
    CHECK((m == u || m == x));
    CHECK(s.v_pos[m].x == 0);  // the merged vertex is not relaxed (a feature vertex)
    CHECK(s.v_pos[m].y == 0);
    CHECK(s.v_pos[m].z == 1);
    CHECK(s.v_pos[cy].y == Approx(0).margin(1e-6));  // in its face's plane
    CHECK(s.v_pos[cx].x == Approx(0).margin(1e-6));
    CHECK((s.v_pos[cy].x != 0.5f || s.v_pos[cy].z != 0.5f));  // but moved
    // On its edge, but for the regularisation's pull (1e-3 of the quadric's weight): 2.5e-4 off it.
    CHECK(s.v_pos[q].x == Approx(0).margin(1e-3));
    CHECK(s.v_pos[q].y == Approx(0).margin(1e-3));
    CHECK(s.v_pos[vertex_at(s, 1, 0, 1)].z == 1);  // feature vertices stay
    // A moved vertex keeps its quadric, now stored about its new place: it evaluates as before.
    const QuadricD moved = vertex_quadric(s, frame, cy);
    for (Vec3f p : {Vec3f{0.5f, 0, 0.5f}, Vec3f{1, 1, 1}, Vec3f{0.2f, 0.3f, 0.9f}, s.v_pos[cy]})
        CHECK(evaluate(moved, frame.to_local(p)) == Approx(evaluate(qcy, frame.to_local(p))).margin(1e-7));
}

TEST_CASE("feature turn: stuck cases are refused", "[feature_turn]") {
    OpScratch sc;
    SECTION("the top loop of a cube: u-b and x-b are both features, the loop would lose an edge to a merge") {
        QuadStore s;
        make_cube(s);
        mark_edges(s, [](Vec3f p) { return p.z == 1; });
        for (uint32_t v = 0; v < 8; ++v) {
            if (s.v_pos[v].z != 1) continue;
            REQUIRE(find_feature_turn(s, v).b_quad != kInvalid);
            CHECK(check_feature_turn(s, v, s.v_pos[v], sc) == Reject::feature);
        }
    }
    SECTION("a curve of two edges between two corners: the corners would merge") {
        QuadStore s;
        split_cube(s);
        mark_edges(s, [](Vec3f p) { return p.z == 1 && (p.x == 0 || p.y == 0) && p.x + p.y <= 0.5f; });
        const uint32_t w = vertex_at(s, 0, 0, 1), u = vertex_at(s, 0.5f, 0, 1);
        REQUIRE((s.v_flags[u] & kVCorner) != 0);
        REQUIRE(find_feature_turn(s, w).b_quad != kInvalid);
        CHECK(check_feature_turn(s, w, s.v_pos[u], sc) == Reject::feature);
        CHECK(check_feature_turn(s, w, s.v_pos[w], sc) == Reject::feature);
    }
    SECTION("a corner end stays where it is") {
        QuadStore s;
        split_cube(s);
        // The curve (0.5, 0, 1) - (0, 0, 1) - (0, 0.5, 1) - (0, 1, 1): (0.5, 0, 1) is an end (a corner).
        mark_edges(s, [](Vec3f p) { return p.z == 1 && p.x == 0 ? true : (p.z == 1 && p.y == 0 && p.x == 0.5f); });
        const uint32_t w = vertex_at(s, 0, 0, 1), u = vertex_at(s, 0.5f, 0, 1);
        REQUIRE((s.v_flags[u] & kVCorner) != 0);
        REQUIRE((s.v_flags[w] & kVCorner) == 0);
        CHECK(check_feature_turn(s, w, s.v_pos[w], sc) == Reject::feature);  // the corner would move
        const Reject at_corner = check_feature_turn(s, w, s.v_pos[u], sc);
        CHECK((at_corner == Reject::none || at_corner == Reject::normal_flip));
    }
    SECTION("no feature turn where the vertex is a corner, of valence 4, or without features") {
        QuadStore s;
        split_cube(s);
        CHECK(find_feature_turn(s, vertex_at(s, 0, 0, 1)).b_quad == kInvalid);  // no flags at all
        mark_edges(s, top_border);
        CHECK(check_feature_turn(s, vertex_at(s, 0.5f, 0, 1), s.v_pos[vertex_at(s, 0.5f, 0, 1)], sc) == Reject::stale);
    }
}
