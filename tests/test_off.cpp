// SPDX-License-Identifier: MIT
// OFF reader: ASCII with comments, counts on the keyword line, COFF / NOFF / STOFF vertex fields,
// face colours, no keyword at all; binary OFF (big-endian) with and without colours.
#include <algorithm>
#include <cstring>
#include <fstream>

#include "mesh_io.h"
#include "off.h"
#include "support.h"

using namespace qlod;

namespace {

std::string write_bytes(const test::TempDir& dir, const std::string& name, const std::string& bytes) {
    const std::string path = dir.file(name);
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

std::vector<uint32_t> corners(const PolygonSoup& s) { return std::vector<uint32_t>(s.corner_vert.begin(), s.corner_vert.end()); }

// Big-endian binary OFF values.
void be32(std::string& out, uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out += char((v >> s) & 0xff);
}
void bef(std::string& out, float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    be32(out, u);
}

}  // namespace

TEST_CASE("OFF: ASCII with comments, blank lines and face colours", "[off]") {
    test::TempDir dir("off-ascii");
    const std::string path = write_bytes(dir, "cube.off",
                                         "OFF\n"
                                         "# a comment line\n"
                                         "\n"
                                         "5 3 0   # counts\n"
                                         "0 0 0\n"
                                         "1 0 0\n"
                                         "1.5 1.25 0 # comment after a vertex\n"
                                         "-2.5e1 1000.5 0.125\n"
                                         "  0.5 0.5 -1e-3\n"
                                         "4 0 1 2 3\n"
                                         "3 0 1 4 255 0 0\n"
                                         "3 1 2 4 0.5 0.5 0.5 1\n");
    PolygonSoup s;
    REQUIRE(read_mesh(path, s));
    REQUIRE(s.num_vertices() == 5);
    CHECK(s.positions[2].x == 1.5f);
    CHECK(s.positions[2].y == 1.25f);
    CHECK(s.positions[3].x == -25.0f);
    CHECK(s.positions[3].y == 1000.5f);
    CHECK(s.positions[4].z == -1e-3f);
    REQUIRE(s.num_faces() == 3);
    CHECK(corners(s) == std::vector<uint32_t>{0, 1, 2, 3, 0, 1, 4, 1, 2, 4});
    CHECK(s.corner_uv.empty());
    CHECK(s.corner_nrm.empty());
}

TEST_CASE("OFF: counts on the keyword line, and no keyword at all", "[off]") {
    test::TempDir dir("off-forms");
    for (const char* text : {"OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "3 1 3\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                             "OFF\r\n3 1\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2"}) {
        INFO(text);
        const std::string path = write_bytes(dir, "t.off", text);
        PolygonSoup s;
        Status st = read_mesh(path, s);
        INFO(st.message());
        REQUIRE(st);
        CHECK(s.num_vertices() == 3);
        CHECK(corners(s) == std::vector<uint32_t>{0, 1, 2});
        CHECK(s.positions[1].x == 1.0f);
    }
}

TEST_CASE("OFF: COFF, NOFF and STOFF vertex fields", "[off]") {
    test::TempDir dir("off-fields");
    PolygonSoup s;
    const std::string coff = write_bytes(dir, "c.off", "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n");
    REQUIRE(read_mesh(coff, s));
    CHECK(s.positions[1].x == 1.0f);
    CHECK(s.normals.empty());

    const std::string noff = write_bytes(dir, "n.off", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 1 0\n0 1 0 1 0 0\n3 0 1 2\n");
    REQUIRE(read_mesh(noff, s));
    REQUIRE(s.normals.size() == 3);
    CHECK(s.normals[0].z == 1.0f);
    CHECK(s.normals[1].y == 1.0f);
    CHECK(std::vector<uint32_t>(s.corner_nrm.begin(), s.corner_nrm.end()) == std::vector<uint32_t>{0, 1, 2});

    // Colours with 3 or 4 parts before s t: the last two values of each line are the UV.
    const std::string stcoff = write_bytes(dir, "st.off",
                                           "STCOFF\n3 1 0\n0 0 0 1 0 0 1 0.25 0.5\n1 0 0 0 1 0 0.75 1\n0 1 0 0 0 1 1 0 1\n3 2 1 0\n");
    REQUIRE(read_mesh(stcoff, s));
    REQUIRE(s.uvs.size() == 3);
    CHECK(s.uvs[0].x == 0.25f);
    CHECK(s.uvs[0].y == 0.5f);
    CHECK(s.uvs[1].x == 0.75f);
    CHECK(s.uvs[1].y == 1.0f);
    CHECK(s.uvs[2].x == 0.0f);
    CHECK(std::vector<uint32_t>(s.corner_uv.begin(), s.corner_uv.end()) == std::vector<uint32_t>{2, 1, 0});
}

TEST_CASE("OFF: binary (big-endian, Geomview layout) with and without face colours", "[off]") {
    test::TempDir dir("off-bin");
    std::string b = "OFF BINARY\n";
    be32(b, 4), be32(b, 2), be32(b, 5);
    const float p[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5f}, {-0.25f, 1, 0}};
    for (auto& v : p) bef(b, v[0]), bef(b, v[1]), bef(b, v[2]);
    be32(b, 3), be32(b, 0), be32(b, 1), be32(b, 2), be32(b, 0);                          // no colour
    be32(b, 4), be32(b, 0), be32(b, 1), be32(b, 2), be32(b, 3), be32(b, 3);              // RGB
    bef(b, 1), bef(b, 0.5f), bef(b, 0);
    const std::string path = write_bytes(dir, "b.off", b);
    PolygonSoup s;
    Status st = read_mesh(path, s);
    INFO(st.message());
    REQUIRE(st);
    REQUIRE(s.num_vertices() == 4);
    CHECK(s.positions[2].z == 0.5f);
    CHECK(s.positions[3].x == -0.25f);
    CHECK(corners(s) == std::vector<uint32_t>{0, 1, 2, 0, 1, 2, 3});

    std::string nb = "NOFF BINARY\n";
    be32(nb, 3), be32(nb, 1), be32(nb, 0);
    for (int i = 0; i < 3; ++i) bef(nb, float(i)), bef(nb, 0), bef(nb, 0), bef(nb, 0), bef(nb, 0), bef(nb, 1);
    be32(nb, 3), be32(nb, 0), be32(nb, 1), be32(nb, 2), be32(nb, 0);
    const std::string npath = write_bytes(dir, "nb.off", nb);
    REQUIRE(read_mesh(npath, s));
    CHECK(s.positions[2].x == 2.0f);
    REQUIRE(s.normals.size() == 3);
    CHECK(s.normals[2].z == 1.0f);
}
