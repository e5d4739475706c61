// SPDX-License-Identifier: MIT
// The store: build_store on soups drawn in code (clean and broken), validate() on good and corrupted
// stores, compact(), and both backings (anonymous memory and mapped files).
#include <filesystem>

#include "build_store.h"
#include "support.h"
#include "validate.h"

using namespace qlod;

namespace {

// An n x m grid of quads in the plane z = 0, vertices row by row.
PolygonSoup grid_soup(uint32_t n, uint32_t m) {
    PolygonSoup s;
    for (uint32_t j = 0; j <= m; ++j)
        for (uint32_t i = 0; i <= n; ++i) s.positions.push_back({float(i), float(j), 0});
    for (uint32_t j = 0; j < m; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t a = j * (n + 1) + i;
            uint32_t q[4] = {a, a + 1, a + n + 2, a + n + 1};
            s.add_face(q, 4);
        }
    return s;
}

// The unit cube, outward-facing quads.
PolygonSoup cube_soup() {
    PolygonSoup s;
    for (int i = 0; i < 8; ++i) s.positions.push_back({float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)});
    const uint32_t f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (auto& q : f) s.add_face(q, 4);
    return s;
}

uint32_t count_boundary_halfedges(const QuadStore& s) {
    uint32_t n = 0;
    for (uint32_t h = 0; h < s.num_halfedges(); ++h) n += s.he_vert[h] != kInvalid && s.he_twin[h] == kInvalid;
    return n;
}

}  // namespace

TEST_CASE("half-edge arithmetic", "[store]") {
    CHECK(he_next(4 * 7 + 3) == 4 * 7 + 0);
    CHECK(he_prev(4 * 7 + 0) == 4 * 7 + 3);
    CHECK(he_opp(4 * 7 + 1) == 4 * 7 + 3);
    CHECK(he_face(4 * 7 + 2) == 7);
    CHECK(chord_of(4 * 7 + 0) == chord_of(4 * 7 + 2));
    CHECK(chord_of(4 * 7 + 1) == 15);
}

TEST_CASE("grid: twins, boundary, valences", "[store]") {
    PolygonSoup soup = grid_soup(3, 2);
    QuadStore s;
    BuildReport r;
    REQUIRE(build_store(soup, s, r));
    REQUIRE(validate(s));
    CHECK(s.live_faces == 6);
    CHECK(s.live_vertices == 12);
    CHECK(count_boundary_halfedges(s) == 10);  // perimeter of a 3 x 2 grid
    // Interior vertices (1,1) and (2,1) have valence 4, corners 2, other boundary vertices 3.
    CHECK(s.valence(5) == 4);
    CHECK(s.valence(6) == 4);
    CHECK(s.valence(0) == 2);
    CHECK(s.valence(1) == 3);
    CHECK(s.is_boundary_vertex(0));
    CHECK_FALSE(s.is_boundary_vertex(5));
    CHECK(r.flipped_faces == 0);
    CHECK(r.nonmanifold_edges == 0);
}

TEST_CASE("cube: closed, every vertex valence 3", "[store]") {
    QuadStore s;
    BuildReport r;
    REQUIRE(build_store(cube_soup(), s, r));
    REQUIRE(validate(s));
    CHECK(count_boundary_halfedges(s) == 0);
    for (uint32_t v = 0; v < 8; ++v) CHECK(s.valence(v) == 3);
}

TEST_CASE("inconsistent orientation is fixed", "[store]") {
    PolygonSoup soup = grid_soup(3, 3);
    // Reverse faces 4 (the centre) and 0.
    for (uint32_t f : {0u, 4u}) std::swap(soup.corner_vert[soup.face_start[f] + 1], soup.corner_vert[soup.face_start[f] + 3]);
    QuadStore s;
    BuildReport r;
    REQUIRE(build_store(soup, s, r));
    REQUIRE(validate(s));
    CHECK(r.flipped_faces == 2);  // the minority flips back
    CHECK(count_boundary_halfedges(s) == 12);
    CHECK(s.valence(5) == 4);
}

TEST_CASE("cube with one face reversed is fixed", "[store]") {
    PolygonSoup soup = cube_soup();
    std::swap(soup.corner_vert[soup.face_start[3] + 1], soup.corner_vert[soup.face_start[3] + 3]);
    QuadStore s;
    BuildReport r;
    REQUIRE(build_store(soup, s, r));
    REQUIRE(validate(s));
    CHECK(r.flipped_faces == 1);
    CHECK(count_boundary_halfedges(s) == 0);
}

TEST_CASE("Moebius band: the orientation conflict is cut", "[store]") {
    // A strip of 4 quads whose ends are glued with a half twist.
    PolygonSoup soup;
    for (uint32_t i = 0; i < 4; ++i) {
        soup.positions.push_back({float(i), 0, 0});
        soup.positions.push_back({float(i), 1, float(i % 2)});
    }
    for (uint32_t i = 0; i < 3; ++i) {
        uint32_t q[4] = {2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1};
        soup.add_face(q, 4);
    }
    uint32_t last[4] = {6, 1, 0, 7};  // bottom of the last rung to the top of the first: a half twist
    soup.add_face(last, 4);
    QuadStore s;
    BuildReport r;
    REQUIRE(build_store(soup, s, r));
    REQUIRE(validate(s));
    CHECK(r.orientation_conflicts == 1);
}

TEST_CASE("edge shared by three quads is split into manifold pieces", "[store]") {
    PolygonSoup soup;
    // Edge (0,1) along x; three fins around it.
    soup.positions.push_back({0, 0, 0});
    soup.positions.push_back({1, 0, 0});
    const float dirs[3][2] = {{0, 1}, {-1, -1}, {1, -1}};
    for (auto& d : dirs) {
        soup.positions.push_back({1, d[0], d[1]});
        soup.positions.push_back({0, d[0], d[1]});
    }
    uint32_t f0[4] = {0, 1, 2, 3}, f1[4] = {1, 0, 5, 4}, f2[4] = {0, 1, 6, 7};
    soup.add_face(f0, 4);
    soup.add_face(f1, 4);
    soup.add_face(f2, 4);
    QuadStore s;
    BuildReport r;
    REQUIRE(build_store(soup, s, r));
    REQUIRE(validate(s));
    CHECK(r.nonmanifold_edges == 1);
    // One opposite pair is kept as twins, the third fin is cut off and its edge vertices duplicated.
    uint32_t twinned = 0;
    for (uint32_t h = 0; h < s.num_halfedges(); ++h) twinned += s.he_twin[h] != kInvalid;
    CHECK(twinned == 2);
    CHECK(r.nonmanifold_vertices == 2);
    CHECK(s.live_vertices == 10);
}

TEST_CASE("two quads touching at one vertex: the vertex is split", "[store]") {
    PolygonSoup soup;
    for (Vec3f p : {Vec3f{0, 0, 0}, Vec3f{1, 0, 0}, Vec3f{1, 1, 0}, Vec3f{0, 1, 0}, Vec3f{2, 1, 0}, Vec3f{2, 2, 0},
                    Vec3f{1, 2, 0}})
        soup.positions.push_back(p);
    uint32_t a[4] = {0, 1, 2, 3}, b[4] = {2, 4, 5, 6};
    soup.add_face(a, 4);
    soup.add_face(b, 4);
    QuadStore s;
    BuildReport r;
    REQUIRE(build_store(soup, s, r));
    REQUIRE(validate(s));
    CHECK(r.nonmanifold_vertices == 1);
    CHECK(s.live_vertices == 8);
}

TEST_CASE("degenerate, duplicate faces and unreferenced vertices are dropped", "[store]") {
    PolygonSoup soup = grid_soup(2, 1);
    soup.positions.push_back({9, 9, 9});  // unreferenced
    uint32_t rep[4] = {0, 1, 1, 3};       // repeated vertex
    soup.add_face(rep, 4);
    uint32_t dup[4] = {1, 2, 5, 4};  // same as face 1
    soup.add_face(dup, 4);
    uint32_t dup_rev[4] = {0, 3, 4, 1};  // face 0 reversed
    soup.add_face(dup_rev, 4);
    soup.positions.push_back({0, 0, 0});
    soup.positions.push_back({0, 0, 0});
    uint32_t flat[4] = {0, 7, 8, 1};  // zero area: three coincident corners, one more point
    soup.positions[7] = {0, 0, 0};
    soup.positions[8] = {0, 0, 0};
    soup.add_face(flat, 4);
    QuadStore s;
    BuildReport r;
    REQUIRE(build_store(soup, s, r));
    REQUIRE(validate(s));
    CHECK(s.live_faces == 2);
    CHECK(r.degenerate_faces == 2);
    CHECK(r.duplicate_faces == 2);
    CHECK(r.unreferenced_vertices == 3);
    CHECK(s.live_vertices == 6);
}

TEST_CASE("non-quad faces are refused with a reason", "[store]") {
    PolygonSoup soup = grid_soup(1, 1);
    uint32_t tri[3] = {0, 1, 2};
    soup.add_face(tri, 3);
    QuadStore s;
    BuildReport r;
    Status st = build_store(soup, s, r);
    CHECK_FALSE(st);
    CHECK(st.kind() == ErrorKind::bad_input);
    CHECK(st.message().find("not quads") != std::string::npos);
}

TEST_CASE("attributes and features follow the faces, flips included", "[store]") {
    PolygonSoup soup = grid_soup(2, 1);
    for (uint32_t i = 0; i < 8; ++i) soup.uvs.push_back({float(i), 0});
    // Corner uv index = 10 * face + corner for checking where each corner lands.
    soup.uvs.resize(20);
    uint32_t uv0[4] = {0, 1, 2, 3}, uv1[4] = {10, 11, 12, 13};
    soup.corner_uv.clear();
    for (uint32_t k = 0; k < 4; ++k) soup.corner_uv.push_back(uv0[k]);
    for (uint32_t k = 0; k < 4; ++k) soup.corner_uv.push_back(uv1[k] % 20);
    std::swap(soup.corner_vert[5], soup.corner_vert[7]);  // reverse face 1 (corners 4..7)
    std::swap(soup.corner_uv[5], soup.corner_uv[7]);
    soup.feature_edges = {1, 4};  // the shared edge
    QuadStore s;
    BuildReport r;
    REQUIRE(build_store(soup, s, r));
    REQUIRE(validate(s));
    REQUIRE(r.flipped_faces == 1);
    REQUIRE(s.he_uv.size() == 8);
    // Whatever face flipped, each corner's uv index still goes with its vertex.
    std::vector<uint32_t> vert_of_uv(20, kInvalid);
    for (size_t c = 0; c < soup.num_corners(); ++c) vert_of_uv[soup.corner_uv[c]] = soup.corner_vert[c];
    for (uint32_t h = 0; h < 8; ++h) CHECK(vert_of_uv[s.he_uv[h]] == s.he_vert[h]);
    CHECK(r.feature_edges == 1);
    uint32_t flagged = 0;
    for (uint32_t h = 0; h < 8; ++h) flagged += (s.he_flags[h] & kHFeature) != 0;
    CHECK(flagged == 2);
    PolygonSoup back;
    store_to_soup(s, back);
    CHECK(back.num_faces() == 2);
    CHECK(back.feature_edges.size() == 2);
}

TEST_CASE("validate catches corrupted stores", "[store][validate]") {
    QuadStore s;
    BuildReport r;
    REQUIRE(build_store(grid_soup(2, 2), s, r));
    REQUIRE(validate(s));
    SECTION("twin of twin") {
        uint32_t h = 0;
        while (s.he_twin[h] == kInvalid) ++h;
        uint32_t t = s.he_twin[h];
        s.he_twin[t] = (t & ~3u) | ((t + 1) & 3);
        CHECK_FALSE(validate(s));
    }
    SECTION("twin not reversed") {
        uint32_t h = 0;
        while (s.he_twin[h] == kInvalid) ++h;
        std::swap(s.he_vert[h], s.he_vert[he_next(h)]);
        CHECK_FALSE(validate(s));
    }
    SECTION("dead vertex still referenced") {
        s.v_flags[4] |= kVDead;
        CHECK_FALSE(validate(s));
    }
    SECTION("dead face with references") {
        s.he_vert[0] = kInvalid;
        CHECK_FALSE(validate(s));
    }
    SECTION("boundary flag wrong") {
        s.v_flags[0] &= uint8_t(~kVBoundary);
        CHECK_FALSE(validate(s));
    }
    SECTION("live count wrong") {
        s.live_faces += 1;
        CHECK_FALSE(validate(s));
    }
    SECTION("v_out of another vertex") {
        s.v_out[4] = s.v_out[0];
        CHECK_FALSE(validate(s));
    }
    SECTION("local check sees the broken vertex") {
        s.v_out[4] = s.v_out[0];
        uint32_t v = 4;
        CHECK_FALSE(validate_local(s, &v, 1));
    }
}

TEST_CASE("compact removes tombstones and returns the permutation", "[store]") {
    QuadStore s;
    BuildReport r;
    REQUIRE(build_store(grid_soup(3, 1), s, r));
    // Kill the right quad and its two outer vertices by hand, cutting the twins.
    const uint32_t f = 2;
    for (uint32_t k = 0; k < 4; ++k) {
        uint32_t t = s.he_twin[4 * f + k];
        if (t != kInvalid) s.he_twin[t] = kInvalid;
    }
    uint32_t outer[2] = {3, 7};
    s.kill_face(f);
    for (uint32_t v : outer) s.kill_vertex(v);
    s.rebuild_vertex_links();
    REQUIRE(validate(s));
    CompactMap m = s.compact();
    REQUIRE(validate(s));
    CHECK(s.num_faces() == 2);
    CHECK(s.num_vertices() == 6);
    CHECK(m.face[2] == kInvalid);
    CHECK(m.face[1] == 1);
    CHECK(m.vertex[3] == kInvalid);
    CHECK(m.vertex[4] == 3);
    CHECK(m.vertex[7] == kInvalid);
    CHECK(s.v_pos[3].x == 0);  // old vertex 4 is (0, 1)
    CHECK(s.v_pos[3].y == 1);
}

// compact(dir, face_map): the maps in scratch files, on a store in mapped files; the result is the same
// store, element for element, as compact() gives on the same store in memory.
TEST_CASE("compact with file-backed maps gives what compact gives", "[store][mmap]") {
    test::TempDir dir("store-compact");
    QuadStore mem, mapped;
    BuildReport r;
    REQUIRE(build_store(grid_soup(6, 5), mem, r));
    BuildSettings bs;
    bs.backing.dir = dir.file("store");
    std::filesystem::create_directories(bs.backing.dir);
    REQUIRE(build_store(grid_soup(6, 5), mapped, r, bs));
    REQUIRE(mapped.he_vert.file_backed());
    // Kill the quads of the last row (and the vertices only they use), cutting the twins, in both.
    for (QuadStore* s : {&mem, &mapped}) {
        for (uint32_t f = 24; f < 30; ++f) {
            for (uint32_t k = 0; k < 4; ++k) {
                const uint32_t t = s->he_twin[4 * f + k];
                if (t != kInvalid) s->he_twin[t] = kInvalid;
            }
            s->kill_face(f);
        }
        for (uint32_t v = 35; v < 42; ++v) s->kill_vertex(v);
        s->rebuild_vertex_links();
        REQUIRE(validate(*s));
    }
    const CompactMap m = mem.compact();
    Column<uint32_t> fmap;
    REQUIRE(mapped.compact(dir.path.string(), fmap));
    CHECK(fmap.file_backed());
    REQUIRE(validate(mapped));
    REQUIRE(fmap.size() == m.face.size());
    for (size_t f = 0; f < fmap.size(); ++f) CHECK(fmap[f] == m.face[f]);
    CHECK(mapped.live_faces == 24);
    REQUIRE(mapped.num_faces() == mem.num_faces());
    REQUIRE(mapped.num_vertices() == mem.num_vertices());
    for (uint32_t h = 0; h < mem.num_halfedges(); ++h) {
        CHECK(mapped.he_vert[h] == mem.he_vert[h]);
        CHECK(mapped.he_twin[h] == mem.he_twin[h]);
    }
    for (uint32_t v = 0; v < mem.num_vertices(); ++v) {
        CHECK(mapped.v_out[v] == mem.v_out[v]);
        CHECK(mapped.v_pos[v].x == mem.v_pos[v].x);
        CHECK(mapped.v_pos[v].y == mem.v_pos[v].y);
    }
}

TEST_CASE("store on mapped files: build, validate, reopen a column", "[store][mmap]") {
    test::TempDir dir("store-mmap");
    BuildSettings bs;
    bs.backing.dir = dir.path.string();
    QuadStore s;
    BuildReport r;
    REQUIRE(build_store(grid_soup(40, 30), s, r, bs));
    REQUIRE(validate(s));
    CHECK(s.he_vert.file_backed());
    CHECK(s.v_pos.file_backed());
    CHECK(std::filesystem::exists(dir.file("he_twin.col")));
    CHECK(s.live_faces == 1200);
    REQUIRE(s.he_twin.sync());
    Column<uint32_t> twin;
    REQUIRE(twin.open_file(dir.file("he_twin.col"), "he_twin"));
    REQUIRE(twin.size() == s.he_twin.size());
    for (size_t h = 0; h < twin.size(); ++h) REQUIRE(twin[h] == s.he_twin[h]);
    // The same soup in anonymous memory gives the same store.
    QuadStore a;
    REQUIRE(build_store(grid_soup(40, 30), a, r));
    for (size_t h = 0; h < a.he_twin.size(); ++h) REQUIRE(a.he_twin[h] == s.he_twin[h]);
}
