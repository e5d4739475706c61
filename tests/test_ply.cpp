// SPDX-License-Identifier: MIT
// PLY reader: ascii, binary little and big endian; float and double positions; list count and index
// types; properties and elements that must be skipped; per-vertex normals and UVs under their
// usual names; per-corner texcoord lists; edge elements; a large ASCII file read in parallel parts.
#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>

#include "mesh_io.h"
#include "ply.h"
#include "support.h"

using namespace qlod;

namespace {

enum class Enc { ascii, le, be };

const char* enc_name(Enc e) {
    return e == Enc::ascii ? "ascii" : e == Enc::le ? "binary_little_endian" : "binary_big_endian";
}

// Writes values of a named PLY type in one encoding.
struct PlyBytes {
    Enc enc;
    std::string out;
    bool first_on_line = true;

    template <class T>
    void raw(T v) {
        char b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));
        const bool host_le = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
        if ((enc == Enc::be) == host_le) std::reverse(b, b + sizeof(T));
        out.append(b, sizeof(T));
    }
    void value(std::string type, double v) {
        if (type == "uint8") type = "uchar";
        if (type == "int32") type = "int";
        if (enc == Enc::ascii) {
            std::ostringstream s;
            s.precision(17);
            if (!first_on_line) s << ' ';
            if (type == "float" || type == "double") s << v;
            else s << int64_t(v);
            out += s.str();
            first_on_line = false;
            return;
        }
        if (type == "char") raw(int8_t(v));
        else if (type == "uchar") raw(uint8_t(v));
        else if (type == "short") raw(int16_t(v));
        else if (type == "ushort") raw(uint16_t(v));
        else if (type == "int") raw(int32_t(v));
        else if (type == "uint") raw(uint32_t(v));
        else if (type == "float") raw(float(v));
        else if (type == "double") raw(double(v));
        else FAIL("bad type " << type);
    }
    void end_element() {
        if (enc == Enc::ascii) out += '\n';
        first_on_line = true;
    }
};

const std::vector<Vec3f> kPos = {{0, 0, 0}, {1, 0, 0}, {1.5f, 1.25f, 0}, {-2.5f, 1000.5f, 0.125f}, {0.5f, 0.5f, -1e-3f}};
const std::vector<std::vector<uint32_t>> kFaces = {{0, 1, 2, 3}, {0, 1, 4}, {1, 2, 4}, {0, 4, 3, 2, 1}};

// The test mesh with skipped properties and elements around the ones that are read.
std::string make_ply(Enc enc, const std::string& coord, const std::string& count, const std::string& index) {
    std::string h = "ply\nformat " + std::string(enc_name(enc)) + " 1.0\ncomment test\nobj_info skipped too\n";
    h += "element vertex 5\nproperty uchar red\nproperty " + coord + " x\nproperty short flags\nproperty " + coord +
         " y\nproperty " + coord + " z\nproperty list uchar float junk\nproperty double quality\n";
    h += "element material 2\nproperty float shininess\nproperty list int uchar name\n";
    h += "element face 4\nproperty uchar flags\nproperty list " + count + " " + index +
         " vertex_indices\nproperty list uchar float texjunk\n";
    h += "element extra 1\nproperty int value\nend_header\n";
    PlyBytes b{enc, {}};
    for (size_t i = 0; i < kPos.size(); ++i) {
        b.value("uchar", 200);
        b.value(coord, kPos[i].x);
        b.value("short", -7);
        b.value(coord, kPos[i].y);
        b.value(coord, kPos[i].z);
        b.value("uchar", double(i % 3));
        for (size_t k = 0; k < i % 3; ++k) b.value("float", 9.5);
        b.value("double", 0.25);
        b.end_element();
    }
    for (int m = 0; m < 2; ++m) {
        b.value("float", 3.5);
        b.value("int", 3);
        for (int k = 0; k < 3; ++k) b.value("uchar", 'a' + k);
        b.end_element();
    }
    for (const auto& f : kFaces) {
        b.value("uchar", 1);
        b.value(count, double(f.size()));
        for (uint32_t v : f) b.value(index, v);
        b.value("uchar", 2);
        b.value("float", -1);
        b.value("float", 1);
        b.end_element();
    }
    b.value("int", 42);
    b.end_element();
    return h + b.out;
}

std::string write_bytes(const test::TempDir& dir, const std::string& name, const std::string& bytes) {
    const std::string path = dir.file(name);
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

void check_test_mesh(const PolygonSoup& s) {
    REQUIRE(s.num_vertices() == kPos.size());
    for (size_t i = 0; i < kPos.size(); ++i) {
        CHECK(s.positions[i].x == kPos[i].x);
        CHECK(s.positions[i].y == kPos[i].y);
        CHECK(s.positions[i].z == kPos[i].z);
    }
    REQUIRE(s.num_faces() == kFaces.size());
    for (size_t f = 0; f < kFaces.size(); ++f)
        CHECK(std::vector<uint32_t>(s.face(f), s.face(f) + s.face_size(f)) == kFaces[f]);
    CHECK(s.corner_uv.empty());
    CHECK(s.corner_nrm.empty());
}

}  // namespace

TEST_CASE("PLY: all three encodings, float and double, every count and index type", "[ply]") {
    test::TempDir dir("ply-enc");
    const std::vector<std::pair<std::string, std::string>> lists = {
        {"uchar", "int"}, {"uchar", "uint"}, {"int", "int"}, {"uint", "uint"}, {"ushort", "ushort"}, {"char", "uchar"},
        {"uint8", "int32"}};
    int n = 0;
    for (Enc enc : {Enc::ascii, Enc::le, Enc::be})
        for (const char* coord : {"float", "double"})
            for (const auto& [count, index] : lists) {
                INFO(enc_name(enc) << " " << coord << " list " << count << " " << index);
                const std::string path = write_bytes(dir, "m" + std::to_string(n++) + ".ply", make_ply(enc, coord, count, index));
                PolygonSoup s;
                Status st = read_mesh(path, s);
                INFO(st.message());
                REQUIRE(st);
                check_test_mesh(s);
            }
}

TEST_CASE("PLY: per-vertex normals and UVs under each usual name", "[ply]") {
    test::TempDir dir("ply-attr");
    const std::vector<std::pair<std::string, std::string>> names = {
        {"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
    int n = 0;
    for (Enc enc : {Enc::ascii, Enc::le, Enc::be})
        for (const auto& [un, vn] : names) {
            INFO(enc_name(enc) << " " << un << " " << vn);
            std::string h = "ply\nformat " + std::string(enc_name(enc)) + " 1.0\nelement vertex 3\n";
            h += "property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
                 "property float nz\nproperty float " + un + "\nproperty float " + vn + "\n";
            h += "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
            PlyBytes b{enc, {}};
            for (int i = 0; i < 3; ++i) {
                const double x[8] = {double(i), 0, 0, 0, 0, 1, 0.25 * i, 1 - 0.25 * i};
                for (double v : x) b.value("float", v);
                b.end_element();
            }
            b.value("uchar", 3);
            for (int i = 0; i < 3; ++i) b.value("int", 2 - i);
            b.end_element();
            const std::string path = write_bytes(dir, "a" + std::to_string(n++) + ".ply", h + b.out);
            PolygonSoup s;
            REQUIRE(read_mesh(path, s));
            REQUIRE(s.num_faces() == 1);
            REQUIRE(s.normals.size() == 3);
            REQUIRE(s.uvs.size() == 3);
            CHECK(s.normals[2].z == 1.0f);
            CHECK(s.uvs[2].x == 0.5f);
            CHECK(s.uvs[2].y == 0.5f);
            CHECK(s.uvs[1].y == 0.75f);
            // Per-vertex attributes are indexed per corner by the corner's vertex.
            CHECK(std::vector<uint32_t>(s.corner_uv.begin(), s.corner_uv.end()) == std::vector<uint32_t>{2, 1, 0});
            CHECK(std::vector<uint32_t>(s.corner_nrm.begin(), s.corner_nrm.end()) == std::vector<uint32_t>{2, 1, 0});
        }
}

TEST_CASE("PLY: per-corner texcoord lists and edge elements", "[ply]") {
    test::TempDir dir("ply-tc");
    int n = 0;
    for (Enc enc : {Enc::ascii, Enc::le, Enc::be}) {
        INFO(enc_name(enc));
        std::string h = "ply\nformat " + std::string(enc_name(enc)) + " 1.0\nelement vertex 4\n";
        h += "property double x\nproperty double y\nproperty double z\n";
        h += "element face 2\nproperty list uchar uint vertex_indices\nproperty list uchar float texcoord\n";
        h += "element edge 2\nproperty int vertex1\nproperty int vertex2\nproperty uchar red\nend_header\n";
        PlyBytes b{enc, {}};
        for (int i = 0; i < 4; ++i) {
            b.value("double", i), b.value("double", i * i), b.value("double", -i);
            b.end_element();
        }
        const uint32_t f[2][3] = {{0, 1, 2}, {0, 2, 3}};
        for (int k = 0; k < 2; ++k) {
            b.value("uchar", 3);
            for (uint32_t v : f[k]) b.value("uint", v);
            b.value("uchar", 6);
            for (int c = 0; c < 3; ++c) b.value("float", 0.125 * (k * 3 + c)), b.value("float", 1);
            b.end_element();
        }
        b.value("int", 0), b.value("int", 2), b.value("uchar", 255), b.end_element();
        b.value("int", 3), b.value("int", 1), b.value("uchar", 255), b.end_element();
        const std::string path = write_bytes(dir, "t" + std::to_string(n++) + ".ply", h + b.out);
        PolygonSoup s;
        Status st = read_mesh(path, s);
        INFO(st.message());
        REQUIRE(st);
        CHECK(s.positions[3].y == 9.0f);
        CHECK(s.positions[3].z == -3.0f);
        REQUIRE(s.num_faces() == 2);
        REQUIRE(s.uvs.size() == 6);
        REQUIRE(s.corner_uv.size() == 6);
        for (uint32_t c = 0; c < 6; ++c) {
            CHECK(s.corner_uv[c] == c);
            CHECK(s.uvs[c].x == 0.125f * c);
        }
        CHECK(s.feature_edges == std::vector<uint32_t>{0, 2, 3, 1});
    }
}

TEST_CASE("PLY: CRLF header and body, no face element, blank trailing lines", "[ply]") {
    test::TempDir dir("ply-crlf");
    const std::string path = write_bytes(dir, "crlf.ply",
                                         "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\n"
                                         "property float y\r\nproperty float z\r\nelement face 1\r\n"
                                         "property list uchar int vertex_index\r\nend_header\r\n"
                                         "0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n\r\n\r\n");
    PolygonSoup s;
    REQUIRE(read_mesh(path, s));
    CHECK(s.num_faces() == 1);
    CHECK(s.positions[1].x == 1.0f);

    const std::string points = write_bytes(dir, "points.ply",
                                           "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                                           "property float y\nproperty float z\nend_header\n1 2 3\n4 5 6");
    ReadSettings settings;
    settings.allow_no_faces = true;
    REQUIRE(read_mesh(points, s, settings));
    CHECK(s.num_vertices() == 2);
    CHECK(s.positions[1].z == 6.0f);
    CHECK(s.num_faces() == 0);
}

TEST_CASE("PLY: a large ASCII file parsed in parallel parts comes out in file order", "[ply]") {
    test::TempDir dir("ply-big");
    const std::string path = dir.file("big.ply");
    const uint32_t nv = 250000, nf = 400000;  // ~ 13 MB: several blocks, several parts each
    {
        std::ofstream o(path, std::ios::binary);
        o << "ply\nformat ascii 1.0\nelement vertex " << nv << "\nproperty float x\nproperty float y\n"
          << "property float z\nelement face " << nf << "\nproperty list uchar int vertex_indices\nend_header\n";
        for (uint32_t i = 0; i < nv; ++i) o << i << " " << i % 1000 << ".5 -" << i / 7 << "\n";
        for (uint32_t f = 0; f < nf; ++f) {
            const uint32_t a = f % (nv - 3);
            if (f % 3 == 0) o << "4 " << a << " " << a + 1 << " " << a + 2 << " " << a + 3 << "\n";
            else o << "3 " << a + 2 << " " << a << " " << a + 1 << "\n";
        }
    }
    PolygonSoup s;
    REQUIRE(read_mesh(path, s));
    REQUIRE(s.num_vertices() == nv);
    REQUIRE(s.num_faces() == nf);
    bool ok = true;
    for (uint32_t i = 0; i < nv && ok; ++i)
        ok = s.positions[i].x == float(i) && s.positions[i].y == float(i % 1000) + 0.5f && s.positions[i].z == -float(i / 7);
    CHECK(ok);
    for (uint32_t f = 0; f < nf && ok; ++f) {
        const uint32_t a = f % (nv - 3);
        const uint32_t* c = s.face(f);
        if (f % 3 == 0) ok = s.face_size(f) == 4 && c[0] == a && c[1] == a + 1 && c[2] == a + 2 && c[3] == a + 3;
        else ok = s.face_size(f) == 3 && c[0] == a + 2 && c[1] == a && c[2] == a + 1;
        if (!ok) INFO("face " << f);
    }
    CHECK(ok);
}
