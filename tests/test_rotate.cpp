// SPDX-License-Identifier: MIT
// Edge and vertex rotations (Tarini et al. 2010) and the valence-improvement pass: exact valences after
// one rotation on fixtures drawn in code, the refused ("stuck") cases, and the pass on shared models with
// validate() and the topology after every single rotation.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "block_simplify.h"
#include "build_store.h"
#include "edge_rotate.h"
#include "fixtures.h"
#include "mesh_io.h"
#include "rotation_deviation.h"
#include "simplify.h"
#include "support.h"
#include "validate.h"
#include "valence_improve.h"
#include "vertex_rotate.h"

using namespace qlod;

namespace {

uint32_t grid_v(uint32_t n, uint32_t i, uint32_t j) { return j * (n + 1) + i; }

// The live quads' vertex cycles, each rotated to start at its smallest vertex, sorted.
std::vector<std::vector<uint32_t>> live_quads(const QuadStore& s) {
    std::vector<std::vector<uint32_t>> out;
    for (uint32_t f = 0; f < s.num_faces(); ++f) {
        if (s.face_dead(f)) continue;
        std::vector<uint32_t> q(s.he_vert.begin() + 4 * f, s.he_vert.begin() + 4 * f + 4);
        std::rotate(q.begin(), std::min_element(q.begin(), q.end()), q.end());
        out.push_back(q);
    }
    std::sort(out.begin(), out.end());
    return out;
}

void same_topology(const Topology& a, const Topology& b) {
    CHECK(a.vertices == b.vertices);
    CHECK(a.edges == b.edges);
    CHECK(a.faces == b.faces);
    CHECK(a.boundary_loops == b.boundary_loops);
    CHECK(a.components == b.components);
}

uint32_t irregular(const QuadStore& s) {
    uint32_t n = 0;
    for (uint32_t v = 0; v < s.num_vertices(); ++v)
        if (!s.vertex_dead(v) && s.valence(v) != (s.is_boundary_vertex(v) ? 3u : 4u)) ++n;
    return n;
}

}  // namespace

TEST_CASE("edge rotation: the valence 3/5 pairs of make_valence35 rotate back to the grid", "[rotate]") {
    QuadStore s;
    make_valence35(s);
    REQUIRE(validate(s));
    const uint32_t p = grid_v(6, 3, 3), q = grid_v(6, 4, 3), a1 = grid_v(6, 4, 4), b1 = grid_v(6, 3, 2);
    CHECK(s.valence(p) == 3);
    CHECK(s.valence(q) == 3);
    CHECK(s.valence(a1) == 5);
    CHECK(s.valence(b1) == 5);
    // Quad 21 = (a1, a2, p, b1): corner 3 runs b1 -> a1, the rotated edge.
    const uint32_t h = 4 * 21 + 3;
    REQUIRE(s.he_vert[h] == b1);
    REQUIRE(s.head(h) == a1);
    Hexagon x;
    REQUIRE(edge_hexagon(s, h, x));
    // hex = b1, b2, q, a1, a2, p (B0 = next(twin) in quad 15 = (b1, b2, q, a1)).
    CHECK(std::vector<uint32_t>(x.vert, x.vert + 6) ==
          std::vector<uint32_t>{b1, grid_v(6, 4, 2), q, a1, grid_v(6, 3, 4), p});
    // Clockwise turns the edge to hex[2] = q and hex[5] = p: energy 4 -> 0; counter-clockwise to the
    // valence-4 corners b2, a2: 5,5,4,4 -> 4,4,5,5, no gain.
    CHECK(edge_rotation_gain(s, h, Rotation::cw) == 4);
    CHECK(edge_rotation_gain(s, h, Rotation::ccw) == 0);
    OpScratch sc;
    const Topology before = topology(s);
    REQUIRE(check_edge_rotation(s, h, Rotation::cw, sc) == Reject::none);
    REQUIRE(validate(s));  // the trial put everything back
    CHECK(s.valence(p) == 3);
    Touched t;
    apply_edge_rotation(s, h, Rotation::cw, t);
    REQUIRE(validate(s));
    same_topology(before, topology(s));
    for (uint32_t v : {p, q, a1, b1}) CHECK(s.valence(v) == 4);
    CHECK(irregular(s) == 4);  // the grid's four corners (boundary valence 2)
    CHECK(t.quads == std::vector<uint32_t>{21, 15});
    // Exactly the 6 x 6 grid again.
    QuadStore g;
    make_grid(g, 6, 6);
    CHECK(live_quads(s) == live_quads(g));
}

TEST_CASE("edge rotation: exact valences on a grid, both directions", "[rotate]") {
    QuadStore s;
    make_grid(s, 4, 4);
    // Quad 5 = quad (1, 1) = (6, 7, 12, 11); corner 0 runs v(1,1) = 6 -> v(2,1) = 7; its twin is in quad 1.
    const uint32_t h = 4 * 5 + 0;
    Hexagon x;
    REQUIRE(edge_hexagon(s, h, x));
    CHECK(std::vector<uint32_t>(x.vert, x.vert + 6) == std::vector<uint32_t>{6, 1, 2, 7, 12, 11});
    CHECK(edge_rotation_gain(s, h, Rotation::ccw) == -4);  // 4,4 -> 3,3; 1 (boundary 3) -> 4, 12 -> 5
    CHECK(edge_rotation_gain(s, h, Rotation::cw) == -4);
    OpScratch sc;
    const Topology before = topology(s);
    SECTION("counter-clockwise") {
        REQUIRE(check_edge_rotation(s, h, Rotation::ccw, sc) == Reject::none);
        Touched t;
        apply_edge_rotation(s, h, Rotation::ccw, t);
        REQUIRE(validate(s));
        same_topology(before, topology(s));
        CHECK(s.valence(6) == 3);
        CHECK(s.valence(7) == 3);
        CHECK(s.valence(1) == 4);
        CHECK(s.valence(12) == 5);
        CHECK(s.valence(2) == 3);
        CHECK(s.valence(11) == 4);
        std::vector<uint32_t> q0(s.he_vert.begin() + 20, s.he_vert.begin() + 24);
        std::vector<uint32_t> q1(s.he_vert.begin() + 4, s.he_vert.begin() + 8);
        CHECK(q0 == std::vector<uint32_t>{1, 2, 7, 12});
        CHECK(q1 == std::vector<uint32_t>{12, 11, 6, 1});
        // Rotating the new edge (1 -> 12 is corner 3 of quad 5) clockwise gives the grid back.
        CHECK(edge_rotation_gain(s, 4 * 5 + 3, Rotation::cw) == 4);
        REQUIRE(check_edge_rotation(s, 4 * 5 + 3, Rotation::cw, sc) == Reject::none);
        apply_edge_rotation(s, 4 * 5 + 3, Rotation::cw, t);
        REQUIRE(validate(s));
        QuadStore g;
        make_grid(g, 4, 4);
        CHECK(live_quads(s) == live_quads(g));
    }
    SECTION("clockwise") {
        REQUIRE(check_edge_rotation(s, h, Rotation::cw, sc) == Reject::none);
        Touched t;
        apply_edge_rotation(s, h, Rotation::cw, t);
        REQUIRE(validate(s));
        same_topology(before, topology(s));
        CHECK(s.valence(6) == 3);
        CHECK(s.valence(7) == 3);
        CHECK(s.valence(2) == 4);   // boundary 3 -> 4
        CHECK(s.valence(11) == 5);
        CHECK(s.valence(1) == 3);
        CHECK(s.valence(12) == 4);
    }
    SECTION("a scaled-Jacobian floor refuses the straight corners") {
        CHECK(check_edge_rotation(s, h, Rotation::ccw, sc, {0.1}) == Reject::normal_flip);
    }
}

TEST_CASE("edge rotation: stuck cases are refused and leave the store as it was", "[rotate]") {
    OpScratch sc;
    SECTION("boundary edge") {
        QuadStore s;
        make_grid(s, 4, 4);
        CHECK(check_edge_rotation(s, 0, Rotation::ccw, sc) == Reject::boundary);
        CHECK(edge_rotation_gain(s, 0, Rotation::ccw) == 0);
    }
    SECTION("feature edge") {
        QuadStore s;
        make_grid(s, 4, 4);
        s.he_flags.assign(s.num_halfedges(), 0);
        const uint32_t h = 4 * 5 + 0;
        s.he_flags[h] = s.he_flags[s.he_twin[h]] = kHFeature;
        CHECK(check_edge_rotation(s, h, Rotation::ccw, sc) == Reject::feature);
        CHECK(check_edge_rotation(s, h, Rotation::cw, sc) == Reject::feature);
    }
    SECTION("locked corner") {
        QuadStore s;
        make_grid(s, 4, 4);
        s.v_flags[12] |= kVLocked;
        CHECK(check_edge_rotation(s, 4 * 5 + 0, Rotation::ccw, sc) == Reject::locked);
    }
    SECTION("an end would become a doublet (interior valence 2)") {
        QuadStore s;
        make_valence35(s);
        // p = v(3,3) has valence 3: every interior edge at it is refused.
        const uint32_t p = grid_v(6, 3, 3);
        uint32_t n = 0;
        s.for_each_outgoing(p, [&](uint32_t h) {
            CHECK(check_edge_rotation(s, h, Rotation::ccw, sc) == Reject::link_condition);
            CHECK(check_edge_rotation(s, h, Rotation::cw, sc) == Reject::link_condition);
            ++n;
        });
        CHECK(n == 3);
        REQUIRE(validate(s));
    }
    SECTION("the two quads share two edges (a doublet): corners not distinct") {
        QuadStore s;
        make_doublet_cascade(s);
        // Quad 0 = (v, x, w, y) = (0, 1, 2, 3); its corner 3 (y -> v) is shared with quad 1 = (v, y, z, x).
        CHECK(check_edge_rotation(s, 3, Rotation::ccw, sc) == Reject::non_manifold);
        CHECK(check_edge_rotation(s, 3, Rotation::cw, sc) == Reject::non_manifold);
    }
    SECTION("would fold a quad") {
        QuadStore s;
        make_grid(s, 4, 4);
        // v(1,1) = 6 pulled right: quads 1 and 5 stay convex, the new quad (12, 11, 6, 1) of the
        // counter-clockwise rotation would have a reflex corner at 6.
        s.v_pos[6] = {1.4f, 1.0f, 0.0f};
        const auto q = live_quads(s);
        CHECK(check_edge_rotation(s, 4 * 5 + 0, Rotation::ccw, sc) == Reject::normal_flip);
        REQUIRE(validate(s));
        CHECK(live_quads(s) == q);
        CHECK(s.valence(6) == 4);
    }
}

TEST_CASE("vertex rotation: exact valences on a grid and the pass rotates it back", "[rotate]") {
    QuadStore s;
    make_grid(s, 4, 4);
    const uint32_t v = 12;  // v(2,2)
    const uint32_t nb[4] = {7, 13, 17, 11}, far[4] = {6, 8, 16, 18};
    // Neighbours pushed 0.2 away from v so that the new quads have no straight corner.
    s.v_pos[7] = {2, 0.8f, 0};
    s.v_pos[13] = {3.2f, 2, 0};
    s.v_pos[17] = {2, 3.2f, 0};
    s.v_pos[11] = {0.8f, 2, 0};
    REQUIRE(validate(s));
    CHECK(vertex_rotation_gain(s, v) == -8);
    OpScratch sc;
    const Topology before = topology(s);
    REQUIRE(check_vertex_rotation(s, v, sc) == Reject::none);
    Touched t;
    apply_vertex_rotation(s, v, t);
    REQUIRE(validate(s));
    same_topology(before, topology(s));
    CHECK(s.valence(v) == 4);
    for (uint32_t n : nb) CHECK(s.valence(n) == 3);
    for (uint32_t d : far) CHECK(s.valence(d) == 5);
    // v's neighbours are now the old far corners.
    std::vector<uint32_t> ring;
    s.for_each_outgoing(v, [&](uint32_t h) { ring.push_back(s.head(h)); });
    std::sort(ring.begin(), ring.end());
    CHECK(ring == std::vector<uint32_t>{6, 8, 16, 18});
    CHECK(vertex_rotation_gain(s, v) == 8);
    const int64_t e = valence_energy_sum(s);
    CHECK(e == 4 + 4 * 1 + 4 * 1);  // four grid corners, four 3s, four 5s

    SECTION("stuck: boundary, feature, locked") {
        CHECK(check_vertex_rotation(s, 0, sc) == Reject::boundary);
        s.v_flags[v] |= kVFeature;
        CHECK(check_vertex_rotation(s, v, sc) == Reject::feature);
        s.v_flags[v] = uint8_t(s.v_flags[v] & ~kVFeature);
        s.v_flags[6] |= kVLocked;
        CHECK(check_vertex_rotation(s, v, sc) == Reject::locked);
    }
    SECTION("a neighbour would become a doublet") {
        // The old neighbours now have valence 3: rotating one of them would take... instead rotate v again
        // after making an old far corner (now a neighbour, valence 5) ... the refusal of valence 3 neighbours:
        // vertex 6 = v(1,1) has neighbours 1, 5 (boundary, 3), 7 (3) and 11 (3) and v: rotating it would leave
        // 7 at valence 2.
        CHECK(check_vertex_rotation(s, 6, sc) == Reject::link_condition);
    }
    SECTION("improve_valences_all undoes it") {
        ValenceImproveStats st;
        Touched t2;
        const uint64_t n = improve_valences_all(s, ValenceImproveSettings{}, sc, t2, &st);
        REQUIRE(validate(s));
        same_topology(before, topology(s));
        CHECK(n >= 1);
        CHECK(st.energy_gain == 8);
        CHECK(valence_energy_sum(s) == 4);
        for (uint32_t u : nb) CHECK(s.valence(u) == 4);
        for (uint32_t d : far) CHECK(s.valence(d) == 4);
    }
}

TEST_CASE("valence improvement on make_valence35: one clockwise edge rotation", "[rotate]") {
    QuadStore s;
    make_valence35(s);
    OpScratch sc;
    Touched t;
    ValenceImproveStats st;
    CHECK(valence_energy_sum(s) == 4 + 4);
    improve_valences_all(s, ValenceImproveSettings{}, sc, t, &st);
    REQUIRE(validate(s));
    CHECK(st.edge_rotations == 1);
    CHECK(st.vertex_rotations == 0);
    CHECK(st.energy_gain == 4);
    CHECK(valence_energy_sum(s) == 4);
    QuadStore g;
    make_grid(g, 6, 6);
    CHECK(live_quads(s) == live_quads(g));
}

namespace {

void improve_model_with(const char* rel, uint32_t quads, uint32_t min_rotations, double max_deviation) {
    const std::string path = test::model(rel);
    if (path.empty()) return;
    PolygonSoup in;
    REQUIRE(read_mesh(path, in));
    QuadStore s;
    BuildReport report;
    REQUIRE(build_store(in, s, report));
    REQUIRE(validate(s));
    if (quads > 0) {
        SimplifySettings ss;
        ss.target_quads = {quads};
        ss.improve_levels = false;
        SimplifyResult sr;
        REQUIRE(simplify(s, ss, nullptr, sr));
        REQUIRE(validate(s));
    }
    const Topology before = topology(s);
    OpScratch sc;
    ValenceImproveSettings cfg;
    cfg.max_ops = 1;
    cfg.max_deviation = max_deviation;
    int64_t energy = valence_energy_sum(s);
    uint32_t irr = irregular(s);
    uint64_t rotations = 0;
    std::vector<uint32_t> seeds;
    for (uint32_t v = 0; v < s.num_vertices(); ++v) seeds.push_back(v);
    for (;;) {
        Touched t;
        ValenceImproveStats st;
        if (improve_valences(s, seeds.data(), uint32_t(seeds.size()), cfg, sc, t, &st) == 0) break;
        ++rotations;
        Status v = validate(s);
        INFO(rel << " after rotation " << rotations << ": " << v.message());
        REQUIRE(v);
        const Topology now = topology(s);
        REQUIRE(now.euler() == before.euler());
        REQUIRE(now.boundary_loops == before.boundary_loops);
        REQUIRE(now.faces == before.faces);
        const int64_t e = valence_energy_sum(s);
        REQUIRE(e == energy - st.energy_gain);
        REQUIRE(e < energy);
        energy = e;
        const uint32_t i = irregular(s);
        REQUIRE(i <= irr);
        irr = i;
        REQUIRE(rotations < 100000);
    }
    INFO(rel);
    INFO(rotations << " rotations");
    CHECK(rotations >= min_rotations);
}

// One rotation at a time over a whole shared model, validate() and the topology after each; the
// energy falls with every rotation and the number of irregular vertices never rises.
// The model is first simplified to `quads` quads without the pass (0: the input as it is). Run without
// the rotations' geometric check (max_deviation 0, as coarse levels run: simplify.h
// rotation_check_below_edge) and with it (the default, as fine levels run).
void improve_model(const char* rel, uint32_t quads, uint32_t min_rotations) {
    for (double max_deviation : {0.0, ValenceImproveSettings{}.max_deviation}) {
        INFO("max_deviation " << max_deviation);
        improve_model_with(rel, quads, min_rotations, max_deviation);
    }
}

}  // namespace

TEST_CASE("valence improvement: spot at 732 quads, one rotation at a time", "[rotate][corpus]") {
    improve_model("quad/spot_quadrangulated.obj", 183, 1);
}
// At 400 quads (without the pass) the horse has 7 rotations to make; at 600 it has none since the
// crease planes of the quadrics (quadric.h) changed the collapse order.
TEST_CASE("valence improvement: horse at 400 quads, one rotation at a time", "[rotate][corpus]") {
    improve_model("quad/horse_quad.obj", 400, 1);
}
TEST_CASE("valence improvement: bigguyhalf (open boundary), one rotation at a time", "[rotate][corpus]") {
    improve_model("quad/bigguyhalf.off", 0, 1);
}

namespace {

template <class T>
void copy_column(const Column<T>& a, Column<T>& b) {
    b.resize(a.size());
    std::copy(a.begin(), a.end(), b.begin());
}

// A copy of an in-memory store (QuadStore is move-only: its columns may be mapped files).
void copy_store(const QuadStore& a, QuadStore& b) {
    copy_column(a.he_vert, b.he_vert);
    copy_column(a.he_twin, b.he_twin);
    copy_column(a.he_flags, b.he_flags);
    copy_column(a.v_pos, b.v_pos);
    copy_column(a.v_out, b.v_out);
    copy_column(a.v_flags, b.v_flags);
    copy_column(a.v_quadric, b.v_quadric);
    copy_column(a.he_uv, b.he_uv);
    copy_column(a.uv, b.uv);
    copy_column(a.he_nrm, b.he_nrm);
    copy_column(a.nrm, b.nrm);
    copy_column(a.f_material, b.f_material);
    b.materials = a.materials;
    b.material_library = a.material_library;
    b.live_faces = a.live_faces;
    b.live_vertices = a.live_vertices;
}

// Applies the first legal edge rotation of the grid-like store s whose gain is zero (a 3/5 pair moved) and
// after which `accept` holds; false when there is none. min_sj -1: a flat grid's rotations have straight
// corners.
template <class Accept>
bool apply_neutral(QuadStore& s, Accept accept) {
    OpScratch sc;
    for (uint32_t h = 0; h < 4 * s.num_faces(); ++h) {
        if (s.face_dead(he_face(h)) || s.he_twin[h] == kInvalid || s.he_twin[h] < h) continue;
        for (Rotation r : {Rotation::ccw, Rotation::cw}) {
            if (edge_rotation_gain(s, h, r) != 0) continue;
            Hexagon x;
            REQUIRE(edge_hexagon(s, h, x));
            int plus = 0, minus = 0;
            for (uint32_t v : x.vert) {
                const int d = int(s.valence(v)) - (s.is_boundary_vertex(v) ? 3 : 4);
                plus += d == 1, minus += d == -1;
            }
            if (plus == 0 || minus == 0) continue;
            if (check_edge_rotation(s, h, r, sc, {-1}) != Reject::none) continue;
            QuadStore t;
            copy_store(s, t);
            Touched touched;
            apply_edge_rotation(t, h, r, touched);
            if (!accept(t)) continue;
            apply_edge_rotation(s, h, r, touched);
            return true;
        }
    }
    return false;
}

uint64_t improve_all(QuadStore& s, bool pairs, ValenceImproveStats* st = nullptr) {
    ValenceImproveSettings cfg;
    cfg.min_sj = -1;
    cfg.pair_moves = pairs;
    OpScratch sc;
    Touched t;
    return improve_valences_all(s, cfg, sc, t, st);
}

}  // namespace

// Pair moves (valence_improve.h): on a 10 x 10 grid one rotation makes two 3/5 pairs (energy 4) that the
// opposite rotation cancels; a neutral rotation then moves one pair a step away, so no single rotation
// pays and the greedy pass is stuck. The pair move rotates it back (neutral) and the paying rotation
// follows: exactly the grid again. Moved two steps away, no pair move can pay: every try is rotated back
// and the store keeps its quads.
TEST_CASE("valence improvement: a pair move brings a moved 3/5 pair back to cancel; a lone try is rotated back",
          "[rotate]") {
    QuadStore grid, s;
    make_grid(grid, 10, 10);
    make_grid(s, 10, 10);
    const int64_t e0 = valence_energy_sum(grid);
    const uint32_t h = 4 * (4 * 10 + 4) + 0;  // quad (4, 4), the edge v(4,4) -> v(5,4)
    OpScratch sc;
    REQUIRE(check_edge_rotation(s, h, Rotation::ccw, sc, {-1}) == Reject::none);
    Touched t;
    apply_edge_rotation(s, h, Rotation::ccw, t);
    REQUIRE(validate(s));
    REQUIRE(valence_energy_sum(s) == e0 + 4);
    auto stuck = [](const QuadStore& q) {
        QuadStore c;
        copy_store(q, c);
        return improve_all(c, false) == 0;
    };
    REQUIRE(apply_neutral(s, stuck));
    REQUIRE(validate(s));
    REQUIRE(valence_energy_sum(s) == e0 + 4);
    const auto moved = live_quads(s);
    SECTION("one step away: cancelled") {
        ValenceImproveStats st;
        QuadStore greedy;
        copy_store(s, greedy);
        CHECK(improve_all(greedy, false) == 0);
        CHECK(live_quads(greedy) == moved);
        CHECK(improve_all(s, true, &st) >= 2);
        REQUIRE(validate(s));
        CHECK(st.pair_moves == 1);
        CHECK(st.energy_gain == 4);
        CHECK(valence_energy_sum(s) == e0);
        CHECK(live_quads(s) == live_quads(grid));
    }
    SECTION("two steps away: every try rotated back") {
        // A second neutral move after which even the pair moves find nothing.
        auto hopeless = [&](const QuadStore& q) {
            QuadStore c;
            copy_store(q, c);
            return live_quads(q) != moved && improve_all(c, true) == 0;
        };
        REQUIRE(apply_neutral(s, hopeless));
        const auto far = live_quads(s);
        ValenceImproveStats st;
        CHECK(improve_all(s, true, &st) == 0);
        REQUIRE(validate(s));
        CHECK(st.pair_moves == 0);
        CHECK(live_quads(s) == far);
        CHECK(valence_energy_sum(s) == e0 + 4);
    }
}

// rotation_deviation.h: the geometric check of the rotations.
namespace {

// Two unit squares sharing the edge P0-P3 = (0,0,0)-(0,1,0): A in the plane z = 0 (x >= 0), B either in the
// same plane (x <= 0) or folded up at a right angle into the plane x = 0 (z >= 0).
void make_hexagon(QuadStore& s, bool fold, double scale = 1, Vec3d shift = {0, 0, 0}) {
    std::vector<Vec3d> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {-1, 1, 0}, {-1, 0, 0}};
    if (fold) p[4] = {0, 1, 1}, p[5] = {0, 0, 1};
    std::vector<Vec3f> pos;
    for (const Vec3d& q : p) pos.push_back(to_f(q * scale + shift));
    make_store(s, pos, {{0, 1, 2, 3}, {3, 4, 5, 0}});
}

}  // namespace

TEST_CASE("rotation deviation: 0 on a flat patch, half the edge length across a right-angle fold", "[rotate]") {
    for (bool fold : {false, true}) {
        QuadStore s;
        make_hexagon(s, fold);
        REQUIRE(validate(s));
        Hexagon x;
        REQUIRE(edge_hexagon(s, 3, x));  // quad 0's corner 3: P3 -> P0, the shared edge
        for (Rotation r : {Rotation::ccw, Rotation::cw}) {
            INFO("fold " << fold << ", rotation " << int(r));
            // Flat: both patches span the same plane. Folded: either new edge (P1-P4 or P2-P5) crosses the
            // fold's inside through (0.5, 0.5, 0.5), 0.5 from both squares; every other sample is nearer.
            // The edges are all 1 long.
            if (!fold) CHECK(edge_rotation_deviation(s, x, r) < 1e-12);
            if (fold) CHECK(edge_rotation_deviation(s, x, r) == Approx(0.5).epsilon(1e-9));
        }
    }
    // A share of the patch's edge length: the same for the fold scaled by 1000 and moved.
    QuadStore big;
    make_hexagon(big, true, 1000, {5, -3, 7});
    Hexagon x;
    REQUIRE(edge_hexagon(big, 3, x));
    CHECK(edge_rotation_deviation(big, x, Rotation::ccw) == Approx(0.5).epsilon(1e-6));
}

TEST_CASE("rotation deviation: a vertex rotation on a grid is 0 flat and grows with the centre's height", "[rotate]") {
    double last = 0;
    for (float z : {0.0f, 0.05f, 0.2f, 0.5f}) {
        QuadStore s;
        make_grid(s, 2, 2);
        const uint32_t v = grid_v(2, 1, 1);
        s.v_pos[v].z = z;
        const double d = vertex_rotation_deviation(s, v);
        INFO("height " << z << ": " << d);
        if (z == 0) CHECK(d < 1e-12);
        else CHECK(d > last);
        last = d;
    }
}

TEST_CASE("valence improvement: a rotation across a spike is refused for its deviation, with the check off it goes",
          "[rotate]") {
    // make_valence35's one paying rotation turns the edge b1-a1 to q-p (the first test above). Raising p
    // and q by h puts the new edge on a ridge the old patch does not have.
    for (double h : {0.0, 0.25}) {
        for (double limit : {0.1, 0.0}) {
            QuadStore s;
            make_valence35(s);
            for (uint32_t v : {grid_v(6, 3, 3), grid_v(6, 4, 3)}) s.v_pos[v].z = float(h);
            REQUIRE(validate(s));
            ValenceImproveSettings cfg;
            cfg.max_deviation = limit;
            OpScratch sc;
            Touched t;
            ValenceImproveStats st;
            improve_valences_all(s, cfg, sc, t, &st);
            REQUIRE(validate(s));
            INFO("height " << h << ", limit " << limit);
            const bool refused = h > 0 && limit > 0;
            CHECK(st.edge_rotations == (refused ? 0u : 1u));
            CHECK(st.refused[size_t(Reject::deviation)] == (refused ? 1u : 0u));
            CHECK(valence_energy_sum(s) == (refused ? 8 : 4));
        }
    }
}

TEST_CASE("rotation check by level: on below 1.3 % of the diagonal, off above", "[rotate]") {
    SimplifySettings s;
    CHECK(s.improve.max_deviation == 0.2);
    CHECK(s.rotation_check_below_edge == 0.013);
    CHECK(level_improve(s, 0.005).max_deviation == 0.2);
    CHECK(level_improve(s, 0.00999).max_deviation == 0.2);  // dragon_split1's 1/256 level (simplify.h)
    CHECK(level_improve(s, 0.0129).max_deviation == 0.2);
    CHECK(level_improve(s, 0.013).max_deviation == 0);  // not below
    CHECK(level_improve(s, 0.018).max_deviation == 0);  // blub's 1/4 level
    CHECK(level_improve(s, 0.3).max_deviation == 0);
    s.rotation_check_below_edge = std::numeric_limits<double>::infinity();
    CHECK(level_improve(s, 1e9).max_deviation == 0.2);
    s.rotation_check_below_edge = 0;
    CHECK(level_improve(s, 1e-9).max_deviation == 0);
    CHECK(level_edge(2.0, 8) == 0.5);
    CHECK(level_edge(2.0, 0) == std::sqrt(2.0));  // at least one quad
    // A 2 x 3 grid of unit quads: area 6, diagonal sqrt(13): 6 / 13 in its frame.
    QuadStore g;
    make_grid(g, 2, 3);
    const QuadricFrame fr = compute_quadric_frame(g);
    CHECK(frame_area(g, fr) == Approx(6.0 / 13.0));
}

namespace {

// A torus of n x n/2 quads (R 2, r 1) with n/8 x n/16 bumps of `amp` of the tube radius and a deterministic
// jitter of up to 0.05 of it, so that the chords' costs differ and quad collapses leave irregular vertices
// for the rotations. simplify_bumps: simplified to a quarter with `cfg` (one level); the level's quads and
// positions and the rotations of its valence improvement.
struct BumpRun {
    std::vector<std::vector<uint32_t>> quads;
    std::vector<Vec3f> pos;
    uint64_t rotations = 0;
};

void make_bumpy_torus(QuadStore& s, uint32_t n, double amp) {
    const uint32_t m = n / 2;
    make_torus(s, n, m);
    const double pi = 3.14159265358979323846;
    for (uint32_t j = 0; j < m; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            const uint32_t v = j * n + i;  // make_torus's numbering
            const double u = 2 * pi * i / n, w = 2 * pi * j / m;
            const Vec3d c{2 * std::cos(u), 2 * std::sin(u), 0};
            const uint32_t h = (v * 2654435761u) >> 8;
            const double jitter = 0.05 * (double(h % 1024) / 1023.0 - 0.5);
            const double k = 1 + amp * std::sin(u * n / 8) * std::sin(w * m / 8) + jitter;
            s.v_pos[v] = to_f(c + (to_d(s.v_pos[v]) - c) * k);
        }
}

BumpRun simplify_bumps(uint32_t n, double amp, SimplifySettings cfg) {
    QuadStore s;
    make_bumpy_torus(s, n, amp);
    cfg.target_quads = {s.live_faces / 4};
    cfg.check_levels = true;
    BumpRun out;
    SimplifyResult r;
    REQUIRE(simplify(s, cfg, {}, r));
    REQUIRE(validate(s));
    REQUIRE(r.levels.size() == 1);
    out.rotations = r.levels[0].ops.edge_rotations + r.levels[0].ops.vertex_rotations;
    out.quads = live_quads(s);
    for (uint32_t v = 0; v < s.num_vertices(); ++v)
        if (!s.vertex_dead(v)) out.pos.push_back(s.v_pos[v]);
    return out;
}

bool same_run(const BumpRun& a, const BumpRun& b) {
    if (a.quads != b.quads || a.pos.size() != b.pos.size() || a.rotations != b.rotations) return false;
    for (size_t i = 0; i < a.pos.size(); ++i)
        if (a.pos[i].x != b.pos[i].x || a.pos[i].y != b.pos[i].y || a.pos[i].z != b.pos[i].z) return false;
    return true;
}

}  // namespace

TEST_CASE("rotation check by level: simplify() applies it only where the level's mean edge is fine", "[rotate]") {
    QuadStore torus;
    make_bumpy_torus(torus, 320, 0.3);
    // The level's mean edge (the rule's measure): the quarter level of the 51,200 quads (12,800), in the frame.
    const double edge = level_edge(frame_area(torus, compute_quadric_frame(torus)), torus.live_faces / 4);
    CHECK(edge > 0.01);  // coarse for the default rule
    SimplifySettings never, always, dflt, above, below;
    never.rotation_check_below_edge = 0;
    always.rotation_check_below_edge = std::numeric_limits<double>::infinity();
    above.rotation_check_below_edge = edge * 1.01;  // the level is below this: checked
    below.rotation_check_below_edge = edge * 0.99;  // not checked
    const BumpRun off = simplify_bumps(320, 0.3, never), on = simplify_bumps(320, 0.3, always);
    INFO("level edge " << edge << ", rotations without the check " << off.rotations << ", with it " << on.rotations);
    CHECK(on.rotations < off.rotations);  // the check refuses rotations on this torus
    CHECK_FALSE(same_run(on, off));
    CHECK(same_run(simplify_bumps(320, 0.3, dflt), off));
    CHECK(same_run(simplify_bumps(320, 0.3, above), on));
    CHECK(same_run(simplify_bumps(320, 0.3, below), off));
}

namespace {

// The rotations refused for moving the surface (Reject::deviation) at each level of a run, from its
// levels' cumulative counts: per level, not summed.
std::vector<uint64_t> deviation_refusals(const std::vector<LevelInfo>& levels) {
    std::vector<uint64_t> out;
    uint64_t before = 0;
    for (const LevelInfo& l : levels) {
        const uint64_t now = l.rejects.rotation[size_t(Reject::deviation)];
        out.push_back(now - before);
        before = now;
    }
    return out;
}

// The bumpy torus (320 x 160) simplified to 1/4 and 1/16 with the rule's threshold at `threshold`; with
// `blocks`, through block_simplify with blocks of 4,000 quads for the first level and in core for the
// second (its budget holds 4,000 quads). Checks every level; returns the deviation refusals per level.
std::vector<uint64_t> two_levels(double threshold, bool blocks, uint32_t* block_levels = nullptr) {
    QuadStore s;
    make_bumpy_torus(s, 320, 0.3);
    SimplifySettings cfg;
    cfg.target_ratio = 0.25;
    cfg.levels = 2;
    cfg.rotation_check_below_edge = threshold;
    std::vector<LevelInfo> levels;
    auto sink = [&](const QuadStore& q, const LevelInfo& info) {
        Status v = validate(q);
        INFO("level " << info.index << ": " << v.message());
        REQUIRE(v);
        levels.push_back(info);
    };
    if (blocks) {
        WorkingSetInput wi;
        wi.quads = 4000;
        wi.vertices = 4000;
        BlockSettings bs;
        bs.budget = in_core_working_set(wi).total();
        bs.block_quads = 4000;
        bs.check = true;
        BlockResult r;
        Status st = block_simplify(s, cfg, bs, sink, r);
        INFO(st.message());
        REQUIRE(st);
        if (block_levels) *block_levels = r.block_levels;
    } else {
        cfg.check_levels = true;
        SimplifyResult r;
        REQUIRE(simplify(s, cfg, sink, r));
    }
    REQUIRE(levels.size() == 2);
    return deviation_refusals(levels);
}

}  // namespace

// Each level decides for itself: with the threshold between the two levels' mean edges (the second's is
// twice the first's) the rotations are checked at the first level and not at the second, in core and
// through blocks, whose passes toward a level have their own smaller targets (block_simplify.h decides by
// the level's, from the input's area).
TEST_CASE("rotation check by level: two levels, each decided by its own mean edge, in core and in blocks", "[rotate][blocks]") {
    QuadStore torus;
    make_bumpy_torus(torus, 320, 0.3);
    const double e1 = level_edge(frame_area(torus, compute_quadric_frame(torus)), torus.live_faces / 4);
    const double e2 = level_edge(frame_area(torus, compute_quadric_frame(torus)), torus.live_faces / 16);
    REQUIRE(e2 == Approx(2 * e1));
    const double inf = std::numeric_limits<double>::infinity();
    for (bool blocks : {false, true}) {
        INFO((blocks ? "blocks" : "in core") << ", level edges " << e1 << " and " << e2);
        uint32_t block_levels = 0;
        const std::vector<uint64_t> always = two_levels(inf, blocks, &block_levels);
        if (blocks) CHECK(block_levels == 1);  // level 1 from blocks, level 2 in core
        INFO("refused always: " << always[0] << " and " << always[1]);
        CHECK(always[0] > 0);
        CHECK(always[1] > 0);
        const std::vector<uint64_t> between = two_levels(1.5 * e1, blocks);  // level 1 only
        INFO("refused between: " << between[0] << " and " << between[1]);
        CHECK(between[0] > 0);
        CHECK(between[1] == 0);
        const std::vector<uint64_t> first_off = two_levels(0.99 * e1, blocks);  // neither level
        CHECK(first_off[0] == 0);
        CHECK(first_off[1] == 0);
        const std::vector<uint64_t> second_on = two_levels(1.01 * e2, blocks);  // both
        CHECK(second_on[0] > 0);
        CHECK(second_on[1] > 0);
    }
}
