// SPDX-License-Identifier: MIT
// The out-of-core ingest (stream_ingest.h, issue 6): tiny meshes drawn here with their exact twins,
// the shared quad models against build_store's in-core result (up to the vertex and quad order), a
// tiny budget that forces many runs and merge passes giving byte-identical columns for any budget and
// thread count, scratch directories removed after success, error and SIGTERM, a full scratch disk.
#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <fcntl.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include <tbb/task_arena.h>

#include "build_store.h"
#include "external_sort.h"
#include "mesh_io.h"
#include "morton_order.h"
#include "ply_stream.h"
#include "scratch_dir.h"
#include "stream_ingest.h"
#include "support.h"
#include "validate.h"

namespace fs = std::filesystem;
using namespace qlod;

namespace {

using P = std::array<float, 3>;
using Q = std::array<uint32_t, 4>;

P pt(const QuadStore& s, uint32_t v) { return {s.v_pos[v].x, s.v_pos[v].y, s.v_pos[v].z}; }

std::string ascii_ply(const std::vector<P>& v, const std::vector<std::vector<uint32_t>>& f) {
    std::ostringstream o;
    o << "ply\nformat ascii 1.0\ncomment drawn by test_stream_ingest\nelement vertex " << v.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << f.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const P& p : v) o << p[0] << " " << p[1] << " " << p[2] << "\n";
    for (const auto& q : f) {
        o << q.size();
        for (uint32_t i : q) o << " " << i;
        o << "\n";
    }
    return o.str();
}

// The interior edges of a store as sorted pairs of positions, each once; checks twins are reversed.
std::vector<std::pair<P, P>> twin_edges(const QuadStore& s) {
    std::vector<std::pair<P, P>> e;
    for (uint32_t h = 0; h < s.num_halfedges(); ++h) {
        const uint32_t t = s.twin(h);
        if (t == kInvalid || t < h) continue;
        REQUIRE(s.vert(t) == s.head(h));
        REQUIRE(s.head(t) == s.vert(h));
        P a = pt(s, s.vert(h)), b = pt(s, s.head(h));
        if (b < a) std::swap(a, b);
        e.push_back({a, b});
    }
    std::sort(e.begin(), e.end());
    return e;
}

// Quads as position lists, each rotated to start at its smallest corner, sorted.
std::vector<std::array<P, 4>> quad_multiset(const QuadStore& s) {
    std::vector<std::array<P, 4>> out;
    for (uint32_t f = 0; f < s.num_faces(); ++f) {
        if (s.face_dead(f)) continue;
        std::array<P, 4> q;
        for (uint32_t k = 0; k < 4; ++k) q[k] = pt(s, s.vert(4 * f + k));
        std::rotate(q.begin(), std::min_element(q.begin(), q.end()), q.end());
        out.push_back(q);
    }
    std::sort(out.begin(), out.end());
    return out;
}

// Number of boundary loops: cycles of tail -> head over the boundary half-edges.
uint32_t boundary_loops(const QuadStore& s) {
    std::vector<uint32_t> next(s.num_vertices(), kInvalid);
    for (uint32_t h = 0; h < s.num_halfedges(); ++h)
        if (!s.face_dead(h >> 2) && s.twin(h) == kInvalid) next[s.vert(h)] = s.head(h);
    std::vector<uint8_t> seen(s.num_vertices(), 0);
    uint32_t loops = 0;
    for (uint32_t v = 0; v < s.num_vertices(); ++v) {
        if (next[v] == kInvalid || seen[v]) continue;
        ++loops;
        for (uint32_t w = v; !seen[w]; w = next[w]) seen[w] = 1;
    }
    return loops;
}

template <class T>
bool same_bytes(const Column<T>& a, const Column<T>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

bool same_store(const QuadStore& a, const QuadStore& b) {
    return same_bytes(a.he_vert, b.he_vert) && same_bytes(a.he_twin, b.he_twin) && same_bytes(a.v_pos, b.v_pos) &&
           same_bytes(a.v_out, b.v_out) && same_bytes(a.v_flags, b.v_flags) && a.live_faces == b.live_faces &&
           a.live_vertices == b.live_vertices;
}

struct Ingested {
    ScratchDir dir;
    QuadStore store;
    IngestReport report;
    Status status;
    Ingested(const std::string& input, const std::string& parent, size_t budget = size_t(64) << 20, int threads = 0) {
        status = dir.create(parent);
        REQUIRE(status);
        IngestSettings s;
        s.memory_budget = budget;
        s.threads = threads;
        status = stream_ingest(input, dir, store, report, s);
    }
};

// A grid of n x m quads in the plane z = 0, as a soup.
PolygonSoup grid(uint32_t n, uint32_t m) {
    PolygonSoup s;
    for (uint32_t j = 0; j <= m; ++j)
        for (uint32_t i = 0; i <= n; ++i) s.positions.push_back({float(i), float(j), 0.f});
    for (uint32_t j = 0; j < m; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            const uint32_t a = j * (n + 1) + i;
            const uint32_t q[4] = {a, a + 1, a + n + 2, a + n + 1};
            s.add_face(q, 4);
        }
    return s;
}

}  // namespace

TEST_CASE("ingest: two quads side by side have one twin pair and six boundary half-edges", "[ingest]") {
    test::TempDir tmp("ingest-two");
    const std::string in = tmp.file("two.ply");
    std::ofstream(in) << ascii_ply({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}},
                                   {{0, 1, 4, 3}, {1, 2, 5, 4}});
    Ingested r(in, tmp.path.string());
    REQUIRE(r.status);
    REQUIRE(validate(r.store));
    CHECK(r.store.num_faces() == 2);
    CHECK(r.store.num_vertices() == 6);
    CHECK(r.report.boundary_halfedges == 6);
    const auto e = twin_edges(r.store);
    REQUIRE(e.size() == 1);
    CHECK(e[0].first == P{1, 0, 0});
    CHECK(e[0].second == P{1, 1, 0});
    CHECK(boundary_loops(r.store) == 1);
    // Morton order: (0,0,0) has code 0 and comes first; the quad holding it comes first.
    CHECK(pt(r.store, 0) == P{0, 0, 0});
    CHECK(r.store.vert(0) == 0);
}

TEST_CASE("ingest: a cube is closed: 12 twin pairs, 8 vertices, no boundary", "[ingest]") {
    test::TempDir tmp("ingest-cube");
    const std::string in = tmp.file("cube.ply");
    std::ofstream(in) << ascii_ply({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
                                   {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}});
    Ingested r(in, tmp.path.string());
    REQUIRE(r.status);
    REQUIRE(validate(r.store));
    CHECK(r.store.live_faces == 6);
    CHECK(r.store.live_vertices == 8);
    CHECK(twin_edges(r.store).size() == 12);
    CHECK(r.report.boundary_halfedges == 0);
    CHECK(boundary_loops(r.store) == 0);
    for (uint32_t v = 0; v < 8; ++v) CHECK(r.store.valence(v) == 3);
}

TEST_CASE("ingest: bad topology is dropped or cut and counted, the store validates", "[ingest]") {
    test::TempDir tmp("ingest-bad");
    const std::string in = tmp.file("bad.ply");
    // Quads 0, 1, 2 share the edge (1,0)-(1,1) (quad 2 stands up in z); quad 3 repeats a vertex;
    // vertex 9 is unused; quad 4 shares the edge (2,0)-(2,1) with quad 1 in the same direction.
    std::ofstream(in) << ascii_ply({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}, {1, 0, 1},
                                    {1, 1, 1}, {3, 0, 0}, {9, 9, 9}, {3, 1, 0}},
                                   {{0, 1, 4, 3}, {1, 2, 5, 4}, {4, 1, 6, 7}, {0, 0, 1, 3}, {5, 10, 8, 2}});
    Ingested r(in, tmp.path.string());
    REQUIRE(r.status);
    REQUIRE(validate(r.store));
    CHECK(r.report.input_faces == 5);
    CHECK(r.report.degenerate_faces == 1);
    CHECK(r.report.unreferenced_vertices == 1);
    CHECK(r.report.nonmanifold_edges == 1);
    CHECK(r.report.same_direction_edges == 1);
    CHECK(r.store.live_faces == 4);
    CHECK(twin_edges(r.store).empty());  // every shared edge was cut
    CHECK(r.report.boundary_halfedges == 16);
    // Cut edges leave vertices 1, 4 (three fans each) and 2, 5 (two fans) split.
    CHECK(r.report.nonmanifold_vertices == 6);
    CHECK(r.store.live_vertices == 10 + 6);
}

TEST_CASE("ingest: binary big-endian PLY with extra properties reads the same as ASCII", "[ingest]") {
    test::TempDir tmp("ingest-be");
    const std::string a = tmp.file("a.ply"), b = tmp.file("b.ply");
    std::ofstream(a) << ascii_ply({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}},
                                  {{0, 1, 4, 3}, {1, 2, 5, 4}});
    {
        std::ofstream o(b, std::ios::binary);
        o << "ply\nformat binary_big_endian 1.0\nelement vertex 6\nproperty uchar red\nproperty double x\n"
             "property float y\nproperty float z\nelement face 2\nproperty list uchar uint vertex_indices\n"
             "property float quality\nelement junk 1\nproperty short s\nend_header\n";
        auto be = [&](const void* p, size_t n) {
            const char* c = static_cast<const char*>(p);
            for (size_t i = n; i-- > 0;) o.put(c[i]);
        };
        const float xy[6][2] = {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {1, 1}, {2, 1}};
        for (auto& p : xy) {
            o.put(char(7));
            double x = p[0];
            float y = p[1], z = 0;
            be(&x, 8), be(&y, 4), be(&z, 4);
        }
        const uint32_t f[2][4] = {{0, 1, 4, 3}, {1, 2, 5, 4}};
        for (auto& q : f) {
            o.put(char(4));
            for (uint32_t i : q) be(&i, 4);
            float qual = 0.5f;
            be(&qual, 4);
        }
        o.put(char(0)), o.put(char(1));
    }
    Ingested ra(a, tmp.path.string()), rb(b, tmp.path.string());
    REQUIRE(ra.status);
    REQUIRE(rb.status);
    CHECK(same_store(ra.store, rb.store));
}

// Found by fuzz_ply (CI, session 8): the streaming reader took every vertex property other than x and y for
// z, so a PLY with normals or UVs streamed with z = its last such property, and a UV that is not finite was
// accepted out of core while the in-core reader refused the file.
TEST_CASE("ingest: vertex normals and UVs do not shift the streamed positions; a bad UV is refused as in core",
          "[ingest]") {
    test::TempDir tmp("ingest-attrs");
    const float pos[6][3] = {{0, 0, 0.25f}, {1, 0, 0.5f}, {2, 0, 0.75f}, {0, 1, 1}, {1, 1, 1.25f}, {2, 1, 1.5f}};
    const uint32_t quads[2][4] = {{0, 1, 4, 3}, {1, 2, 5, 4}};
    // layout: 0 binary fixed records (the parallel fast path), 1 binary with a list in the vertex (the
    // general path), 2 ASCII; bad_uv: vertex 4's u is NaN (binary) or "nan" (ASCII).
    auto write = [&](const std::string& path, int layout, bool bad_uv) {
        std::string b = std::string("ply\nformat ") + (layout == 2 ? "ascii" : "binary_little_endian") +
                        " 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
                        "property float nx\nproperty float ny\nproperty float nz\nproperty float u\nproperty float v\n" +
                        (layout == 1 ? "property list uchar float extra\n" : "") +
                        "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
        for (int i = 0; i < 6; ++i) {
            const float rec[8] = {pos[i][0], pos[i][1], pos[i][2], 0, 0, 1, bad_uv && i == 4 ? NAN : 0.1f * i, 9.f};
            if (layout == 2) {
                for (int k = 0; k < 8; ++k) b += (k == 6 && bad_uv && i == 4) ? "nan " : std::to_string(rec[k]) + " ";
                b += "\n";
            } else {
                b.append(reinterpret_cast<const char*>(rec), sizeof rec);
                if (layout == 1) {
                    b.push_back(char(1));
                    const float x = 3;
                    b.append(reinterpret_cast<const char*>(&x), 4);
                }
            }
        }
        for (auto& q : quads) {
            if (layout == 2) {
                b += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " +
                     std::to_string(q[3]) + "\n";
            } else {
                b.push_back(char(4));
                b.append(reinterpret_cast<const char*>(q), 16);
            }
        }
        std::ofstream(path, std::ios::binary) << b;
    };
    for (int layout = 0; layout < 3; ++layout) {
        CAPTURE(layout);
        const std::string good = tmp.file("good" + std::to_string(layout) + ".ply");
        const std::string bad = tmp.file("bad" + std::to_string(layout) + ".ply");
        write(good, layout, false);
        write(bad, layout, true);
        PolygonSoup soup;
        REQUIRE(read_mesh(good, soup));
        REQUIRE(soup.positions.size() == 6);
        for (int i = 0; i < 6; ++i) CHECK(soup.positions[i].z == pos[i][2]);
        {
            ScratchDir dir;
            REQUIRE(dir.create(tmp.path.string()));
            StreamedQuads q;
            REQUIRE(stream_read_ply_quads(good, dir, q));
            REQUIRE(q.positions.size() == 6);
            for (int i = 0; i < 6; ++i) {
                CHECK(q.positions[i].x == pos[i][0]);
                CHECK(q.positions[i].y == pos[i][1]);
                CHECK(q.positions[i].z == pos[i][2]);
            }
            CHECK(q.hi.z == 1.5f);
        }
        PolygonSoup bad_soup;
        CHECK_FALSE(read_mesh(bad, bad_soup));
        ScratchDir dir;
        REQUIRE(dir.create(tmp.path.string()));
        StreamedQuads q;
        const Status st = stream_read_ply_quads(bad, dir, q);
        REQUIRE_FALSE(st);
        CHECK(st.message().rfind(bad + ":", 0) == 0);
        CHECK(st.message().find("'u'") != std::string::npos);
    }
}

TEST_CASE("ingest: binary PLY decoded in parallel chunks equals the in-core read and reports the first bad record",
          "[ingest]") {
    // 360000 vertices and 250100 quads: more than one 4 MiB chunk of each (349525 vertices of 12 bytes,
    // 246723 faces of 17 bytes), so the second chunk and its offsets are exercised.
    test::TempDir tmp("ingest-chunks");
    const uint32_t nv = 360000, nf = 250100;
    auto write = [&](const std::string& path, uint32_t bad_vertex, uint32_t bad_face) {
        std::string b = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(nv) +
                        "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(nf) +
                        "\nproperty list uchar uint vertex_indices\nend_header\n";
        const size_t header = b.size();
        for (uint32_t i = 0; i < nv; ++i) {
            const float p[3] = {float(i % 600), float(i / 600), i == bad_vertex ? NAN : float(i % 7)};
            b.append(reinterpret_cast<const char*>(p), 12);
        }
        for (uint32_t f = 0; f < nf; ++f) {
            const uint32_t r = f / 599, c = f % 599;
            const uint32_t q[4] = {r * 600 + c, r * 600 + c + 1, f == bad_face ? 999999u : (r + 1) * 600 + c + 1,
                                   (r + 1) * 600 + c};
            b.push_back(char(4));
            b.append(reinterpret_cast<const char*>(q), 16);
        }
        std::ofstream(path, std::ios::binary) << b;
        return header;
    };
    auto stream = [&](const std::string& path, int threads, StreamedQuads& q, ScratchDir& dir) {
        REQUIRE(dir.create(tmp.path.string()));
        tbb::task_arena arena(threads);
        Status st;
        arena.execute([&] { st = stream_read_ply_quads(path, dir, q); });
        return st;
    };
    const std::string good = tmp.file("good.ply");
    write(good, kInvalid, kInvalid);
    PolygonSoup soup;
    REQUIRE(read_mesh(good, soup));
    for (int threads : {1, 2}) {
        CAPTURE(threads);
        ScratchDir dir;
        StreamedQuads q;
        REQUIRE(stream(good, threads, q, dir));
        REQUIRE(q.positions.size() == nv);
        REQUIRE(q.quads.size() == 4 * size_t(nf));
        CHECK(std::memcmp(q.positions.data(), soup.positions.data(), 12 * size_t(nv)) == 0);
        CHECK(std::memcmp(q.quads.data(), soup.corner_vert.data(), 16 * size_t(nf)) == 0);
        CHECK(q.lo.x == 0.f);
        CHECK(q.hi.x == 599.f);
        CHECK(q.hi.y == 599.f);  // vertex 359999 is at row 599
        CHECK(q.hi.z == 6.f);
    }
    const std::string bad_v = tmp.file("bad_vertex.ply"), bad_f = tmp.file("bad_face.ply");
    const size_t header = write(bad_v, 355000, kInvalid);
    write(bad_f, kInvalid, 250050);
    for (int threads : {1, 2}) {
        CAPTURE(threads);
        ScratchDir d1, d2;
        StreamedQuads q1, q2;
        const Status s1 = stream(bad_v, threads, q1, d1), s2 = stream(bad_f, threads, q2, d2);
        CHECK(s1.message() == bad_v + ": byte " + std::to_string(header + 12 * 355000) + ": vertex 355000: position is not finite");
        CHECK(s2.message() == bad_f + ": byte " + std::to_string(header + 12 * size_t(nv) + 17 * 250050) +
                                  ": face 250050: vertex index 999999 is out of range (360000 vertices)");
    }
}

TEST_CASE("ingest: malformed and non-quad input give one clear error and leave no scratch", "[ingest]") {
    test::TempDir tmp("ingest-malformed");
    struct Case {
        std::string text, expect;
        ErrorKind kind;
    };
    const std::string head = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                             "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    const std::vector<Case> cases = {
        {head + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n", ":14: face 0: face is not a quad; the out-of-core path needs quads",
         ErrorKind::bad_input},
        {head + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 7\n", ":14: face 0: vertex index 7 is out of range (4 vertices)",
         ErrorKind::bad_input},
        {head + "0 0 0\n1 zero 0\n1 1 0\n0 1 0\n4 0 1 2 3\n", ":11: vertex 1: expected a finite number for 'y', found 'zero'", ErrorKind::bad_input},
        {head + "0.000000 0.000000 0.000000\n1.000000 0.000000 0.000000\n1.000000 1.000000 0.000000\n"
                "0.000000 1.000000 0.000000\n", ":14: file ends after 0 of 1 face elements", ErrorKind::bad_input},
        {"ply\nformat binary_little_endian 1.0\nelement vertex 1000000\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n",
         ":3: the header declares 1000000 vertex elements (at least 12 bytes each) but only 0 bytes follow the header",
         ErrorKind::bad_input},
        {"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
         "property float z\nelement face 20\nproperty list uchar int vertex_indices\nend_header\n" + std::string(32, '\0'),
         ":9: the header declares 20 quads, more than the 32 bytes after it can hold", ErrorKind::bad_input},
        {"ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nelement vertex 4\n"
         "property float x\nproperty float y\nproperty float z\nend_header\n4 0 1 2 3\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n",
         ":3: element face comes before element vertex", ErrorKind::bad_input},
    };
    for (size_t i = 0; i < cases.size(); ++i) {
        CAPTURE(i);
        const std::string in = tmp.file("bad" + std::to_string(i) + ".ply");
        std::ofstream(in) << cases[i].text;
        std::string scratch;
        {
            Ingested r(in, tmp.path.string());
            scratch = r.dir.path();
            CHECK_FALSE(r.status);
            CHECK(r.status.kind() == cases[i].kind);
            CHECK_THAT(r.status.message(), Catch::StartsWith(in) && Catch::Contains(cases[i].expect));
            CHECK(r.store.num_faces() == 0);
        }
        CHECK_FALSE(fs::exists(scratch));
    }
    // Binary little-endian (the fast path): a triangle, with its byte offset.
    {
        PolygonSoup soup;
        for (int i = 0; i < 4; ++i) soup.positions.push_back({float(i & 1), float(i >> 1), 0});
        const uint32_t quad[4] = {0, 1, 3, 2}, tri[3] = {0, 1, 3};
        soup.add_face(quad, 4);
        soup.add_face(tri, 3);
        const std::string in = tmp.file("bin.ply");
        REQUIRE(write_mesh(in, soup));
        Ingested r(in, tmp.path.string());
        CHECK(r.status.kind() == ErrorKind::bad_input);
        const uint64_t at = fs::file_size(in) - 13;  // the last face: 1 count byte, 3 indices
        CHECK_THAT(r.status.message(), Catch::StartsWith(in + ": byte " + std::to_string(at) + ": face 1: face is not a quad"));
    }
    // Non-quads through the streamed OBJ reader too.
    const std::string obj = tmp.file("tri.obj");
    std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    Ingested r(obj, tmp.path.string());
    CHECK(r.status.kind() == ErrorKind::bad_input);
    CHECK_THAT(r.status.message(), Catch::Contains("the out-of-core path needs quads"));
}

TEST_CASE("ingest: the in-core and streaming PLY readers refuse a bad header with the same message", "[ingest]") {
    test::TempDir tmp("ingest-header");
    const std::string v = "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n";
    const std::string f = "element face 1\nproperty list uchar int vertex_indices\n";
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"plx\n", ":1: not a PLY file (the first line is not 'ply')"},
        {"ply\nformat ascii 2.0\n" + v + f + "end_header\n", ":2: unsupported PLY version '2.0'"},
        {"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n" + f + "end_header\n",
         ":3: vertex element has no property 'z'"},
        {"ply\nformat ascii 1.0\n" + v + "element face 1\nproperty list uchar float vertex_indices\nend_header\n",
         ":7: face vertex indices have the non-integer type float"},
        {"ply\nformat ascii 1.0\n" + v + f + "property list uchar int vertex_indices\n", ":10: file ends inside the header"},
        {"ply\nformat ascii 1.0\nproperty float x\n", ":3: property before any element"},
    };
    for (size_t i = 0; i < cases.size(); ++i) {
        CAPTURE(i);
        const std::string in = tmp.file("h" + std::to_string(i) + ".ply");
        std::ofstream(in) << cases[i].first;
        PolygonSoup soup;
        const Status core = read_mesh(in, soup);
        Ingested streamed(in, tmp.path.string());
        CHECK_FALSE(core);
        CHECK_FALSE(streamed.status);
        CHECK_THAT(core.message(), Catch::StartsWith(in + cases[i].second));
        CHECK(streamed.status.message() == core.message());
    }
}

TEST_CASE("ingest: the scratch directory goes with the object, on error and on SIGTERM", "[ingest]") {
    test::TempDir tmp("ingest-scratch");
    std::string path;
    {
        ScratchDir d;
        REQUIRE(d.create(tmp.path.string()));
        path = d.path();
        CHECK(fs::is_directory(path));
        CHECK_THAT(path, Catch::StartsWith(tmp.path.string() + "/qlod-scratch-"));
        std::ofstream(d.file("a.col")) << "x";
        std::ofstream(path + "/unrecorded") << "y";
    }
    CHECK_FALSE(fs::exists(path));
    {
        ScratchDir d;
        Status s = d.create(tmp.file("missing/deeper"));
        CHECK(s.kind() == ErrorKind::io);
        CHECK_THAT(s.message(), Catch::Contains("missing/deeper: cannot make a scratch directory"));
    }
    // SIGTERM: the child dies of the signal and leaves nothing behind.
    const std::string parent = tmp.file("sig");
    fs::create_directories(parent);
    const pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        std::signal(SIGTERM, SIG_DFL);
        ScratchDir d;
        if (!d.create(parent)) _exit(3);
        for (int i = 0; i < 3; ++i) std::ofstream(d.file("f" + std::to_string(i))) << "data";
        // A file in a subdirectory, as block_simplify's pass directories hold them.
        fs::create_directories(d.path() + "/pass4");
        std::ofstream(d.file("pass4/he_vert.col")) << "data";
        ::kill(::getpid(), SIGTERM);
        _exit(4);
    }
    int wst = 0;
    REQUIRE(waitpid(pid, &wst, 0) == pid);
    CHECK(WIFSIGNALED(wst));
    if (WIFSIGNALED(wst)) CHECK(WTERMSIG(wst) == SIGTERM);
    CHECK(fs::is_empty(parent));
}

TEST_CASE("ingest: the scratch directory of a killed process is removed by the next one, a live one is kept",
          "[ingest]") {
    test::TempDir tmp("ingest-stale");
    const std::string parent = tmp.path.string();
    auto age = [](const std::string& dir) {  // the lock file two minutes old, past create()'s minute
        struct timespec t[2];
        t[0].tv_sec = t[1].tv_sec = ::time(nullptr) - 120;
        t[0].tv_nsec = t[1].tv_nsec = 0;
        REQUIRE(::utimensat(AT_FDCWD, (dir + "/.lock").c_str(), t, 0) == 0);
    };
    auto killed = [&]() {  // a child that makes a scratch directory with a file in it and dies of SIGKILL
        int fds[2];
        REQUIRE(::pipe(fds) == 0);
        const pid_t pid = fork();
        REQUIRE(pid >= 0);
        if (pid == 0) {
            ScratchDir d;
            if (!d.create(parent)) _exit(3);
            std::ofstream(d.file("in.pos.col")) << "data";
            const std::string p = d.path() + "\n";
            if (::write(fds[1], p.data(), p.size()) != ssize_t(p.size())) _exit(4);
            ::kill(::getpid(), SIGKILL);
            _exit(5);
        }
        ::close(fds[1]);
        char buf[512];
        const ssize_t n = ::read(fds[0], buf, sizeof(buf));
        ::close(fds[0]);
        int wst = 0;
        REQUIRE(waitpid(pid, &wst, 0) == pid);
        REQUIRE(WIFSIGNALED(wst));
        REQUIRE(n > 1);
        return std::string(buf, size_t(n - 1));
    };
    const std::string dead_old = killed(), dead_new = killed();
    REQUIRE(fs::exists(dead_old + "/in.pos.col"));
    ScratchDir live;
    REQUIRE(live.create(parent));  // its sweep keeps both dead ones: their locks are under a minute old
    CHECK(fs::exists(dead_old));
    CHECK(fs::exists(dead_new));
    age(dead_old);
    age(live.path());
    CHECK(ScratchDir::remove_stale(parent, 60) == 1);  // the old dead one only
    CHECK_FALSE(fs::exists(dead_old));
    CHECK(fs::exists(dead_new));
    CHECK(fs::exists(live.path() + "/.lock"));  // locked by this process: kept however old
    ScratchDir next;
    age(dead_new);
    REQUIRE(next.create(parent));  // create() sweeps: the other dead one goes
    CHECK_FALSE(fs::exists(dead_new));
    CHECK(fs::exists(live.path()));
}

TEST_CASE("ingest: external sort gives the same order for any budget", "[ingest]") {
    test::TempDir tmp("ingest-sort");
    ScratchDir d;
    REQUIRE(d.create(tmp.path.string()));
    struct Less {
        bool operator()(uint64_t a, uint64_t b) const { return a < b; }
    };
    std::vector<uint64_t> want;
    uint64_t x = 88172645463325252ull;
    for (int i = 0; i < 20000; ++i) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        want.push_back(x);
    }
    for (size_t budget : {size_t(1) << 20, size_t(16) << 10, size_t(64) << 10}) {
        CAPTURE(budget);
        ExternalSorter<uint64_t, Less> s(d, "t", budget);
        for (uint64_t v : want) s.push(v);
        std::vector<uint64_t> got;
        REQUIRE(s.merge([&](uint64_t v) { got.push_back(v); }));
        std::vector<uint64_t> sorted = want;
        std::sort(sorted.begin(), sorted.end());
        CHECK(got == sorted);
        if (budget == (size_t(16) << 10)) {
            CHECK(s.stats().runs == 10);         // 160000 bytes in runs of 16 KiB
            CHECK(s.stats().merge_passes == 3);  // fan-in 3: 10 -> 4 -> 2 -> 1
        }
        if (budget == (size_t(1) << 20)) CHECK(s.stats().runs == 0);
    }
    // Run files are removed once merged: the directory holds its lock file only.
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(d.path())) left.push_back(e.path().filename().string());
    CHECK(left == std::vector<std::string>{".lock"});
}

TEST_CASE("ingest: Morton codes interleave x, y, z bits", "[ingest]") {
    using V = Vec3f;
    const MortonFrame f = morton_frame(V{0, 0, 0}, V{1, 1, 1});
    CHECK(morton_code(f, V{0, 0, 0}) == 0);
    const uint64_t top = (uint64_t(1) << 63) - 1;
    CHECK(morton_code(f, V{1, 1, 1}) == top);
    CHECK(morton_code(f, V{1, 0, 0}) == 0x1249249249249249ull);
    CHECK(morton_code(f, V{0, 1, 0}) == 0x1249249249249249ull << 1);
    CHECK(morton_code(f, V{0, 0, 1}) == 0x1249249249249249ull << 2);
    CHECK(morton_code(f, V{-5, 0.5f, 7}) == morton_code(f, V{0, 0.5f, 1}));  // clamped to the box
    // The double form (block passes order quads by their centroids) is the float form on float points,
    // and a NaN coordinate goes to cell 0.
    const MortonFrame fd = morton_frame(Vec3d{0, 0, 0}, Vec3d{1, 1, 1});
    CHECK(fd.scale == f.scale);
    CHECK(morton_code(fd, Vec3d{0.25, 0.5, 0.75}) == morton_code(f, V{0.25f, 0.5f, 0.75f}));
    CHECK(morton_code(fd, Vec3d{std::nan(""), 1, 1}) == (top & ~0x1249249249249249ull));
}

TEST_CASE("ingest: the shared models equal build_store's result up to the order", "[ingest]") {
    for (const char* name : {"quad/spot_quadrangulated.obj", "quad/blub_quadrangulated.obj", "quad/bigguyhalf.off"}) {
        CAPTURE(name);
        const std::string path = test::model(name);
        if (path.empty()) return;
        PolygonSoup soup;
        REQUIRE(read_mesh(path, soup));
        QuadStore ref;
        BuildReport br;
        REQUIRE(build_store(soup, ref, br));
        test::TempDir tmp("ingest-model");
        Ingested r(path, tmp.path.string());
        REQUIRE(r.status);
        REQUIRE(validate(r.store));
        CHECK(r.store.live_faces == ref.live_faces);
        CHECK(r.store.live_vertices == ref.live_vertices);
        CHECK(boundary_loops(r.store) == boundary_loops(ref));
        CHECK(twin_edges(r.store) == twin_edges(ref));
        CHECK(quad_multiset(r.store) == quad_multiset(ref));
        // The same model as binary PLY, streamed: the same store, byte for byte.
        const std::string ply = tmp.file("model.ply");
        REQUIRE(write_mesh(ply, soup));
        Ingested rp(ply, tmp.path.string());
        REQUIRE(rp.status);
        CHECK(same_store(rp.store, r.store));
    }
}

TEST_CASE("ingest: a tiny budget forces runs and merge passes, columns are identical for any budget and thread count",
          "[ingest]") {
    const std::string path = test::model("quad/spot_quadrangulated.obj");
    if (path.empty()) return;
    test::TempDir tmp("ingest-budget");
    Ingested big(path, tmp.path.string(), size_t(256) << 20, 2);
    REQUIRE(big.status);
    CHECK(big.report.sort_runs == 0);
    for (size_t budget : {size_t(64) << 10, size_t(32) << 10}) {
        for (int threads : {1, 2, 4}) {
            CAPTURE(budget, threads);
            Ingested small(path, tmp.path.string(), budget, threads);
            REQUIRE(small.status);
            CHECK(small.report.sort_runs > 10);
            CHECK(small.report.peak_run_bytes <= budget / 2);
            if (budget == (size_t(32) << 10)) CHECK(small.report.merge_passes > 3);  // some sort took two passes
            CHECK(same_store(small.store, big.store));
        }
    }
}

TEST_CASE("ingest: a full scratch disk gives one clear error naming the scratch directory", "[ingest]") {
    test::TempDir mnt("ingest-disk");
    if (::mount("tmpfs", mnt.path.c_str(), "tmpfs", 0, "size=262144") != 0) {
        WARN("skipped: mount of a tmpfs not permitted: " << std::strerror(errno));
        return;
    }
    test::TempDir src("ingest-disk-src");
    const std::string in = src.file("grid.ply");
    REQUIRE(write_mesh(in, grid(100, 100)));  // 10000 quads: 160 KB of quads, 120 KB of positions in scratch
    std::string scratch;
    {
        Ingested r(in, mnt.path.string());
        scratch = r.dir.path();
        REQUIRE_FALSE(r.status);
        CHECK(r.status.kind() == ErrorKind::io);
        CHECK_THAT(r.status.message(), Catch::StartsWith(scratch + ": no space left on device (scratch directory)"));
        CHECK(r.store.num_faces() == 0);
    }
    CHECK_FALSE(fs::exists(scratch));
    CHECK(fs::is_empty(mnt.path));
    ::umount2(mnt.path.c_str(), MNT_DETACH);
    // Room for the first columns (about 510 KB) but not for the vertex sort's runs (245 KB more).
    REQUIRE(::mount("tmpfs", mnt.path.c_str(), "tmpfs", 0, "size=655360") == 0);
    {
        Ingested r(in, mnt.path.string(), size_t(64) << 10);
        scratch = r.dir.path();
        REQUIRE_FALSE(r.status);
        CHECK_THAT(r.status.message(), Catch::Equals(scratch + ": no space left on device (scratch directory) while "
                                                               "writing sort run file vsort.runs0"));
    }
    CHECK(fs::is_empty(mnt.path));
    ::umount2(mnt.path.c_str(), MNT_DETACH);
}

namespace {

// soup as ASCII OFF, written here (qlod writes OBJ and PLY only); the comment and blank line are legal.
std::string off_text(const PolygonSoup& s) {
    std::ostringstream o;
    o << "OFF\n# drawn by test_stream_ingest\n\n" << s.num_vertices() << " " << s.num_faces() << " 0\n";
    for (const Vec3f& p : s.positions) o << p.x << " " << p.y << " " << p.z << "\n";
    for (size_t f = 0; f < s.num_faces(); ++f) {
        o << s.face_size(f);
        for (uint32_t c = s.face_start[f]; c < s.face_start[f + 1]; ++c) o << " " << s.corner_vert[c];
        o << "\n";
    }
    return o.str();
}

}  // namespace

TEST_CASE("ingest: OBJ and OFF stream through a file-backed soup into the same store as PLY", "[ingest]") {
    test::TempDir tmp("ingest-text");
    PolygonSoup g = grid(30, 20);
    g.positions[40].z = 0.25f;  // not flat, so the Morton order sees three coordinates
    const std::string ply = tmp.file("g.ply"), obj = tmp.file("g.obj"), off = tmp.file("g.off"),
                      obj2 = tmp.file("g2.obj");
    REQUIRE(write_mesh(ply, g));
    REQUIRE(write_mesh(obj, g));
    std::ofstream(off) << off_text(g);
    {
        // OBJ with texture coordinates, normals, negative (relative) indices and statements the ingest skips.
        std::ofstream o(obj2);
        o << "# relative indices\nmtllib m.mtl\no grid\n";
        for (const Vec3f& p : g.positions) o << "v " << p.x << " " << p.y << " " << p.z << "\nvt 0.5 0.5\n";
        o << "vn 0 0 1\nusemtl a\ns 1\n";
        const int64_t nv = int64_t(g.num_vertices());
        for (size_t f = 0; f < g.num_faces(); ++f) {
            o << "f";
            for (uint32_t c = g.face_start[f]; c < g.face_start[f + 1]; ++c)
                o << " " << int64_t(g.corner_vert[c]) - nv << "/" << g.corner_vert[c] + 1 << "/1";
            o << "\n";
        }
        o << "l 1 2\n";
    }
    Ingested a(ply, tmp.path.string());
    REQUIRE(a.status);
    REQUIRE(validate(a.store));
    CHECK(a.store.num_faces() == 600);
    for (const std::string& in : {obj, off, obj2}) {
        CAPTURE(in);
        Ingested b(in, tmp.path.string());
        REQUIRE(b.status);
        CHECK(b.report.input_faces == 600);
        CHECK(b.report.input_vertices == 31 * 21);
        CHECK(b.report.bytes_read == fs::file_size(in));
        CHECK(b.store.v_pos.file_backed());
        CHECK(same_store(a.store, b.store));
        // Only the store's own files remain: the soup's other columns are gone.
        for (const char* gone : {"in.face_start.col", "in.corner_uv.col", "in.uv.col", "in.nrm.col"})
            CHECK_FALSE(fs::exists(b.dir.path() + "/" + gone));
    }

    // The readers themselves: every column of the soup is a file in the scratch directory.
    ScratchDir dir;
    REQUIRE(dir.create(tmp.path.string()));
    for (const std::string& in : {obj2, off}) {
        CAPTURE(in);
        PolygonSoup soup;
        ReadSettings rs;
        rs.scratch = &dir;
        rs.scratch_prefix = in == off ? "off" : "obj";
        REQUIRE(read_mesh(in, soup, rs));
        CHECK(soup.positions.file_backed());
        CHECK(soup.corner_vert.file_backed());
        CHECK(soup.face_start.file_backed());
        CHECK(soup.num_faces() == 600);
        CHECK(soup.corner_vert[4 * 599 + 2] == g.corner_vert[4 * 599 + 2]);
        CHECK(soup.positions[40].z == 0.25f);
        CHECK(fs::exists(dir.path() + "/" + rs.scratch_prefix + ".pos.col"));
        if (in == obj2) {
            CHECK(soup.uvs.file_backed());
            CHECK(soup.corner_uv.size() == 2400);
            CHECK(soup.corner_uv[7] == g.corner_vert[7]);
            CHECK(soup.feature_edges == std::vector<uint32_t>{0, 1});
        }
    }
}

TEST_CASE("ingest: an OBJ filling the scratch disk gives one clear error, no SIGBUS, no scratch left", "[ingest]") {
    test::TempDir mnt("ingest-objdisk");
    if (::mount("tmpfs", mnt.path.c_str(), "tmpfs", 0, "size=262144") != 0) {
        WARN("skipped: mount of a tmpfs not permitted: " << std::strerror(errno));
        return;
    }
    test::TempDir src("ingest-objdisk-src");
    const std::string in = src.file("grid.obj");
    REQUIRE(write_mesh(in, grid(100, 100)));  // the soup's columns alone take 370 KB: more than the disk
    std::string scratch;
    {
        Ingested r(in, mnt.path.string());
        scratch = r.dir.path();
        REQUIRE_FALSE(r.status);
        CHECK(r.status.kind() == ErrorKind::io);
        CHECK_THAT(r.status.message(), Catch::Equals(scratch + ": no space left on device (scratch directory) while "
                                                               "writing the columns read from " + in));
        CHECK(r.store.num_faces() == 0);
    }
    CHECK_FALSE(fs::exists(scratch));
    CHECK(fs::is_empty(mnt.path));
    ::umount2(mnt.path.c_str(), MNT_DETACH);
}
