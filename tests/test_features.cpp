// SPDX-License-Identifier: MIT
// Feature curves (feature_curves.h) and open boundaries through simplification (issue 5):
//  - annotation on fixtures drawn in code, with exact counts; the --features file format;
//  - at every level of a QMS pass on shared models: validate(), the same feature corners (the very same
//    vertices, never moved), the same curves between the same corners, the same number of closed feature
//    loops, no stray feature vertex; open boundaries: the same loops, and every input boundary vertex that
//    is still alive is still on the boundary.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

#include "build_store.h"
#include "catmull_clark.h"
#include "doublet_collapse.h"
#include "feature_curves.h"
#include "fixtures.h"
#include "lod.h"
#include "mesh_io.h"
#include "quad_collapse.h"
#include "simplify.h"
#include "support.h"
#include "validate.h"

using namespace qlod;

TEST_CASE("features: dihedral angle on a cube", "[features]") {
    QuadStore s;
    make_cube(s);
    FeatureSettings fs;
    fs.angle_deg = 30;
    FeatureReport r;
    annotate_features(s, fs, &r);
    CHECK(r.angle_edges == 12);
    CHECK(r.edges == 12);
    CHECK(r.vertices == 8);
    CHECK(r.corners == 8);  // feature valence 3
    for (uint32_t v = 0; v < 8; ++v) CHECK((s.v_flags[v] & (kVFeature | kVCorner)) == (kVFeature | kVCorner));
    for (uint32_t h = 0; h < s.num_halfedges(); ++h) CHECK((s.he_flags[h] & kHFeature) != 0);
    fs.angle_deg = 95;  // the cube's dihedral is 90 degrees
    annotate_features(s, fs, &r);
    CHECK(r.angle_edges == 0);
    CHECK(r.edges == 12);  // flags already set stay (they count as given)
    CHECK(r.input_edges == 12);
}

TEST_CASE("features: a flat grid has none, a UV seam and a material boundary are features", "[features]") {
    QuadStore s;
    make_grid(s, 3, 1);  // quads 0, 1, 2 in a row; vertices 0..3 bottom, 4..7 top
    FeatureSettings fs;
    fs.angle_deg = 10;
    FeatureReport r;
    annotate_features(s, fs, &r);
    CHECK(r.edges == 0);
    // UVs: one index per vertex, but quad 2 gets its own copies at vertices 2 and 6: the edge 2-6 is a seam.
    s.uv.resize(10);
    s.he_uv.resize(s.num_halfedges());
    for (uint32_t h = 0; h < s.num_halfedges(); ++h) s.he_uv[h] = s.he_vert[h];
    for (uint32_t v = 0; v < 8; ++v) s.uv[v] = {float(v % 4), float(v / 4)};
    s.uv[8] = {5, 0};
    s.uv[9] = {5, 1};
    s.he_uv[4 * 2 + 0] = 8;  // quad 2 = (2, 3, 7, 6)
    s.he_uv[4 * 2 + 3] = 9;
    s.f_material.assign(3, 0);
    s.f_material[0] = 1;  // edge 1-5 is a material boundary
    annotate_features(s, fs, &r);
    CHECK(r.seam_edges == 1);
    CHECK(r.material_edges == 1);
    CHECK(r.edges == 2);
    CHECK(r.vertices == 4);
    CHECK(r.corners == 4);  // both curves end on the boundary
    CHECK((s.he_flags[4 * 1 + 1] & (kHFeature | kHSeam)) == (kHFeature | kHSeam));        // 2 -> 6 in quad 1
    CHECK((s.he_flags[4 * 0 + 1] & (kHFeature | kHMaterial)) == (kHFeature | kHMaterial));  // 1 -> 5 in quad 0
    fs.uv_seams = fs.material_boundaries = false;
    s.he_flags.assign(s.num_halfedges(), 0);
    annotate_features(s, fs, &r);
    CHECK(r.edges == 0);
}

// A UV seam must keep different UVs on its two sides (else two charts are one): seam_closed (ops.h) tells,
// and a trial application that closes one is refused and put back.
TEST_CASE("features: a UV seam whose two sides get the same UVs is refused", "[features][uv]") {
    QuadStore s;
    make_grid(s, 3, 1);  // quads 0, 1, 2; quad 2 = (2, 3, 7, 6) is a chart of its own: the edge 2-6 a seam
    s.uv.resize(12);
    s.he_uv.resize(s.num_halfedges());
    for (uint32_t h = 0; h < s.num_halfedges(); ++h) s.he_uv[h] = s.he_vert[h];
    for (uint32_t v = 0; v < 8; ++v) s.uv[v] = {float(v % 4), float(v / 4)};
    for (uint32_t k = 0; k < 4; ++k) {  // its corners: their own UVs, shifted by 10
        s.he_uv[4 * 2 + k] = 8 + k;
        s.uv[8 + k] = s.uv[s.he_vert[4 * 2 + k]] + Vec2f{10, 0};
    }
    FeatureReport r;
    annotate_features(s, FeatureSettings{}, &r);
    REQUIRE(r.seam_edges == 1);
    for (uint32_t f = 0; f < 3; ++f) CHECK_FALSE(seam_closed(s, f));
    s.uv[8] = s.uv[2];  // one end alike (quad 2's corner at vertex 2): still a seam
    CHECK_FALSE(seam_closed(s, 1));
    CHECK_FALSE(seam_closed(s, 2));

    OpScratch sc;
    trial_begin(s, sc);
    trial_save_face(s, 2, sc);
    s.he_uv[4 * 2 + 3] = 6;  // both ends alike (the same index at 6, the same value at 2): closed, no UV flip
    CHECK(seam_closed(s, 1));
    CHECK(seam_closed(s, 2));
    CHECK_FALSE(seam_closed(s, 0));
    CHECK(trial_end(s, sc) == Reject::feature);
    CHECK(s.he_uv[4 * 2 + 3] == 11);  // put back
    CHECK_FALSE(seam_closed(s, 2));
    // Without the seam flag (a feature edge of equal UVs on both sides is not a seam) nothing is closed.
    s.he_uv[4 * 2 + 3] = 6;
    s.he_flags[4 * 1 + 1] &= uint8_t(~kHSeam);
    s.he_flags[4 * 2 + 3] &= uint8_t(~kHSeam);
    CHECK_FALSE(seam_closed(s, 1));
    CHECK_FALSE(seam_closed(s, 2));
}

TEST_CASE("features: feature file, 1-based, 0-based, explicit base, errors", "[features]") {
    test::TempDir dir("features");
    auto write = [&](const std::string& text) {
        const std::string p = dir.file("f.txt");
        std::ofstream(p) << text;
        return p;
    };
    std::vector<uint32_t> pairs;
    REQUIRE(read_feature_file(write("# the rim\n1 2\n2 3\t# and on\n\n3 4\n"), 4, pairs));
    CHECK(pairs == std::vector<uint32_t>{0, 1, 1, 2, 2, 3});
    pairs.clear();
    REQUIRE(read_feature_file(write("0 1\n1 3\n"), 4, pairs));
    CHECK(pairs == std::vector<uint32_t>{0, 1, 1, 3});
    pairs.clear();
    REQUIRE(read_feature_file(write("base 0\n2 3\n"), 4, pairs));
    CHECK(pairs == std::vector<uint32_t>{2, 3});
    pairs.clear();
    REQUIRE(read_feature_file(write("base 1\n2 3\n"), 4, pairs));
    CHECK(pairs == std::vector<uint32_t>{1, 2});
    pairs.clear();
    const std::string bad = write("1 2\n2 x\n");
    const Status e1 = read_feature_file(bad, 4, pairs);
    CHECK_FALSE(e1);
    CHECK(e1.message() == bad + ":2: expected two vertex indices");
    const std::string far = write("1 2\n\n4 5\n");
    const Status e2 = read_feature_file(far, 4, pairs);
    CHECK_FALSE(e2);
    CHECK(e2.message() == far + ":3: vertex index 5 is out of range (4 vertices, 1-based)");
    CHECK_FALSE(read_feature_file(write("base 2\n"), 4, pairs));
    CHECK_FALSE(read_feature_file(write("1 2 3\n"), 4, pairs));
    CHECK_FALSE(read_feature_file(dir.file("missing.txt"), 4, pairs));
}

TEST_CASE("features: a merged vertex takes its feature vertex's place", "[features]") {
    QuadStore s;
    make_grid(s, 2, 2);
    const uint32_t g[3] = {0, 4, 8};
    CHECK(feature_constrained_position(s, g, 3, {0.5f, 0.5f, 0}).x == 0.5f);
    s.v_flags[4] |= kVFeature;
    const Vec3f p = feature_constrained_position(s, g, 3, {0.5f, 0.2f, 0});
    CHECK(p.x == 1.0f);
    CHECK(p.y == 1.0f);
    s.v_flags[8] |= kVFeature;  // two feature vertices: the nearest point of the segment 4-8
    const Vec3f q = feature_constrained_position(s, g, 3, {2.0f, 1.0f, 0});
    CHECK(q.x == Approx(1.5));
    CHECK(q.y == Approx(1.5));
}

namespace {

// The feature graph of a store, up to homeomorphism: its corners (vertex ids), its curves as pairs of
// end corners (sorted), its closed loops without corners, and feature vertices that are neither corners
// nor of feature valence 2 (must be none).
// simplify() renumbers vertices (reorder_vertices) before its first level, so corners are known by
// their positions, which never change.
using Pos = std::array<float, 3>;
struct FeatureGraph {
    std::vector<Pos> corners;                           // sorted
    std::vector<std::pair<Pos, Pos>> curves;            // end corners, sorted
    uint32_t loops = 0;
    uint32_t stray = 0;
    uint32_t edges = 0;
};

FeatureGraph feature_graph(const QuadStore& s) {
    FeatureGraph g;
    const uint32_t nv = s.num_vertices();
    std::vector<std::vector<uint32_t>> nb(nv);
    if (!s.he_flags.empty())
        for (uint32_t h = 0; h < s.num_halfedges(); ++h) {
            if (s.he_vert[h] == kInvalid || !(s.he_flags[h] & kHFeature)) continue;
            const uint32_t t = s.he_twin[h];
            if (t != kInvalid && t < h) continue;
            nb[s.he_vert[h]].push_back(s.head(h));
            nb[s.head(h)].push_back(s.he_vert[h]);
            ++g.edges;
        }
    std::vector<uint8_t> corner(nv, 0), seen(nv, 0);
    std::vector<uint32_t> corner_ids;
    auto pos = [&](uint32_t v) { return Pos{s.v_pos[v].x, s.v_pos[v].y, s.v_pos[v].z}; };
    for (uint32_t v = 0; v < nv; ++v) {
        if (s.vertex_dead(v) || nb[v].empty()) continue;
        if (s.v_flags[v] & kVCorner) {
            corner[v] = 1;
            corner_ids.push_back(v);
            g.corners.push_back(pos(v));
        } else if (nb[v].size() != 2 || !(s.v_flags[v] & kVFeature)) {
            ++g.stray;
        }
    }
    std::sort(g.corners.begin(), g.corners.end());
    // Curves: from each corner along each of its feature edges to the next corner.
    for (uint32_t c : corner_ids)
        for (uint32_t first : nb[c]) {
            uint32_t prev = c, v = first, steps = 0;
            while (!corner[v] && nb[v].size() == 2 && steps++ < nv) {
                seen[v] = 1;
                const uint32_t next = nb[v][0] == prev ? nb[v][1] : nb[v][0];
                prev = v;
                v = next;
            }
            if (pos(c) <= pos(v)) g.curves.push_back({pos(c), pos(v)});  // once per curve (loops at one corner: twice)
        }
    std::sort(g.curves.begin(), g.curves.end());
    // Closed loops: feature vertices not reached from a corner.
    for (uint32_t v = 0; v < nv; ++v) {
        if (s.vertex_dead(v) || nb[v].empty() || corner[v] || seen[v]) continue;
        ++g.loops;
        uint32_t prev = kInvalid, u = v;
        while (!seen[u] && nb[u].size() == 2) {
            seen[u] = 1;
            const uint32_t next = nb[u][0] == prev ? nb[u][1] : nb[u][0];
            prev = u;
            u = next;
        }
    }
    return g;
}

double bbox_diagonal(const QuadStore& s) {
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (uint32_t v = 0; v < s.num_vertices(); ++v) {
        if (s.vertex_dead(v)) continue;
        const double p[3] = {s.v_pos[v].x, s.v_pos[v].y, s.v_pos[v].z};
        for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], p[i]), hi[i] = std::max(hi[i], p[i]);
    }
    double d2 = 0;
    for (int i = 0; i < 3; ++i) d2 += (hi[i] - lo[i]) * (hi[i] - lo[i]);
    return std::sqrt(d2);
}

double point_segment_distance(Vec3f p, Vec3f a, Vec3f b) {
    const double ab[3] = {double(b.x) - a.x, double(b.y) - a.y, double(b.z) - a.z};
    const double ap[3] = {double(p.x) - a.x, double(p.y) - a.y, double(p.z) - a.z};
    const double len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    double t = len2 > 0 ? (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / len2 : 0;
    t = std::clamp(t, 0.0, 1.0);
    double d2 = 0;
    for (int i = 0; i < 3; ++i) d2 += (ap[i] - t * ab[i]) * (ap[i] - t * ab[i]);
    return std::sqrt(d2);
}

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
    return true;
}

// Vertices renumbered in order of first use by the quads (what simplify() does first), so that the ids
// taken before the pass are the ids the levels have.
void first_use_order(QuadStore& s) {
    const uint32_t nv = s.num_vertices(), nh = s.num_halfedges();
    std::vector<uint32_t> map(nv, kInvalid);
    uint32_t next = 0;
    for (uint32_t h = 0; h < nh; ++h)
        if (s.he_vert[h] != kInvalid && map[s.he_vert[h]] == kInvalid) map[s.he_vert[h]] = next++;
    for (uint32_t v = 0; v < nv; ++v)
        if (map[v] == kInvalid) map[v] = next++;
    auto permute = [&](auto& col) {
        std::vector<std::decay_t<decltype(col[0])>> tmp(col.begin(), col.end());
        for (uint32_t v = 0; v < nv; ++v) col[map[v]] = tmp[v];
    };
    permute(s.v_pos);
    permute(s.v_out);
    permute(s.v_flags);
    for (uint32_t h = 0; h < nh; ++h)
        if (s.he_vert[h] != kInvalid) s.he_vert[h] = map[s.he_vert[h]];
}

// The fewest quads any level can have while its feature graph stays homeomorphic to the input's (every
// corner kept, every curve at least one edge, the patches between the curves keeping their topology).
// Patch P: quads joined across non-feature edges, seen cut open along its border (a curve running
// inside P, a slit, borders it on both sides; a corner is visited once per wedge of P at it). With F
// quads, V_I and E_I the vertices and edges inside P, n the half-edges on its border (as many border
// vertex visits), 4F = 2 E_I + n and chi = V_I - E_I + F (invariant under the homeomorphism) give
// F = n/2 + V_I - chi >= n/2 - chi. Every stretch of border between two corner visits is at least one
// edge and a border cycle without a corner (a closed loop, once per side) at least two, n is even, and
// F >= 1. The sum over the patches is the floor. (Open boundaries are not counted: closed models only.)
int64_t feature_floor(const QuadStore& s) {
    const uint32_t nf = s.num_faces(), nh = s.num_halfedges();
    auto feature = [&](uint32_t h) { return !s.he_flags.empty() && !s.face_dead(h / 4) && (s.he_flags[h] & kHFeature); };
    auto corner = [&](uint32_t v) { return (s.v_flags[v] & kVCorner) != 0; };
    std::vector<uint32_t> patch(nf, kInvalid);
    uint32_t np = 0;
    for (uint32_t f = 0; f < nf; ++f) {
        if (s.face_dead(f) || patch[f] != kInvalid) continue;
        std::vector<uint32_t> stack{f};
        patch[f] = np;
        while (!stack.empty()) {
            const uint32_t g = stack.back();
            stack.pop_back();
            for (uint32_t k = 0; k < 4; ++k) {
                const uint32_t h = 4 * g + k, t = s.he_twin[h];
                if (feature(h) || t == kInvalid || patch[t / 4] != kInvalid) continue;
                patch[t / 4] = np;
                stack.push_back(t / 4);
            }
        }
        ++np;
    }
    // Closed loops: curves (feature half-edges joined at non-corner vertices) without a corner.
    std::vector<uint32_t> up(nh);
    for (uint32_t h = 0; h < nh; ++h) up[h] = h;
    auto find = [&](uint32_t x) {
        while (up[x] != x) x = up[x] = up[up[x]];
        return x;
    };
    std::map<uint32_t, uint32_t> through;  // non-corner vertex -> a feature half-edge at it
    std::map<uint32_t, bool> loop;         // curve -> no corner on it
    for (uint32_t h = 0; h < nh; ++h) {
        if (!feature(h)) continue;
        for (uint32_t v : {s.he_vert[h], s.head(h)}) {
            if (corner(v)) continue;
            auto [it, fresh] = through.emplace(v, h);
            if (!fresh) up[find(h)] = find(it->second);
        }
    }
    for (uint32_t h = 0; h < nh; ++h)
        if (feature(h)) {
            auto [it, fresh] = loop.emplace(find(h), true);
            if (corner(s.he_vert[h]) || corner(s.head(h))) it->second = false;
        }
    std::vector<int64_t> quads(np, 0), inner_edges(np, 0), visits(np, 0);
    std::vector<uint8_t> on_border(s.num_vertices(), 0);
    for (uint32_t h = 0; h < nh; ++h)
        if (!s.face_dead(h / 4) && (feature(h) || s.he_twin[h] == kInvalid)) on_border[s.he_vert[h]] = on_border[s.head(h)] = 1;
    std::vector<std::vector<uint32_t>> inner_verts(np);
    for (uint32_t f = 0; f < nf; ++f) {
        if (s.face_dead(f)) continue;
        const uint32_t p = patch[f];
        ++quads[p];
        for (uint32_t k = 0; k < 4; ++k) {
            const uint32_t h = 4 * f + k, t = s.he_twin[h], v = s.he_vert[h];
            if (!on_border[v]) inner_verts[p].push_back(v);
            if (feature(h) || t == kInvalid) {
                visits[p] += corner(v);
            } else if (h < t) {
                ++inner_edges[p];
            }
        }
    }
    // A closed loop is a border cycle (at least two edges) of the patch on each of its sides.
    for (const auto& [c, closed] : loop) {
        if (!closed) continue;
        // c is a half-edge of the loop (the root of its set); its twin is on the other side
        visits[patch[c / 4]] += 2;
        if (s.he_twin[c] != kInvalid) visits[patch[s.he_twin[c] / 4]] += 2;
    }
    int64_t floor = 0;
    for (uint32_t p = 0; p < np; ++p) {
        std::sort(inner_verts[p].begin(), inner_verts[p].end());
        const int64_t vi = std::unique(inner_verts[p].begin(), inner_verts[p].end()) - inner_verts[p].begin();
        const int64_t chi = vi - inner_edges[p] + quads[p];
        int64_t n = visits[p];  // corner visits on the border, and two per side of a closed loop
        n += n & 1;
        floor += std::max<int64_t>(1, n / 2 - chi);
    }
    return floor;
}

// One QMS pass at 1/4, 1/16, 1/64 with validate() at every level; the feature graph and the boundary
// checked at every level. Returns the quads per level.
std::string run_levels(QuadStore& s, const char* rel, std::vector<LevelInfo>* levels = nullptr) {
    SimplifySettings cfg;
    cfg.levels = 3;
    cfg.check_levels = true;
    cfg.check_each_op = true;  // validate_local() around every operation (feature turns included)
    const FeatureGraph in = feature_graph(s);
    const Topology top = topology(s);
    // Input boundary vertices by id: still alive means still on the boundary. simplify() renumbers the
    // vertices in order of first use; renumbered so already, the ids stay as they are.
    first_use_order(s);
    std::vector<uint32_t> boundary;
    for (uint32_t v = 0; v < s.num_vertices(); ++v)
        if (!s.vertex_dead(v) && s.is_boundary_vertex(v)) boundary.push_back(v);
    // The input's boundary as segments: a boundary vertex of any level must lie on them (it slides only
    // along the boundary), whatever its id.
    std::vector<std::pair<Vec3f, Vec3f>> rim;
    for (uint32_t h = 0; h < s.num_halfedges(); ++h)
        if (s.he_vert[h] != kInvalid && !s.face_dead(h / 4) && s.is_boundary_he(h))
            rim.push_back({s.v_pos[s.he_vert[h]], s.v_pos[s.head(h)]});
    const double diag = bbox_diagonal(s);
    // Issue 5, no inverted quads: no level has more quads with a negative scaled Jacobian than the input.
    auto inverted = [](const QuadStore& st) {
        uint32_t n = 0;
        for (uint32_t f = 0; f < st.num_faces(); ++f) n += !st.face_dead(f) && negative_scaled_jacobian(st, f);
        return n;
    };
    const uint32_t inverted_in = inverted(s);
    std::string line = std::string(rel) + ": " + std::to_string(s.live_faces) + " quads, " +
                       std::to_string(in.edges) + " feature edges, " + std::to_string(in.corners.size()) +
                       " corners, " + std::to_string(in.curves.size()) + " curves, " + std::to_string(in.loops) +
                       " loops, " + std::to_string(top.boundary_loops) + " boundary loops; levels:";
    auto sink = [&](const QuadStore& st, const LevelInfo& info) {
        INFO(rel << " level " << info.index);
        REQUIRE(validate(st));
        const FeatureGraph g = feature_graph(st);
        CHECK(g.stray == 0);
        CHECK(g.corners == in.corners);  // at the same places: corners never move, merge nor vanish
        CHECK(g.curves == in.curves);
        CHECK(g.loops == in.loops);
        CHECK(inverted(st) <= inverted_in);
        const Topology t = topology(st);
        CHECK(t.euler() == top.euler());
        CHECK(t.boundary_loops == top.boundary_loops);
        CHECK(t.components == top.components);
        uint32_t kept = 0, moved_inside = 0;
        for (uint32_t v : boundary) {
            if (st.vertex_dead(v)) continue;
            ++kept;
            moved_inside += !st.is_boundary_vertex(v);
        }
        CHECK(moved_inside == 0);
        uint32_t rim_vertices = 0;
        double off_rim = 0;  // largest distance of a boundary vertex of the level to the input's boundary
        for (uint32_t v = 0; v < st.num_vertices(); ++v) {
            if (st.vertex_dead(v) || !st.is_boundary_vertex(v)) continue;
            ++rim_vertices;
            double best = std::numeric_limits<double>::max();
            for (const auto& [a, b] : rim) best = std::min(best, point_segment_distance(st.v_pos[v], a, b));
            off_rim = std::max(off_rim, best);
        }
        // A merged boundary vertex goes onto the boundary edge between its members (or stays where its
        // boundary member was), so the boundary only ever takes chords of itself: its vertices stay within
        // a chord's sag of the input boundary, below half the level's longest boundary edge. (Before the
        // rule, quadric placement moved bigguyhalf's boundary up to 1.2 % of the diagonal inwards at 1/4.)
        double longest = 0;
        for (uint32_t h = 0; h < st.num_halfedges(); ++h)
            if (!st.face_dead(h / 4) && st.is_boundary_he(h))
                longest = std::max(longest, point_segment_distance(st.v_pos[st.he_vert[h]], st.v_pos[st.head(h)],
                                                                   st.v_pos[st.head(h)]));
        if (!rim.empty()) CHECK(rim_vertices > 0);
        CHECK(off_rim <= 0.5 * longest);
        char off[64];
        std::snprintf(off, sizeof off, "%.2g (longest boundary edge %.2g)", off_rim / std::max(diag, 1e-30),
                      longest / std::max(diag, 1e-30));
        line += " " + std::to_string(info.quads) + " (" + std::to_string(g.edges) + " feature edges, " +
                std::to_string(kept) + " of " + std::to_string(boundary.size()) + " input boundary vertices alive, " +
                std::to_string(rim_vertices) + " on the boundary, at most " + off + " of the diagonal off it)";
    };
    SimplifyResult res;
    REQUIRE(simplify(s, cfg, sink, res));
    CHECK(res.levels.size() >= 1);
    if (levels) *levels = res.levels;
    std::printf("%s\n", line.c_str());
    return line;
}

}  // namespace

TEST_CASE("features: the floor of a feature graph", "[features]") {
    // A cube whose 12 edges are features: 6 patches of one quad, 4 corner visits each, chi 1: 6 quads.
    QuadStore s;
    make_cube(s);
    FeatureSettings fs;
    fs.angle_deg = 30;
    annotate_features(s, fs);
    CHECK(feature_floor(s) == 6);
    // Split once: 24 quads, the same floor (each face a 2x2 patch: one inner vertex, 4 inner edges).
    PolygonSoup soup, split;
    store_to_soup(s, soup);
    REQUIRE(catmull_clark_split(soup, split));
    QuadStore t;
    BuildReport br;
    REQUIRE(build_store(split, t, br));
    annotate_features(t, fs);
    CHECK(t.live_faces == 24);
    CHECK(feature_floor(t) == 6);
    // Without features: one patch, a sphere (chi 2) without border: 1.
    QuadStore u;
    make_cube(u);
    CHECK(feature_floor(u) == 1);
}

TEST_CASE("features: every level keeps the feature curves, corners and loops", "[features][models]") {
    // Levels must reach their targets within 5 %, but the last one of a pass that stops: `reached` levels
    // are checked against the 5 %, the one after them (if any) only against the floor and a measured
    // bound. The floor (feature_floor above: corners kept, curves at least one edge, patches keeping their
    // topology) is 244 quads for gear, 30 for fandisk and 358 for rocker-arm (split); the weaker bound
    // corners - chi gives 240, 28 and 348. Gear's 1/64 target 155 is below its floor, out of reach whatever
    // the order of collapses (session 6: its pass stopped at 630 for 621 at 1/16, within 5 %).
    // Fandisk's 1/16 target 48 and rocker-arm's 1/64 target 942 are above their floors: what stops them is
    // the operators, not the floor (session 6: at 119 quads fandisk had 117 of its 265 feature edges and 72 quads
    // whose four corners are feature vertices, which no quad collapse may touch; curves shorten only where
    // a poly-chord crosses them, and its remaining chords fail the fold and feature checks; rocker-arm at
    // 1551 keeps 776 of its 788 feature edges).
    // Measured (session 6): gear 2484, 630 (621); fandisk 191, 119 (48); rocker-arm 15066, 3767, 1551 (942).
    // Before corners could absorb non-feature vertices: gear stuck at 980 for 621, fandisk at 206 for 191.
    struct Case {
        const char* rel;
        double angle;
        uint32_t reached;     // levels that reach their target within 5 %
        uint32_t last_bound;  // quads the level after them may have at most (measured + 5 %)
        int64_t floor;        // feature_floor of the input
    };
    // With the crease planes of the quadrics (quadric.h) and the valence cap 6 (simplify.h), session 7, the
    // order of collapses changed and the passes stop elsewhere: gear 632 for 621 at 1/16 (656 with the crease
    // planes alone), fandisk 138 for 48, rocker-arm 1634 (1637) for 942.
    // Session 8: feature-turn collapses (feature_turn_collapse.h) where the pass would stop (at fandisk's
    // stop at 138, 94 quads had four feature corners and 28 curve vertices turned around one quad): gear
    // reaches 621 for 621 and goes on to 527 for 155 (below its floor 244: out of reach), fandisk 100 for
    // 48, rocker-arm 1280 for 942 (without the turns' relaxation, feature_turn_relax: 529, 105, 1293); the
    // bounds are those + 5 %, and the last level must have used the new operation (with
    // SimplifySettings::feature_turns off the figures above come back).
    // Session 17 (the quadrics stored about their vertex and the E_d tie-break, quadric.h): gear 493,
    // fandisk 106, rocker-arm 1331; fandisk's bound is 106 + 5 %, the other two hold.
    for (const Case& c : {Case{"quad/gear.obj", 40, 2, 553, 244}, Case{"quad/fandisk_quads.off", 40, 1, 111, 30},
                          Case{"tri/rocker-arm.obj", 40, 2, 1344, 358}}) {
        QuadStore s;
        if (!load(c.rel, s)) continue;
        FeatureSettings fs;
        fs.angle_deg = c.angle;
        FeatureReport r;
        annotate_features(s, fs, &r);
        REQUIRE(r.edges > 100);
        const int64_t chi = topology(s).euler();
        const int64_t floor = feature_floor(s);
        CHECK(floor == c.floor);
        CHECK(floor >= int64_t(r.corners) - chi);  // the weaker bound: F = V - chi, every corner a vertex
        std::vector<LevelInfo> levels;
        run_levels(s, c.rel, &levels);
        INFO(c.rel);
        REQUIRE(levels.size() >= c.reached);
        for (uint32_t i = 0; i < c.reached; ++i) CHECK(levels[i].quads <= 1.05 * levels[i].target);
        for (const LevelInfo& l : levels) CHECK(int64_t(l.quads) >= floor);
        if (c.last_bound) {
            REQUIRE(levels.size() == c.reached + 1);
            CHECK(levels.back().quads <= c.last_bound);
            CHECK(levels.back().ops.feature_turns > 0);
        }
    }
}

TEST_CASE("features: open boundaries keep their loops and their vertices", "[features][models]") {
    for (const char* rel : {"quad/bigguyhalf.off", "quad_dominant/suzanne.obj"}) {
        QuadStore s;
        if (!load(rel, s)) continue;
        REQUIRE(topology(s).boundary_loops > 0);
        run_levels(s, rel);
    }
}

namespace {

// UV charts of a soup: faces joined across an edge whose two sides carry the same UVs at both ends.
// Also counts the quads whose signed UV area is negative and those where it is zero.
struct UvFigures {
    uint32_t charts = 0;
    uint64_t negative = 0, zero = 0;
};

UvFigures uv_figures(const PolygonSoup& m) {
    UvFigures r;
    const size_t nf = m.num_faces();
    std::vector<uint32_t> parent(nf);
    for (size_t f = 0; f < nf; ++f) parent[f] = uint32_t(f);
    auto find = [&](uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    auto uv_at = [&](size_t c) { return m.uvs[m.corner_uv[c]]; };
    // (min vertex, max vertex) -> first side seen: face, UV at min, UV at max.
    std::map<std::pair<uint32_t, uint32_t>, std::tuple<uint32_t, Vec2f, Vec2f>> sides;
    for (size_t f = 0; f < nf; ++f) {
        const uint32_t n = m.face_size(f), s0 = m.face_start[f];
        double area = 0;
        for (uint32_t k = 0; k < n; ++k) {
            const size_t c = s0 + k, d = s0 + (k + 1) % n;
            const Vec2f a = uv_at(c), b = uv_at(d);
            area += double(a.x) * b.y - double(b.x) * a.y;
            uint32_t u = m.corner_vert[c], w = m.corner_vert[d];
            Vec2f ua = a, ub = b;
            if (u > w) std::swap(u, w), std::swap(ua, ub);
            auto it = sides.find({u, w});
            if (it == sides.end()) {
                sides[{u, w}] = {uint32_t(f), ua, ub};
                continue;
            }
            const auto& [g, ga, gb] = it->second;
            if (ga.x == ua.x && ga.y == ua.y && gb.x == ub.x && gb.y == ub.y) parent[find(uint32_t(f))] = find(g);
        }
        r.negative += area < 0;
        r.zero += area == 0;
    }
    for (size_t f = 0; f < nf; ++f) r.charts += find(uint32_t(f)) == f;
    return r;
}

}  // namespace

// Issue 5, UVs: with UV seams as feature edges the charts stay whole (same count at every level) and no
// quad's UV orientation flips (no more quads with a negative or zero signed UV area than the input had).
static void check_uv_levels(const char* rel, bool charts_kept) {
    {
        QuadStore s;
        if (!load(rel, s)) return;
        REQUIRE(!s.he_uv.empty());
        FeatureReport fr;
        annotate_features(s, FeatureSettings{}, &fr);
        REQUIRE(fr.seam_edges > 0);
        SimplifySettings cfg;
        cfg.levels = 3;
        LodChain chain;
        REQUIRE(build_lod_chain(s, cfg, chain));
        const UvFigures in = uv_figures(chain.levels[0].mesh);
        std::string line = std::string(rel) + ": " + std::to_string(fr.seam_edges) + " seam edges, " +
                           std::to_string(fr.corners) + " seam corners; charts / negative / zero UV area per level:";
        for (const LodLevel& l : chain.levels) {
            const UvFigures u = uv_figures(l.mesh);
            INFO(rel << " level " << l.info.index);
            if (charts_kept) CHECK(u.charts == in.charts);
            CHECK(u.negative <= in.negative);
            CHECK(u.zero <= in.zero);
            line += " " + std::to_string(l.mesh.num_faces()) + " quads: " + std::to_string(u.charts) + "/" +
                    std::to_string(u.negative) + "/" + std::to_string(u.zero);
        }
        std::printf("%s\n", line.c_str());
    }
}

TEST_CASE("features: UV charts stay whole and no UV flips, blub", "[features][models][uv]") {
    check_uv_levels("quad/blub_quadrangulated.obj", true);
}

TEST_CASE("features: no UV flips, spot", "[features][models][uv]") {
    check_uv_levels("quad/spot_quadrangulated.obj", false);
}

// spot's chart count went 13 -> 13 -> 12 -> 13: a poly-chord group held two seam vertices, and the
// second one's corners took the first one's UV nearest in UV space, which lay in the other chart, so a
// seam's two sides got the same UVs and two charts became one. Now each corner takes the UV of its own
// chart through a quad that holds both, and the member in most charts (a corner) is the reference.
TEST_CASE("features: UV charts stay whole, spot", "[features][models][uv]") {
    check_uv_levels("quad/spot_quadrangulated.obj", true);
}

// The synchronised doublet collapse along a feature (Fig. 3 j-l) on a 6 x 6 grid whose row j = 3 is a
// feature line (corners at its two boundary ends): two quad collapses beside v(3,3) take its edges up and
// down, leaving a doublet whose two edges are the feature line. A plain doublet removal would cut the
// line; the synchronised collapse removes both quads and keeps the line a path between the same corners.
TEST_CASE("features: the synchronised doublet collapse keeps a feature line", "[features]") {
    QuadStore s;
    make_grid(s, 6, 6);
    auto v = [](uint32_t i, uint32_t j) { return j * 7 + i; };
    s.he_flags.assign(s.num_halfedges(), 0);
    for (uint32_t h = 0; h < s.num_halfedges(); ++h) {
        const uint32_t a = s.he_vert[h], b = s.head(h);
        if (a / 7 == 3 && b / 7 == 3) s.he_flags[h] |= kHFeature;
    }
    FeatureReport r;
    mark_feature_vertices(s, &r);
    REQUIRE(r.edges == 6);
    REQUIRE(r.corners == 2);
    const FeatureGraph before = feature_graph(s);
    REQUIRE(before.curves.size() == 1);
    OpScratch sc;
    Touched t;
    // Quad (3, 3) = (v(3,3), v(4,3), v(4,4), v(3,4)) along v(4,3)-v(3,4): v(3,3) loses its edge up.
    const uint32_t q_up = 3 * 6 + 3, q_down = 2 * 6 + 3;
    REQUIRE(check_quad_collapse(s, q_up, 1, s.v_pos[v(4, 3)], sc) == Reject::none);
    apply_quad_collapse(s, q_up, 1, s.v_pos[v(4, 3)], t, sc);
    collapse_doublets(s, t.vertices.data(), uint32_t(t.vertices.size()), t, sc);
    REQUIRE(validate(s));
    CHECK(s.valence(v(3, 3)) == 3);
    CHECK(s.live_faces == 35);
    // Quad (3, 2) = (v(3,2), v(4,2), v(4,3), v(3,3)) along v(3,2)-v(4,3): v(3,3) loses its edge down and
    // is a doublet on the line; the cascade removes it by the synchronised collapse.
    t.clear();
    // The check refuses it: the cascade of synchronised collapses zips the line towards v(0,3) and ends
    // in a doublet at v(1,3) whose w or z lies on the boundary (refused: boundary), which would stay in
    // the level. Applied anyway, to see the synchronised collapse itself.
    REQUIRE(check_quad_collapse(s, q_down, 0, s.v_pos[v(4, 3)], sc) == Reject::feature);
    apply_quad_collapse(s, q_down, 0, s.v_pos[v(4, 3)], t, sc);
    REQUIRE(is_doublet(s, v(3, 3)));
    REQUIRE(check_doublet_collapse(s, v(3, 3)) == Reject::feature);
    REQUIRE(check_feature_doublet(s, v(3, 3), sc) == Reject::none);
    const uint32_t removed = collapse_doublets(s, t.vertices.data(), uint32_t(t.vertices.size()), t, sc);
    CHECK(removed >= 1);
    REQUIRE(validate(s));
    CHECK(s.live_faces <= 34 - 2);  // the two quads of the doublet, at least
    const Topology top = topology(s);
    CHECK(top.euler() == 1);
    CHECK(top.boundary_loops == 1);
    const FeatureGraph after = feature_graph(s);
    CHECK(after.stray == 0);
    CHECK(after.corners == before.corners);
    CHECK(after.curves == before.curves);
    CHECK(after.edges == before.edges);  // w and z went to v: the line keeps x - v - y
    for (uint32_t u = 0; u < s.num_vertices(); ++u) CHECK_FALSE((is_doublet(s, u) && check_feature_doublet(s, u, sc) == Reject::none));
}
