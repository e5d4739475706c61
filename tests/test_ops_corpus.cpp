// SPDX-License-Identifier: MIT
// Corpus run of the QMS operators: on the small shared models (non-quad ones split first), apply random
// legal operations (seeded, deterministic) down to a fifth of the quads, with the doublet cascade after
// each, and check after EVERY operation: validate_local around what changed, the Euler characteristic,
// the boundary loops and the components (full counts), the predicted valences, no doublet left; a full
// validate() every 32 operations and at the end.
#include <cstdio>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "build_store.h"
#include "catmull_clark.h"
#include "doublet_collapse.h"
#include "fixtures.h"
#include "mesh_io.h"
#include "polychord_collapse.h"
#include "quad_collapse.h"
#include "support.h"
#include "validate.h"

using namespace qlod;

namespace {

// splitmix64: the same sequence on every platform.
struct Rng {
    uint64_t x;
    uint64_t next() {
        uint64_t z = (x += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    uint32_t below(uint32_t n) { return uint32_t(next() % n); }
};

bool load(const std::string& rel, QuadStore& s) {
    const std::string path = test::model(rel);
    if (path.empty()) return false;
    PolygonSoup soup;
    REQUIRE(read_mesh(path, soup));
    bool quads = true;
    for (size_t f = 0; f < soup.num_faces(); ++f) quads &= soup.face_size(f) == 4;
    if (!quads) {
        PolygonSoup split;
        REQUIRE(catmull_clark_split(soup, split));
        soup = std::move(split);
    }
    BuildReport report;
    REQUIRE(build_store(soup, s, report));
    REQUIRE(validate(s));
    return true;
}

struct Counts {
    uint32_t polychord = 0, quad = 0, doublet = 0;
    uint32_t rejected[size_t(Reject::count)] = {};
};

void run(QuadStore& s, uint64_t seed, Counts& n) {
    const Topology start = topology(s);
    OpScratch sc;
    Touched t;
    // Doublets of the input first (suzanne has one), as the driver does before its loop.
    std::vector<uint32_t> all(s.num_vertices());
    for (uint32_t v = 0; v < s.num_vertices(); ++v) all[v] = v;
    n.doublet += collapse_doublets(s, all.data(), uint32_t(all.size()), t, sc, n.rejected);
    REQUIRE(validate(s));
    const uint32_t target = s.live_faces / 5;
    Rng rng{seed};
    PolyChord chord;
    std::vector<Vec3f> pos;
    std::vector<uint32_t> live;
    uint32_t applied = 0;
    for (uint32_t attempt = 0; attempt < 40 * start.faces && s.live_faces > target; ++attempt) {
        // A random live quad (the list is refreshed when it has gone stale).
        if (live.empty() || attempt % 64 == 0) {
            live.clear();
            for (uint32_t f = 0; f < s.num_faces(); ++f)
                if (!s.face_dead(f)) live.push_back(f);
        }
        const uint32_t f = live[rng.below(uint32_t(live.size()))];
        if (s.face_dead(f)) continue;
        const uint32_t k = rng.below(4);
        t.clear();
        if (rng.below(3) == 0) {
            if (!trace_polychord(s, 4 * f + k, chord, sc, 400)) {
                ++n.rejected[size_t(Reject::too_long)];
                continue;
            }
            pos.clear();
            for (uint32_t g = 0; g < chord.num_groups(); ++g) {
                Vec3d c{0, 0, 0};
                for (uint32_t i = 0; i < chord.group_size(g); ++i) c += to_d(s.v_pos[chord.group(g)[i]]);
                pos.push_back(to_f(c * (1.0 / chord.group_size(g))));
            }
            const Reject r = check_polychord_collapse(s, chord, sc, pos.data());
            if (r != Reject::none) {
                ++n.rejected[size_t(r)];
                continue;
            }
            apply_polychord_collapse(s, chord, pos.data(), t, sc);
            for (uint32_t g = 0; g < chord.num_groups(); ++g) {
                const uint32_t v = chord.group(g)[0];
                REQUIRE(s.valence(v) == chord.group_valence_after[g]);
                REQUIRE(s.is_boundary_vertex(v) == bool(chord.group_boundary[g]));
            }
            ++n.polychord;
        } else {
            const uint32_t diag = k & 1;
            const QuadCorners q = quad_collapse_corners(s, f, diag);
            const Vec3f target_pos = to_f((to_d(s.v_pos[q.a]) + to_d(s.v_pos[q.c])) * 0.5);
            const uint32_t nu = s.valence(q.a) + s.valence(q.c) - 2, nb = s.valence(q.b), nd = s.valence(q.d);
            const Reject r = check_quad_collapse(s, f, diag, target_pos, sc);
            if (r != Reject::none) {
                ++n.rejected[size_t(r)];
                continue;
            }
            apply_quad_collapse(s, f, diag, target_pos, t, sc);
            REQUIRE(s.valence(q.a) == nu);
            REQUIRE(s.valence(q.b) == nb - 1);
            REQUIRE(s.valence(q.d) == nd - 1);
            ++n.quad;
        }
        n.doublet += collapse_doublets(s, t.vertices.data(), uint32_t(t.vertices.size()), t, sc, n.rejected);
        ++applied;

        INFO("seed " << seed << ", operation " << applied);
        const Status local = validate_local(s, t.vertices.data(), uint32_t(t.vertices.size()));
        INFO(local.message());
        REQUIRE(local);
        const Topology now = topology(s);
        REQUIRE(now.euler() == start.euler());
        REQUIRE(now.boundary_loops == start.boundary_loops);
        REQUIRE(now.components == start.components);
        for (uint32_t v : t.vertices) REQUIRE((!is_doublet(s, v) || check_doublet_collapse(s, v) != Reject::none));
        if (applied % 32 == 0) {
            const Status full = validate(s);
            INFO(full.message());
            REQUIRE(full);
        }
    }
    const Status full = validate(s);
    INFO(full.message());
    REQUIRE(full);
}

}  // namespace

TEST_CASE("ops corpus: random legal operations keep every invariant", "[ops_corpus]") {
    const char* models[] = {"quad/spot_quadrangulated.obj", "quad/horse_quad.obj", "quad/fandisk_quads.off",
                            "quad/bigguyhalf.off", "quad_dominant/suzanne.obj"};
    for (const char* rel : models) {
        for (uint64_t seed : {1u, 2u}) {
            QuadStore s;
            if (!load(rel, s)) continue;
            const uint32_t faces = s.live_faces;
            Counts n;
            run(s, seed, n);
            std::string rejected;
            for (size_t r = 1; r < size_t(Reject::count); ++r)
                if (n.rejected[r]) rejected += std::string(" ") + reject_name(Reject(r)) + "=" + std::to_string(n.rejected[r]);
            INFO(rel << " seed " << seed << ": " << faces << " -> " << s.live_faces << " quads; poly-chord "
                     << n.polychord << ", quad " << n.quad << ", doublet " << n.doublet << "; rejected" << rejected);
            CHECK(n.polychord > 0);
            CHECK(n.quad > 0);
            CHECK(s.live_faces <= faces / 5 + 8);
            std::printf("%s seed %u: %u -> %u quads; poly-chord %u, quad %u, doublet %u; rejected%s\n", rel,
                        unsigned(seed), faces, s.live_faces, n.polychord, n.quad, n.doublet, rejected.c_str());
        }
    }
}
