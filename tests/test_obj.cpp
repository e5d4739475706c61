// SPDX-License-Identifier: MIT
// OBJ reader: every face corner form, negative and forward indices, materials, `l` feature edges,
// comments and groups, CRLF, chunk borders and a line longer than the reader's buffer.
// write_store_obj against write_obj.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "build_store.h"
#include "line_reader.h"
#include "mesh_io.h"
#include "obj.h"
#include "simplify.h"
#include "support.h"

using namespace qlod;

namespace {

std::string write_text(const test::TempDir& dir, const std::string& name, const std::string& text) {
    const std::string path = dir.file(name);
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

std::vector<uint32_t> faces_of(const PolygonSoup& s) {
    return std::vector<uint32_t>(s.corner_vert.begin(), s.corner_vert.end());
}
std::vector<uint32_t> sizes_of(const PolygonSoup& s) {
    std::vector<uint32_t> n;
    for (size_t f = 0; f < s.num_faces(); ++f) n.push_back(s.face_size(f));
    return n;
}
template <class T>
std::vector<T> vec(const Column<T>& c) {
    return std::vector<T>(c.begin(), c.end());
}

}  // namespace

TEST_CASE("OBJ: every face corner form, materials, groups and feature lines", "[obj]") {
    test::TempDir dir("obj-forms");
    const std::string path = write_text(dir, "forms.obj",
                                        "# a comment\n"
                                        "mtllib mats.mtl\n"
                                        "o thing\n"
                                        "v 0 0 0\n"
                                        "v 1 0 0\n"
                                        "v 1 1 0\n"
                                        "v 0 1 0   # trailing comment\n"
                                        "v 0.5 0.5 1.5\n"
                                        "vt 0 0\n"
                                        "vt 1 0\n"
                                        "vt 1 1\n"
                                        "vn 0 0 1\n"
                                        "vn 0 1 0\n"
                                        "g group1\n"
                                        "s 1\n"
                                        "f 1 2 3\n"
                                        "usemtl red\n"
                                        "f 1/1 2/2 3/3 4/1\n"
                                        "usemtl blue\n"
                                        "f 1//1 2//2 5//1\n"
                                        "\n"
                                        "   f 1/1/1 2/2/2 3/3/1 4/1/2 5/2/1\n"
                                        "l 1 2 3\n"
                                        "s off\n"
                                        "usemtl red\n"
                                        "f 2 3 5\n");
    PolygonSoup s;
    Status st = read_mesh(path, s);
    REQUIRE(st);
    REQUIRE(s.num_vertices() == 5);
    CHECK(s.positions[4].x == 0.5f);
    CHECK(s.positions[4].y == 0.5f);
    CHECK(s.positions[4].z == 1.5f);
    REQUIRE(s.uvs.size() == 3);
    CHECK(s.uvs[2].x == 1.0f);
    CHECK(s.uvs[2].y == 1.0f);
    REQUIRE(s.normals.size() == 2);
    CHECK(s.normals[1].y == 1.0f);
    REQUIRE(s.num_faces() == 5);
    CHECK(sizes_of(s) == std::vector<uint32_t>{3, 4, 3, 5, 3});
    CHECK(faces_of(s) == std::vector<uint32_t>{0, 1, 2, 0, 1, 2, 3, 0, 1, 4, 0, 1, 2, 3, 4, 1, 2, 4});
    const uint32_t X = kInvalid;
    CHECK(vec(s.corner_uv) == std::vector<uint32_t>{X, X, X, 0, 1, 2, 0, X, X, X, 0, 1, 2, 0, 1, X, X, X});
    CHECK(vec(s.corner_nrm) == std::vector<uint32_t>{X, X, X, X, X, X, X, 0, 1, 0, 0, 1, 0, 1, 0, X, X, X});
    CHECK(s.materials == std::vector<std::string>{"default", "red", "blue"});
    CHECK(vec(s.face_material) == std::vector<uint16_t>{0, 1, 2, 2, 1});
    CHECK(s.material_library == "mats.mtl");
    CHECK(s.feature_edges == std::vector<uint32_t>{0, 1, 1, 2});
}

TEST_CASE("OBJ: negative (relative) indices count back from the last element so far", "[obj]") {
    test::TempDir dir("obj-neg");
    const std::string path = write_text(dir, "neg.obj",
                                        "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                        "vt 0 0\nvt 1 0\nvt 0 1\n"
                                        "vn 0 0 1\n"
                                        "f -3/-3/-1 -2/-2/-1 -1/-1/-1\n"
                                        "v 1 1 0\n"
                                        "vt 1 1\n"
                                        "f -4/-4 -3/-3 -1/-1 -2/-2\n"
                                        "l -1 -4\n");
    PolygonSoup s;
    REQUIRE(read_mesh(path, s));
    REQUIRE(s.num_faces() == 2);
    CHECK(faces_of(s) == std::vector<uint32_t>{0, 1, 2, 0, 1, 3, 2});
    CHECK(vec(s.corner_uv) == std::vector<uint32_t>{0, 1, 2, 0, 1, 3, 2});
    CHECK(vec(s.corner_nrm) == std::vector<uint32_t>{0, 0, 0, kInvalid, kInvalid, kInvalid, kInvalid});
    CHECK(s.feature_edges == std::vector<uint32_t>{3, 0});
}

TEST_CASE("OBJ: faces may refer to vertices defined further down", "[obj]") {
    test::TempDir dir("obj-fwd");
    const std::string path = write_text(dir, "fwd.obj", "f 1 2 3 4\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n");
    PolygonSoup s;
    REQUIRE(read_mesh(path, s));
    CHECK(s.num_vertices() == 4);
    CHECK(faces_of(s) == std::vector<uint32_t>{0, 1, 2, 3});
}

TEST_CASE("OBJ: number forms, CRLF, w and colour values, short vt, large polygons", "[obj]") {
    test::TempDir dir("obj-num");
    const std::string path = write_text(dir, "num.obj",
                                        "v 1e-3 -2.5E2 +3\r\n"
                                        "v .25 -0.125 7. 1.0\r\n"
                                        "v 1 2 3 0.5 0.25 0.125\r\n"
                                        "v 0 0 1\r\nv 0 1 1\r\nv 1 1 1\r\nv 2 1 1\r\nv 2 0 1\r\n"
                                        "vt 0.75\r\n"
                                        "vt 0.5 0.25 0\r\n"
                                        "fo 1/1 2/2 3/1\r\n"
                                        "f 1 2 3 4 5 6 7 8\r\n");
    PolygonSoup s;
    REQUIRE(read_mesh(path, s));
    REQUIRE(s.num_vertices() == 8);
    CHECK(s.positions[0].x == 1e-3f);
    CHECK(s.positions[0].y == -250.0f);
    CHECK(s.positions[0].z == 3.0f);
    CHECK(s.positions[1].x == 0.25f);
    CHECK(s.positions[1].y == -0.125f);
    CHECK(s.positions[1].z == 7.0f);
    CHECK(s.positions[2].z == 3.0f);
    REQUIRE(s.uvs.size() == 2);
    CHECK(s.uvs[0].x == 0.75f);
    CHECK(s.uvs[0].y == 0.0f);
    CHECK(s.uvs[1].y == 0.25f);
    CHECK(sizes_of(s) == std::vector<uint32_t>{3, 8});
    CHECK(vec(s.corner_uv) == std::vector<uint32_t>{0, 1, 0, kInvalid, kInvalid, kInvalid, kInvalid, kInvalid,
                                                    kInvalid, kInvalid, kInvalid});
}

TEST_CASE("OBJ: a file several chunks long reads exactly, tokens across chunk borders", "[obj]") {
    test::TempDir dir("obj-big");
    const std::string path = dir.file("big.obj");
    const uint32_t n = 300000;  // ~ 9 MB: three 4 MiB chunks
    {
        std::ofstream o(path, std::ios::binary);
        for (uint32_t i = 0; i < n; ++i) o << "v " << i << " " << i / 2 << (i % 2 ? ".5" : "") << " -" << i << ".25\n";
        o << "vt 0.25 0.75\n";
        for (uint32_t i = 0; i + 2 < n; ++i) o << "f " << i + 1 << "/1 " << i + 2 << " " << i + 3 << "\n";
    }
    PolygonSoup s;
    // Progress: once per chunk read, rising, ending at the file's size.
    std::vector<std::pair<uint64_t, uint64_t>> calls;
    ReadSettings rs;
    rs.progress = [&](uint64_t done, uint64_t total) { calls.push_back({done, total}); };
    Status st = read_mesh(path, s, rs);
    INFO(st.message());
    REQUIRE(st);
    REQUIRE(s.num_vertices() == n);
    REQUIRE(s.num_faces() == n - 2);
    const uint64_t bytes = std::filesystem::file_size(path);
    REQUIRE(calls.size() >= bytes / LineReader::kChunkBytes + 1);  // at most one chunk per read
    for (size_t i = 0; i < calls.size(); ++i) {
        CHECK(calls[i].second == bytes);
        if (i > 0) CHECK(calls[i].first > calls[i - 1].first);
        CHECK(calls[i].first <= (i + 1) * LineReader::kChunkBytes);
    }
    CHECK(calls.back().first == bytes);
    bool ok = true;
    for (uint32_t i = 0; i < n && ok; ++i)
        ok = s.positions[i].x == float(i) && s.positions[i].y == float(i * 0.5) && s.positions[i].z == -(float(i) + 0.25f);
    CHECK(ok);
    for (uint32_t f = 0; f + 2 < n && ok; ++f)
        ok = s.face_size(f) == 3 && s.face(f)[0] == f && s.face(f)[1] == f + 1 && s.face(f)[2] == f + 2;
    CHECK(ok);
    CHECK(s.corner_uv[3 * (n - 3)] == 0);
    CHECK(s.corner_uv[3 * (n - 3) + 1] == kInvalid);
}

TEST_CASE("OBJ: a face line longer than the read buffer", "[obj]") {
    test::TempDir dir("obj-long");
    const std::string path = dir.file("long.obj");
    const uint32_t n = 700000;  // the f line is about 4.7 MB, more than one 4 MiB chunk
    {
        std::ofstream o(path, std::ios::binary);
        for (uint32_t i = 0; i < n; ++i) o << "v " << i << " 0 0\n";
        o << "f";
        for (uint32_t i = 0; i < n; ++i) o << ' ' << i + 1;
        o << "\n";
    }
    PolygonSoup s;
    Status st = read_mesh(path, s);
    INFO(st.message());
    REQUIRE(st);
    REQUIRE(s.num_faces() == 1);
    REQUIRE(s.face_size(0) == n);
    CHECK(s.face(0)[0] == 0);
    CHECK(s.face(0)[n - 1] == n - 1);
    CHECK(s.positions[n - 1].x == float(n - 1));
}

TEST_CASE("OBJ: a file with vertices only is refused unless allowed", "[obj]") {
    test::TempDir dir("obj-points");
    const std::string path = write_text(dir, "points.obj", "v 0 0 0\nv 1 0 0\n");
    PolygonSoup s;
    Status st = read_mesh(path, s);
    CHECK(st.kind() == ErrorKind::bad_input);
    CHECK_THAT(st.message(), Catch::Contains("no faces"));
    ReadSettings settings;
    settings.allow_no_faces = true;
    REQUIRE(read_mesh(path, s, settings));
    CHECK(s.num_vertices() == 2);
    CHECK(s.num_faces() == 0);
}

namespace {

std::string file_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A bumpy 12 x 12 grid, its left half in material "left" and its right half in a nameless one, the row
// j = 6 a feature line; with_uv: texture coordinates too.
void bumpy_grid(PolygonSoup& in, bool with_uv) {
    const uint32_t n = 12;
    for (uint32_t j = 0; j <= n; ++j)
        for (uint32_t i = 0; i <= n; ++i)
            in.positions.push_back({float(i) * 0.5f, float(j) * 0.25f, 0.1f * float((i * 7 + j * 3) % 5)});
    in.materials = {"left", ""};
    for (uint32_t j = 0; j < n; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            const uint32_t q[4] = {j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i};
            in.add_face(q, 4, with_uv ? q : nullptr);
            in.face_material.push_back(i < n / 2 ? 0 : 1);
        }
    if (with_uv)
        for (const Vec3f& p : in.positions) in.uvs.push_back({p.x, p.y});
    for (uint32_t i = 0; i < n; ++i) {
        in.feature_edges.push_back(6 * (n + 1) + i);
        in.feature_edges.push_back(6 * (n + 1) + i + 1);
    }
}

}  // namespace

// write_store_obj (the out-of-core --obj-dir levels) against write_obj of store_to_soup's soup, at every
// level of a simplify() run, so with dead vertices and quads in the store (bumpy_grid).
TEST_CASE("OBJ: write_store_obj writes write_obj's bytes without the soup, at every level", "[obj]") {
    test::TempDir dir("obj_store");
    PolygonSoup in;
    bumpy_grid(in, false);
    QuadStore s;
    BuildReport br;
    REQUIRE(build_store(in, s, br));
    REQUIRE(!s.he_flags.empty());
    const std::string scratch = dir.file("scratch");
    std::filesystem::create_directories(scratch);
    int levels = 0;
    bool dead_seen = false;
    auto compare = [&](const QuadStore& st, const LevelInfo& info) {
        INFO("level " << info.index);
        PolygonSoup soup;
        store_to_soup(st, soup);
        const std::string a = dir.file("soup.obj"), b = dir.file("store.obj");
        REQUIRE(write_obj(a, soup));
        REQUIRE(write_store_obj(b, st, info.index % 2 ? scratch : std::string()));
        CHECK(file_text(a) == file_text(b));
        CHECK(file_text(b).find("usemtl default") != std::string::npos);  // material 1 has no name
        if (!soup.feature_edges.empty()) CHECK(file_text(b).find("\nl ") != std::string::npos);
        CHECK(std::filesystem::is_empty(scratch));  // the vertex map is gone
        dead_seen |= st.live_faces < st.num_faces();
        ++levels;
    };
    compare(s, LevelInfo{});
    SimplifySettings cfg;
    cfg.levels = 2;
    SimplifyResult r;
    REQUIRE(simplify(s, cfg, compare, r));
    CHECK(levels == 3);
    CHECK(dead_seen);

    // Texture coordinates are not written from the store: a usage error, and no file.
    PolygonSoup uv;
    bumpy_grid(uv, true);
    QuadStore su;
    REQUIRE(build_store(uv, su, br));
    REQUIRE(!su.he_uv.empty());
    const Status st = write_store_obj(dir.file("uv.obj"), su);
    CHECK(st.kind() == ErrorKind::usage);
    CHECK_FALSE(std::filesystem::exists(dir.file("uv.obj")));
}
