// SPDX-License-Identifier: MIT
// Writers: write -> read gives back the same soup (positions bit for bit, faces, UVs, normals,
// materials and feature edges in OBJ; the same per corner in PLY); writing over a file replaces it
// and leaves no temporary. Shared models: every model in ../shared/models loads with the vertex
// and face counts of its SOURCES.md, and the small ones survive a write/read round trip.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "mesh_io.h"
#include "support.h"

using namespace qlod;

namespace {

// Two quads and a triangle, with a UV seam (vertex 1 has two UVs), per-corner normals that agree
// per vertex, two materials and one feature edge.
PolygonSoup sample(bool seam) {
    PolygonSoup s;
    const Vec3f p[6] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0.1f}, {1.0f / 3, -0.7f, 1e-7f}};
    for (const Vec3f& v : p) s.positions.push_back(v);
    const Vec2f t[7] = {{0, 0}, {0.5f, 0}, {0.5f, 1}, {0, 1}, {1, 0}, {1, 1}, {0.6f, 0}};
    for (const Vec2f& v : t) s.uvs.push_back(v);
    s.normals.push_back({0, 0, 1});
    s.normals.push_back({0, 0.6f, 0.8f});
    const uint32_t q0[4] = {0, 1, 2, 3}, u0[4] = {0, 1, 2, 3}, n0[4] = {0, 0, 0, 0};
    const uint32_t q1[4] = {1, 4, 5, 2}, u1[4] = {seam ? 6u : 1u, 4, 5, 2}, n1[4] = {0, 1, 1, 0};
    const uint32_t t2[3] = {0, 5, 1}, ut[3] = {0, 5, seam ? 6u : 1u}, nt[3] = {0, 1, 0};
    s.add_face(q0, 4, u0, n0);
    s.add_face(q1, 4, u1, n1);
    s.add_face(t2, 3, ut, nt);
    s.materials = {"stone", "moss"};
    s.face_material.push_back(0);
    s.face_material.push_back(1);
    s.face_material.push_back(0);
    s.material_library = "sample.mtl";
    s.feature_edges = {0, 1, 2, 5};
    return s;
}

template <class T>
bool same_bits(const Column<T>& a, const Column<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void check_same_faces(const PolygonSoup& a, const PolygonSoup& b) {
    REQUIRE(a.num_faces() == b.num_faces());
    CHECK(same_bits(a.face_start, b.face_start));
    CHECK(same_bits(a.corner_vert, b.corner_vert));
    CHECK(same_bits(a.positions, b.positions));
}

// The attribute value at corner c, or a sentinel when it has none.
Vec2f uv_at(const PolygonSoup& s, size_t c) {
    return s.corner_uv.empty() || s.corner_uv[c] == kInvalid ? Vec2f{-9, -9} : s.uvs[s.corner_uv[c]];
}
Vec3f nrm_at(const PolygonSoup& s, size_t c) {
    return s.corner_nrm.empty() || s.corner_nrm[c] == kInvalid ? Vec3f{-9, -9, -9} : s.normals[s.corner_nrm[c]];
}

size_t files_in(const std::string& dir) {
    size_t n = 0;
    for (auto& e : std::filesystem::directory_iterator(dir)) (void)e, ++n;
    return n;
}

}  // namespace

TEST_CASE("round trip: OBJ keeps everything exactly", "[roundtrip]") {
    test::TempDir dir("rt-obj");
    const PolygonSoup a = sample(true);
    const std::string path = dir.file("s.obj");
    REQUIRE(write_mesh(path, a));
    PolygonSoup b;
    REQUIRE(read_mesh(path, b));
    check_same_faces(a, b);
    CHECK(same_bits(a.uvs, b.uvs));
    CHECK(same_bits(a.normals, b.normals));
    CHECK(same_bits(a.corner_uv, b.corner_uv));
    CHECK(same_bits(a.corner_nrm, b.corner_nrm));
    CHECK(b.materials == a.materials);
    CHECK(same_bits(a.face_material, b.face_material));
    CHECK(b.material_library == "sample.mtl");
    CHECK(b.feature_edges == a.feature_edges);
    CHECK(files_in(dir.path.string()) == 1);
}

TEST_CASE("round trip: OBJ corners without UVs or normals, and no attributes at all", "[roundtrip]") {
    test::TempDir dir("rt-obj2");
    PolygonSoup a = sample(false);
    a.corner_uv[1] = kInvalid;   // v//vn
    a.corner_nrm[2] = kInvalid;  // v/vt
    a.corner_uv[3] = kInvalid;
    a.corner_nrm[3] = kInvalid;  // v
    REQUIRE(write_mesh(dir.file("a.obj"), a));
    PolygonSoup b;
    REQUIRE(read_mesh(dir.file("a.obj"), b));
    check_same_faces(a, b);
    CHECK(same_bits(a.corner_uv, b.corner_uv));
    CHECK(same_bits(a.corner_nrm, b.corner_nrm));

    PolygonSoup plain;
    for (size_t i = 0; i < a.num_vertices(); ++i) plain.positions.push_back(a.positions[i]);
    for (size_t f = 0; f < a.num_faces(); ++f) plain.add_face(a.face(f), a.face_size(f));
    REQUIRE(write_mesh(dir.file("p.obj"), plain));
    REQUIRE(read_mesh(dir.file("p.obj"), b));
    check_same_faces(plain, b);
    CHECK(b.corner_uv.empty());
    CHECK(b.corner_nrm.empty());
    CHECK(b.face_material.empty());
}

TEST_CASE("round trip: binary PLY with per-vertex attributes", "[roundtrip]") {
    test::TempDir dir("rt-ply");
    const PolygonSoup a = sample(false);
    const std::string path = dir.file("s.ply");
    REQUIRE(write_mesh(path, a));
    std::ifstream f(path, std::ios::binary);
    std::string line;
    std::getline(f, line);
    CHECK(line == "ply");
    std::getline(f, line);
    CHECK(line == "format binary_little_endian 1.0");
    PolygonSoup b;
    REQUIRE(read_mesh(path, b));
    check_same_faces(a, b);
    REQUIRE(b.uvs.size() == a.num_vertices());  // one UV per vertex
    for (size_t c = 0; c < a.num_corners(); ++c) {
        CHECK(uv_at(a, c).x == uv_at(b, c).x);
        CHECK(uv_at(a, c).y == uv_at(b, c).y);
        CHECK(nrm_at(a, c).y == nrm_at(b, c).y);
        CHECK(nrm_at(a, c).z == nrm_at(b, c).z);
    }
    CHECK(b.feature_edges == a.feature_edges);
}

TEST_CASE("round trip: binary PLY with a UV seam keeps UVs per corner", "[roundtrip]") {
    test::TempDir dir("rt-ply-seam");
    const PolygonSoup a = sample(true);
    REQUIRE(write_mesh(dir.file("s.ply"), a));
    PolygonSoup b;
    REQUIRE(read_mesh(dir.file("s.ply"), b));
    check_same_faces(a, b);
    REQUIRE(b.corner_uv.size() == a.num_corners());
    for (size_t c = 0; c < a.num_corners(); ++c) {
        CHECK(uv_at(a, c).x == uv_at(b, c).x);
        CHECK(uv_at(a, c).y == uv_at(b, c).y);
        CHECK(nrm_at(a, c).z == nrm_at(b, c).z);
    }
}

TEST_CASE("round trip: PLY with a polygon of more than 255 corners", "[roundtrip]") {
    test::TempDir dir("rt-ply-big");
    PolygonSoup a;
    std::vector<uint32_t> ring;
    for (uint32_t i = 0; i < 300; ++i) {
        a.positions.push_back({std::cos(i * 0.02f), std::sin(i * 0.02f), 0});
        ring.push_back(i);
    }
    a.add_face(ring.data(), 300);
    REQUIRE(write_mesh(dir.file("r.ply"), a));
    PolygonSoup b;
    REQUIRE(read_mesh(dir.file("r.ply"), b));
    check_same_faces(a, b);
}

TEST_CASE("writing over an existing file replaces it atomically", "[roundtrip]") {
    test::TempDir dir("rt-over");
    const std::string path = dir.file("m.obj");
    { std::ofstream(path) << "old\n"; }
    REQUIRE(write_mesh(path, sample(false)));
    PolygonSoup b;
    REQUIRE(read_mesh(path, b));
    CHECK(b.num_faces() == 3);
    CHECK(files_in(dir.path.string()) == 1);
}

// ---- shared models ----

namespace {

struct Model {
    const char* path;
    size_t v, f;
};

// V and F from ../shared/models/SOURCES.md.
const Model kModels[] = {
    {"quad/blub_quadrangulated.obj", 7106, 7104},
    {"quad/spot_quadrangulated.obj", 2930, 2928},
    {"quad/gear.obj", 9934, 9934},
    {"quad/fandisk_quads.off", 766, 764},
    {"quad/bigguyhalf.off", 739, 711},
    {"quad/horse_quad.obj", 2400, 2398},
    {"quad_dominant/sword-quad-dominant.obj", 22293, 22465},
    {"quad_dominant/suzanne.obj", 507, 500},
    {"tri/rocker-arm.obj", 10044, 20088},
    {"tri/amo_ascii.off", 90112, 180220},
    {"tri/dragon_vrip_res2.ply", 100250, 202520},
    {"tri/dragon_vrip.ply", 437645, 871414},
};

}  // namespace

TEST_CASE("shared models load with the counts of SOURCES.md", "[roundtrip][models]") {
    for (const Model& m : kModels) {
        const std::string path = test::model(m.path);
        if (path.empty()) continue;
        INFO(m.path);
        PolygonSoup s;
        Status st = read_mesh(path, s);
        INFO(st.message());
        REQUIRE(st);
        CHECK(s.num_vertices() == m.v);
        CHECK(s.num_faces() == m.f);
    }
}

TEST_CASE("shared models: the small ones survive OBJ and PLY round trips", "[roundtrip][models]") {
    test::TempDir dir("rt-models");
    for (const Model& m : kModels) {
        if (m.f > 30000) continue;  // keep it fast
        const std::string path = test::model(m.path);
        if (path.empty()) continue;
        INFO(m.path);
        PolygonSoup a;
        REQUIRE(read_mesh(path, a));
        for (const char* ext : {".obj", ".ply"}) {
            INFO(ext);
            const std::string out = dir.file(std::string("m") + ext);
            REQUIRE(write_mesh(out, a));
            PolygonSoup b;
            REQUIRE(read_mesh(out, b));
            check_same_faces(a, b);
            if (std::string(ext) == ".obj") {
                CHECK(same_bits(a.uvs, b.uvs));
                CHECK(same_bits(a.corner_uv, b.corner_uv));
                CHECK(same_bits(a.corner_nrm, b.corner_nrm));
            }
        }
    }
}
