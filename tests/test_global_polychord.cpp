// SPDX-License-Identifier: MIT
// global_polychord_pass() (issue 6: the poly-chords the blocks cut): on fixtures whose chords are all
// eligible, the pass must collapse whole chords (so a regular grid stays a regular grid), stop at its
// target, keep validate(), the quad-only mesh, the Euler characteristic and the boundary loops, and be a
// pure function of the store (two runs give the same columns).
#include <cstring>
#include <filesystem>
#include <vector>

#include <tbb/global_control.h>

#include "build_store.h"
#include "fixtures.h"
#include "global_polychord.h"
#include "support.h"
#include "validate.h"

using namespace qlod;

namespace {

// Every live interior vertex has valence 4 and every live boundary vertex 3, except `corners` of valence 2.
void check_regular(const QuadStore& s, uint32_t corners) {
    uint32_t twos = 0;
    for (uint32_t v = 0; v < s.num_vertices(); ++v) {
        if (s.vertex_dead(v)) continue;
        const uint32_t n = s.valence(v);
        if (s.is_boundary_vertex(v) && n == 2) {
            ++twos;
            continue;
        }
        INFO("vertex " << v << " valence " << n);
        CHECK(n == (s.is_boundary_vertex(v) ? 3u : 4u));
    }
    CHECK(twos == corners);
}

void check_invariants(const QuadStore& s, const Topology& before) {
    const Status v = validate(s);
    INFO(v.message());
    REQUIRE(v);
    const Topology t = topology(s);
    CHECK(t.euler() == before.euler());
    CHECK(t.boundary_loops == before.boundary_loops);
    CHECK(t.components == before.components);
}

// The pass on s with the default SimplifySettings, on one thread or all, then the invariants.
void run_pass(QuadStore& s, const GlobalPolychordSettings& gs, bool one_thread, GlobalPolychordResult& r) {
    const Topology before = topology(s);
    SimplifySettings cfg;
    if (one_thread) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        REQUIRE(global_polychord_pass(s, cfg, gs, r));
    } else {
        REQUIRE(global_polychord_pass(s, cfg, gs, r));
    }
    check_invariants(s, before);
}

}  // namespace

TEST_CASE("global_polychord_pass: a flat grid loses whole chords down to the target", "[blocks][global_polychord]") {
    QuadStore s;
    make_grid(s, 8, 8);  // 64 quads, 16 chords of 8 quads; flat, so every E_q is 0
    const Topology before = topology(s);
    SimplifySettings cfg;
    GlobalPolychordSettings gs;
    gs.target = 32;
    gs.level_target = 16;
    GlobalPolychordResult r;
    REQUIRE(global_polychord_pass(s, cfg, gs, r));
    check_invariants(s, before);
    // Interior chords keep every valence (E = 0) and come first, in storage order: the columns of quads
    // 1, 3 and 5 (a collapse touches the two columns beside it and every row, which crosses it: columns
    // 2, 4, 6 and the six interior rows conflict), then the border chords (E_v > 0: a later bucket):
    // column 0 and row 0 conflict, column 7 is free and spends the rest of the room before row 7. Four
    // chords of 8 quads in one round, 11 conflicts; a regular 4 x 8 grid is left, without doublets.
    INFO("rounds " << r.rounds << " conflicts " << r.conflicts << " candidates " << r.candidates);
    CHECK(r.candidates == 16);
    CHECK(r.ops.polychord == 4);
    CHECK(r.ops.polychord_quads == 32);
    CHECK(r.ops.doublet == 0);
    CHECK(s.live_faces == 32);
    check_regular(s, 4);
    CHECK(r.rounds == 1);
    CHECK(r.conflicts == 11);
}

TEST_CASE("global_polychord_pass: a torus keeps Euler 0, and the pass is deterministic", "[blocks][global_polychord]") {
    QuadStore a, b;
    make_torus(a, 32, 16);  // 512 quads
    make_torus(b, 32, 16);
    const Topology before = topology(a);
    SimplifySettings cfg;
    GlobalPolychordSettings gs;
    gs.target = 128;
    GlobalPolychordResult ra, rb;
    REQUIRE(global_polychord_pass(a, cfg, gs, ra));
    REQUIRE(global_polychord_pass(b, cfg, gs, rb));
    check_invariants(a, before);
    CHECK(ra.ops.polychord > 0);
    CHECK(a.live_faces < 512);
    CHECK(a.live_faces >= 128);
    // Every chord of the regular torus is a ring of 32 or 16 quads and keeps valence 4 everywhere.
    CHECK(a.live_faces == 512 - ra.ops.polychord_quads);
    check_regular(a, 0);
    CHECK(ra.ops.polychord == rb.ops.polychord);
    REQUIRE(a.he_vert.size() == b.he_vert.size());
    CHECK(std::memcmp(a.he_vert.data(), b.he_vert.data(), a.he_vert.size() * sizeof(uint32_t)) == 0);
    CHECK(std::memcmp(a.v_pos.data(), b.v_pos.data(), a.v_pos.size() * sizeof(Vec3f)) == 0);
}

TEST_CASE("global_polychord_pass: a chord whose doublet removal takes a ridge away is refused", "[blocks][global_polychord]") {
    // make_doublet_chord: the chord across the ridge A-B merges it into a doublet, and the cascade leaves
    // one flat quad. Flat, it goes first; at height 2 its loss (2, the trial's measure: 0.8 of it is 0.39
    // of the diagonal, the gate 0.3 of the level's edge sqrt(8.94 / 17) = 0.22) refuses it, unless
    // GlobalPolychordSettings::doublet_loss is off.
    for (const float h : {0.0f, 2.0f}) {
        for (const bool gate : {true, false}) {
            INFO("h " << h << " doublet_loss " << gate);
            QuadStore s;
            make_doublet_chord(s, h);
            GlobalPolychordSettings gs;
            gs.target = 1;
            gs.doublet_loss = gate;
            SimplifySettings cfg;  // error_gate 0.3, doublet_loss 0.8
            GlobalPolychordResult r;
            const Topology before = topology(s);
            REQUIRE(global_polychord_pass(s, cfg, gs, r));
            check_invariants(s, before);
            // The doublet chord went when A and B both died (the merged vertex was the doublet).
            const bool ridge_gone = s.vertex_dead(0) && s.vertex_dead(1);
            if (h == 0 || !gate) {
                CHECK(ridge_gone);
                CHECK(s.live_faces == 1);
                CHECK(r.ops.doublet == 1);
                CHECK(r.doublet_loss_refused == 0);
            } else {
                // Refused; the other chord (across 0-3 and 1-2, no doublet) is then what the pass takes.
                CHECK_FALSE(ridge_gone);
                CHECK(r.doublet_loss_refused == 1);
                CHECK(r.ops.doublet == 0);
            }
        }
    }
}

TEST_CASE("global_polychord_pass: nothing below the target, nothing locked", "[blocks][global_polychord]") {
    QuadStore s;
    make_grid(s, 8, 8);
    SimplifySettings cfg;
    GlobalPolychordSettings gs;
    GlobalPolychordResult r;
    SECTION("target at the live quads") {
        gs.target = 64;
        REQUIRE(global_polychord_pass(s, cfg, gs, r));
        CHECK(r.ops.polychord == 0);
        CHECK(s.live_faces == 64);
    }
    SECTION("a chord longer than the room left is not taken") {
        gs.target = 57;  // room for 7 quads: every chord has 8
        REQUIRE(global_polychord_pass(s, cfg, gs, r));
        CHECK(r.ops.polychord == 0);
        CHECK(s.live_faces == 64);
    }
    SECTION("every vertex locked") {
        for (uint32_t v = 0; v < s.num_vertices(); ++v) s.v_flags[v] |= kVLocked;
        gs.target = 32;
        REQUIRE(global_polychord_pass(s, cfg, gs, r));
        CHECK(r.ops.polychord == 0);
        CHECK(r.refused > 0);
        CHECK(s.live_faces == 64);
    }
}

// The scan's ranges (GlobalPolychordSettings::scan_range_faces) run in parallel with marks of their own;
// a chord belongs to the range of its first quad. Ranges of 37 faces cut every chord of these fixtures
// (rings of 64 and 32 quads; the chord that crosses itself), and any range size and thread count must
// give the one-range pass's candidates, collapses and columns exactly; so must the read-ahead
// (prefetch_bytes: its windows, a few faces to more than the store). The one-range pass keeps quad geometry
// across nearly all of its evaluations, ranges of one face across almost none.
TEST_CASE("global_polychord_pass: scan ranges and threads do not change the result", "[blocks][global_polychord]") {
    auto run = [](void (*make)(QuadStore&), uint32_t range, bool one_thread, QuadStore& s, GlobalPolychordResult& r,
                  uint64_t prefetch = 0) {
        make(s);
        GlobalPolychordSettings gs;
        gs.target = s.live_faces / 4;
        gs.scan_range_faces = range;
        gs.prefetch_bytes = prefetch;
        run_pass(s, gs, one_thread, r);
    };
    void (*torus)(QuadStore&) = [](QuadStore& s) { make_torus(s, 64, 32); };
    void (*crossing)(QuadStore&) = [](QuadStore& s) { make_self_intersecting_torus(s); };
    void (*cylinder)(QuadStore&) = [](QuadStore& s) { make_cylinder(s, 40, 24); };
    for (auto make : {torus, crossing, cylinder}) {
        QuadStore one;
        GlobalPolychordResult r1;
        run(make, 1u << 30, true, one, r1);
        CHECK(r1.ops.polychord > 0);
        for (uint32_t range : {37u, 5u, 1u}) {
            for (int variant = 0; variant < 4; ++variant) {
                const bool single = variant == 0;
                const uint64_t prefetch = variant < 2 ? 0 : variant == 2 ? 4096 : uint64_t(1) << 40;
                QuadStore s;
                GlobalPolychordResult r;
                run(make, range, single, s, r, prefetch);
                INFO("range " << range << (single ? ", one thread" : ", all threads") << ", prefetch " << prefetch);
                CHECK(r.candidates == r1.candidates);
                CHECK(r.ops.polychord == r1.ops.polychord);
                CHECK(r.ops.polychord_quads == r1.ops.polychord_quads);
                CHECK(r.conflicts == r1.conflicts);
                REQUIRE(s.he_vert.size() == one.he_vert.size());
                REQUIRE(s.v_pos.size() == one.v_pos.size());
                CHECK(std::memcmp(s.he_vert.data(), one.he_vert.data(), s.he_vert.size() * sizeof(uint32_t)) == 0);
                CHECK(std::memcmp(s.he_twin.data(), one.he_twin.data(), s.he_twin.size() * sizeof(uint32_t)) == 0);
                CHECK(std::memcmp(s.v_pos.data(), one.v_pos.data(), s.v_pos.size() * sizeof(Vec3f)) == 0);
            }
        }
    }
}

// Stripes (GlobalPolychordSettings::sweep_bytes): when the store's pages are more than the sweeps may keep,
// a round's collapses go in chunks of whole buckets, each chunk stripe by stripe. A bumpy torus (E_q spread
// over the error steps: many buckets) with stripes of about 75 faces: the invariants hold, the chunks are
// more than the rounds, the result is still a pure function of the store and the settings (any thread count
// and scan range give the same columns), and it reaches the target as the unstriped pass does. Room for the
// whole store is one stripe: the unstriped pass exactly.
TEST_CASE("global_polychord_pass: the collapses in stripes", "[blocks][global_polychord]") {
    auto run = [](uint64_t sweep, uint32_t range, bool one_thread, QuadStore& s, GlobalPolychordResult& r) {
        make_jittered_torus(s);
        GlobalPolychordSettings gs;
        gs.target = s.live_faces / 4;
        gs.sweep_bytes = sweep;
        gs.min_stripe_faces = 1;
        gs.scan_range_faces = range;
        run_pass(s, gs, one_thread, r);
    };
    auto same = [](const QuadStore& a, const QuadStore& b) {
        REQUIRE(a.he_vert.size() == b.he_vert.size());
        REQUIRE(a.v_pos.size() == b.v_pos.size());
        CHECK(std::memcmp(a.he_vert.data(), b.he_vert.data(), a.he_vert.size() * sizeof(uint32_t)) == 0);
        CHECK(std::memcmp(a.he_twin.data(), b.he_twin.data(), a.he_twin.size() * sizeof(uint32_t)) == 0);
        CHECK(std::memcmp(a.v_pos.data(), b.v_pos.data(), a.v_pos.size() * sizeof(Vec3f)) == 0);
    };
    QuadStore plain, whole, striped;
    GlobalPolychordResult rp, rw, rs;
    run(0, 1u << 15, false, plain, rp);
    run(uint64_t(1) << 40, 1u << 15, false, whole, rw);
    run(4096, 1u << 15, true, striped, rs);
    INFO("unstriped: " << rp.ops.polychord << " chords, " << rp.buckets << " buckets, " << rp.chunks << " sweeps, "
         << rp.rounds << " rounds, " << plain.live_faces << " quads; striped: " << rs.ops.polychord << " chords, "
         << rs.chunks << " sweeps, " << rs.rounds << " rounds, " << striped.live_faces << " quads");
    CHECK(rp.buckets > 2 * rp.rounds);  // the fixture spreads E over the steps
    CHECK(rw.chunks == rp.chunks);
    same(plain, whole);
    CHECK(rs.chunks > rs.rounds);
    CHECK(rs.chunks < rp.chunks);
    CHECK(striped.live_faces == plain.live_faces);
    for (uint32_t range : {37u, 1u << 15}) {
        QuadStore s;
        GlobalPolychordResult r;
        run(4096, range, false, s, r);
        INFO("range " << range);
        CHECK(r.ops.polychord == rs.ops.polychord);
        CHECK(r.conflicts == rs.conflicts);
        same(s, striped);
    }
}

// The collapses write the mapped columns back every GlobalPolychordSettings::sync_units of work (scaled
// from sweep_bytes by default): on a store in files the write-backs happen (one unit apart: one per
// candidate at least) and change nothing; in memory there is nothing to write back.
TEST_CASE("global_polychord_pass: the write-backs of a store in files change nothing", "[blocks][global_polychord][mmap]") {
    test::TempDir dir("global-sync");
    QuadStore mem;
    make_jittered_torus(mem);
    PolygonSoup soup;
    store_to_soup(mem, soup);
    auto run = [&](bool files, uint64_t units, QuadStore& s, GlobalPolychordResult& r) {
        BuildSettings bs;
        if (files) {
            bs.backing.dir = dir.file(units == 1 ? "every" : "default");
            std::filesystem::create_directories(bs.backing.dir);
        }
        BuildReport br;
        REQUIRE(build_store(soup, s, br, bs));
        REQUIRE(s.he_vert.file_backed() == files);
        GlobalPolychordSettings gs;
        gs.target = s.live_faces / 4;
        gs.sync_units = units;
        run_pass(s, gs, true, r);
    };
    QuadStore plain, every, lazy;
    GlobalPolychordResult rp, re, rl;
    run(false, 1, plain, rp);
    run(true, 1, every, re);
    run(true, 0, lazy, rl);
    REQUIRE(rp.ops.polychord > 10);
    CHECK(rp.syncs == 0);
    CHECK(re.syncs >= re.ops.polychord);  // before every candidate after a round's first
    CHECK(rl.syncs <= rl.rounds);         // after the rounds that collapsed only: 65,536 units are more than 3200 quads
    CHECK(rl.syncs > 0);
    for (const QuadStore* s : {&every, &lazy}) {
        REQUIRE(s->he_vert.size() == plain.he_vert.size());
        CHECK(std::memcmp(s->he_vert.data(), plain.he_vert.data(), plain.he_vert.size() * sizeof(uint32_t)) == 0);
        CHECK(std::memcmp(s->he_twin.data(), plain.he_twin.data(), plain.he_twin.size() * sizeof(uint32_t)) == 0);
        CHECK(std::memcmp(s->v_pos.data(), plain.v_pos.data(), plain.v_pos.size() * sizeof(Vec3f)) == 0);
    }
}
