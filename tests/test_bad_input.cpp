// SPDX-License-Identifier: MIT
// Bad input: every case gives one Status line "PATH:LINE: problem" (text) or "PATH: byte N:
// problem" (binary) of the right kind, leaves the soup empty, and never crashes; a failed write
// leaves no file behind and does not touch the file that was there.
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <limits>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "mesh_io.h"
#include "support.h"

using namespace qlod;
using Catch::Contains;

namespace {

std::string write_bytes(const test::TempDir& dir, const std::string& name, const std::string& bytes) {
    const std::string path = dir.file(name);
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

// Reads path and checks the error: its kind, that "PATH<where>" and what are in the one-line message.
void expect_error(const std::string& path, const std::string& where, const std::string& what,
                  ErrorKind kind = ErrorKind::bad_input) {
    PolygonSoup s;
    s.positions.push_back({1, 2, 3});  // must be cleared
    Status st = read_mesh(path, s);
    INFO("message: " << st.message());
    REQUIRE_FALSE(st);
    CHECK(st.kind() == kind);
    CHECK_THAT(st.message(), Contains(path + where));
    CHECK_THAT(st.message(), Contains(what));
    CHECK(st.message().find('\n') == std::string::npos);
    CHECK(s.num_vertices() == 0);
    CHECK(s.num_faces() == 0);
}

void expect_bad(const std::string& name, const std::string& bytes, const std::string& where, const std::string& what) {
    test::TempDir dir("bad");
    expect_error(write_bytes(dir, name, bytes), where, what);
}

const std::string kTri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

// Little/big-endian binary bodies.
struct Bin {
    bool be = false;
    std::string b;
    template <class T>
    Bin& put(T v) {
        char c[sizeof(T)];
        std::memcpy(c, &v, sizeof(T));
        if (be == (__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__)) std::reverse(c, c + sizeof(T));
        b.append(c, sizeof(T));
        return *this;
    }
};

const std::string kPlyBinHeader =
    "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

Bin three_vertices(bool be = false) {
    Bin b{be, {}};
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    for (float f : p) b.put(f);
    return b;
}

std::string ascii_ply(const std::string& body, int nv = 3, int nf = 1) {
    return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(nv) +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(nf) +
           "\nproperty list uchar int vertex_indices\nend_header\n" + body;
}
// ascii_ply's header has 9 lines, so the first body line is line 10.

}  // namespace

// ---- OBJ ----

TEST_CASE("bad input: OBJ face index beyond the vertex count", "[bad_input]") {
    expect_bad("a.obj", kTri + "f 1 2 9\n", ":4:", "vertex index 9 is out of range (the file has 3 vertices)");
}
TEST_CASE("bad input: OBJ zero index", "[bad_input]") {
    expect_bad("a.obj", kTri + "f 0 1 2\n", ":4:", "vertex index 0 is invalid");
}
TEST_CASE("bad input: OBJ negative index reaching before the first vertex", "[bad_input]") {
    expect_bad("a.obj", kTri + "f -4 -1 -2\n", ":4:", "relative vertex index -4 points before the first vertex");
}
TEST_CASE("bad input: OBJ texture index out of range", "[bad_input]") {
    expect_bad("a.obj", kTri + "vt 0 0\nf 1/1 2/1 3/3\n", ":5:", "texture index 3 is out of range");
}
TEST_CASE("bad input: OBJ normal index zero", "[bad_input]") {
    expect_bad("a.obj", kTri + "vn 0 0 1\nf 1//1 2//0 3//1\n", ":5:", "normal index 0 is invalid");
}
TEST_CASE("bad input: OBJ NaN coordinate", "[bad_input]") {
    expect_bad("a.obj", "v 0 0 0\nv nan 0 0\n", ":2:", "value 'nan' is not a finite number");
}
TEST_CASE("bad input: OBJ coordinate overflowing float", "[bad_input]") {
    expect_bad("a.obj", "v 0 0 1e39\n", ":1:", "value '1e39' is not a finite number");
}
TEST_CASE("bad input: OBJ infinite coordinate", "[bad_input]") {
    expect_bad("a.obj", "v 0 -inf 0\n", ":1:", "not a finite number");
}
TEST_CASE("bad input: OBJ face with two vertices", "[bad_input]") {
    expect_bad("a.obj", kTri + "f 1 2\n", ":4:", "face has 2 vertices; at least 3 are needed");
}
TEST_CASE("bad input: OBJ line statement with one vertex", "[bad_input]") {
    expect_bad("a.obj", kTri + "f 1 2 3\nl 2\n", ":5:", "line has 1 vertex; at least 2 are needed");
}
TEST_CASE("bad input: OBJ garbage text", "[bad_input]") {
    expect_bad("a.obj", "hello world\n", ":1:", "unknown statement 'hello'");
}
TEST_CASE("bad input: OBJ binary junk", "[bad_input]") {
    std::string junk("\x7f" "ELF\x02\x01\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x03\x00\x3e\x00", 20);
    expect_bad("a.obj", junk, ":1:", "unknown statement '\\x7fELF\\x02\\x01\\x01\\x00");
}
TEST_CASE("bad input: OBJ malformed number", "[bad_input]") {
    expect_bad("a.obj", "v 1.0 abc 3\n", ":1:", "vertex: expected a number, found 'abc'");
}
TEST_CASE("bad input: OBJ malformed face corner", "[bad_input]") {
    expect_bad("a.obj", kTri + "f 1/2/3/4 2 3\n", ":4:", "malformed vertex reference '1/2/3/4'");
}
TEST_CASE("bad input: OBJ truncated inside a face", "[bad_input]") {
    expect_bad("a.obj", kTri + "f 1 2", ":4:", "face has 2 vertices");
}
TEST_CASE("bad input: OBJ truncated inside a vertex", "[bad_input]") {
    expect_bad("a.obj", "v 0 0 0\nv 1 0", ":2:", "expected a number, found end of line");
}
TEST_CASE("bad input: OBJ too many values on a normal", "[bad_input]") {
    expect_bad("a.obj", kTri + "vn 0 0 1 5\n", ":4:", "normal: unexpected '5'");
}
TEST_CASE("bad input: OBJ with comments only has no faces", "[bad_input]") {
    expect_bad("a.obj", "# nothing\n# here\n", ": the file holds no faces", "no faces");
}

// ---- generic ----

TEST_CASE("bad input: empty file", "[bad_input]") {
    for (const char* name : {"e.obj", "e.ply", "e.off", "e.glb"}) expect_bad(name, "", ": byte 0:", "file is empty");
}
TEST_CASE("bad input: unknown extension", "[bad_input]") {
    expect_bad("mesh.stl", "solid x\n", ": unknown mesh file extension '.stl'", "expected .obj, .ply, .off, .gltf or .glb");
    expect_bad("mesh", "v 0 0 0\n", ": unknown mesh file extension ''", "expected .obj");
}
TEST_CASE("bad input: a directory", "[bad_input]") {
    test::TempDir dir("bad-dir");
    std::filesystem::create_directory(dir.file("sub.obj"));
    expect_error(dir.file("sub.obj"), ": is a directory", "not a mesh file", ErrorKind::io);
}
TEST_CASE("bad input: a missing file", "[bad_input]") {
    test::TempDir dir("bad-missing");
    expect_error(dir.file("none.ply"), ": cannot open", "No such file", ErrorKind::io);
}
TEST_CASE("bad input: an unreadable file", "[bad_input]") {
    test::TempDir dir("bad-perm");
    const std::string path = write_bytes(dir, "locked.obj", kTri + "f 1 2 3\n");
    ::chmod(path.c_str(), 0);
    if (::access(path.c_str(), R_OK) == 0) {
        WARN("skipped: running as a user that can read mode-000 files (root)");
        return;
    }
    expect_error(path, ": cannot open", "Permission denied", ErrorKind::io);
}

TEST_CASE("bad input: a FIFO or device instead of a file", "[bad_input]") {
    test::TempDir dir("bad-fifo");
    const std::string fifo = dir.file("pipe.obj");
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    expect_error(fifo, ": not a regular file", "regular", ErrorKind::io);
}

// Every prefix of a valid file either reads (a shorter valid OBJ) or fails as bad input naming the
// file; formats with counts fail for every proper prefix. Also single flipped bytes: no crash.
TEST_CASE("bad input: every truncation and byte flip of small valid files", "[bad_input]") {
    test::TempDir dir("bad-trunc");
    std::string bin_ply = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    bin_ply += three_vertices(true).put(uint8_t(3)).put(int32_t(0)).put(int32_t(1)).put(int32_t(2)).b;
    std::string bin_off = "OFF BINARY\n";
    for (uint32_t v : {3u, 1u, 0u, 0u, 0u, 0u, 0x3f800000u, 0u, 0u, 0u, 0x3f800000u, 0u, 3u, 0u, 1u, 2u, 0u})
        for (int sh = 24; sh >= 0; sh -= 8) bin_off += char((v >> sh) & 0xff);
    struct Sample {
        const char* name;
        std::string bytes;
        bool counted;  // every proper prefix must fail
    };
    const Sample samples[] = {
        {"t.obj", kTri + "vt 0 0\nvn 0 0 1\nusemtl m\nf 1/1/1 2/1/1 3/1/1\nl 1 2\n", false},
        {"t.ply", ascii_ply("0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), true},
        {"b.ply", bin_ply, true},
        {"t.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", true},
        {"b.off", bin_off, true},
    };
    for (const Sample& sm : samples) {
        INFO(sm.name);
        const std::string path = dir.file(sm.name);
        PolygonSoup s;
        {
            std::ofstream(path, std::ios::binary) << sm.bytes;
            Status st = read_mesh(path, s);
            INFO(st.message());
            REQUIRE(st);  // the whole file is valid
        }
        for (size_t n = 0; n + 1 < sm.bytes.size(); ++n) {
            std::ofstream(path, std::ios::binary | std::ios::trunc) << sm.bytes.substr(0, n);
            Status st = read_mesh(path, s);
            INFO("prefix of " << n << " bytes: " << st.message());
            if (sm.counted) REQUIRE_FALSE(st);
            if (!st) {
                REQUIRE(st.kind() == ErrorKind::bad_input);
                REQUIRE(st.message().rfind(path + ":", 0) == 0);
            }
        }
        for (size_t i = 0; i < sm.bytes.size(); ++i)
            for (unsigned char x : {0x01, 0x20, 0x80, 0xff}) {
                std::string b = sm.bytes;
                b[i] = char(b[i] ^ x);
                std::ofstream(path, std::ios::binary | std::ios::trunc) << b;
                Status st = read_mesh(path, s);
                if (!st) REQUIRE(st.message().rfind(path + ":", 0) == 0);
            }
    }
}

// ---- PLY ----

TEST_CASE("bad input: PLY without the magic line", "[bad_input]") {
    expect_bad("a.ply", "plx\nformat ascii 1.0\n", ":1:", "not a PLY file");
}
TEST_CASE("bad input: PLY unknown format", "[bad_input]") {
    expect_bad("a.ply", "ply\nformat ascii_big 1.0\nend_header\n", ":2:", "unknown format 'ascii_big'");
}
TEST_CASE("bad input: PLY truncated inside the header", "[bad_input]") {
    expect_bad("a.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", ":5:",
               "file ends inside the header");
}
TEST_CASE("bad input: PLY unknown property type", "[bad_input]") {
    expect_bad("a.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty flt x\nend_header\n", ":4:",
               "unknown property type 'flt'");
}
TEST_CASE("bad input: PLY vertex without x", "[bad_input]") {
    expect_bad("a.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nproperty float z\nend_header\n1 2\n",
               ":3:", "vertex element has no property 'x'");
}
TEST_CASE("bad input: PLY huge declared count is refused before allocating", "[bad_input]") {
    expect_bad("a.ply",
               "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
               "property float z\nend_header\n" + std::string(24, '\0'),
               ":3:", "declares 4000000000 vertex elements (at least 12 bytes each) but only 24 bytes follow");
}
TEST_CASE("bad input: PLY ascii ends before the declared vertices", "[bad_input]") {
    expect_bad("a.ply", ascii_ply("0.0000 0.0000 0.0000\n1.0000 0.0000 0.0000\n", 3, 0), ":12:",
               "file ends after 2 of 3 vertex elements");
}
TEST_CASE("bad input: PLY ascii with more vertices than declared", "[bad_input]") {
    expect_bad("a.ply", ascii_ply("0 0 0\n1 0 0\n0 1 0\n0.5 0.5 0\n3 0 1 2\n"), ":13:",
               "face 0: expected a list length for 'vertex_indices', found '0.5'");
}
TEST_CASE("bad input: PLY ascii with more faces than declared", "[bad_input]") {
    expect_bad("a.ply", ascii_ply("0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 2 1 0\n"), ":14:",
               "unexpected '3' after the last element the header declares (3 vertex, 1 face)");
}
TEST_CASE("bad input: PLY ascii line with fewer values than properties", "[bad_input]") {
    expect_bad("a.ply", ascii_ply("0 0 0\n1 0\n0 1 0\n3 0 1 2\n"), ":11:",
               "vertex 1: missing value for property 'z'");
}
TEST_CASE("bad input: PLY ascii face index out of range", "[bad_input]") {
    expect_bad("a.ply", ascii_ply("0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"), ":13:",
               "face 0: vertex index 7 is out of range (3 vertices)");
}
TEST_CASE("bad input: PLY ascii negative face index", "[bad_input]") {
    expect_bad("a.ply", ascii_ply("0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"), ":13:", "vertex index -1 is out of range");
}
TEST_CASE("bad input: PLY ascii face with two vertices", "[bad_input]") {
    expect_bad("a.ply", ascii_ply("0 0 0\n1 0 0\n0 1 0\n2 0 1\n"), ":13:", "face has 2 vertices; at least 3 are needed");
}
TEST_CASE("bad input: PLY ascii NaN coordinate", "[bad_input]") {
    expect_bad("a.ply", ascii_ply("0 0 0\n1 NaN 0\n0 1 0\n3 0 1 2\n"), ":11:",
               "vertex 1: property 'y' value 'NaN' is not a finite number");
}
TEST_CASE("bad input: PLY ascii list length beyond its count type", "[bad_input]") {
    std::string face = "300";
    for (int i = 0; i < 300; ++i) face += " 0";
    expect_bad("a.ply", ascii_ply("0 0 0\n1 0 0\n0 1 0\n" + face + "\n"), ":13:",
               "list length 300 does not fit its declared type uchar");
}
TEST_CASE("bad input: PLY ascii garbage in the body", "[bad_input]") {
    expect_bad("a.ply", ascii_ply("0 0 0\n1 0 0\n\x01\x02\x03 junk\n3 0 1 2\n"), ":12:",
               "vertex 2: expected a number for property 'x', found '\\x01\\x02\\x03'");
}
TEST_CASE("bad input: PLY binary truncated inside the vertices", "[bad_input]") {
    // Fixed-size elements that do not fit are caught by the size check, at the element's header line.
    Bin b = three_vertices();
    b.b.resize(12 + 6);
    expect_bad("a.ply", kPlyBinHeader + b.b, ":3:",
               "declares 3 vertex elements (at least 12 bytes each) but only 18 bytes follow the header");
}
TEST_CASE("bad input: PLY binary truncated inside a face list", "[bad_input]") {
    Bin b = three_vertices();
    b.put(uint8_t(3)).put(int32_t(0)).put(int32_t(1));
    expect_bad("a.ply", kPlyBinHeader + b.b, ": byte " + std::to_string(kPlyBinHeader.size() + 36) + ":",
               "face 0: list 'vertex_indices' of 3 entries runs past the end of the file");
}
TEST_CASE("bad input: PLY binary face index out of range", "[bad_input]") {
    Bin b = three_vertices();
    b.put(uint8_t(3)).put(int32_t(0)).put(int32_t(5)).put(int32_t(1));
    expect_bad("a.ply", kPlyBinHeader + b.b, ": byte " + std::to_string(kPlyBinHeader.size() + 36) + ":",
               "face 0: vertex index 5 is out of range (3 vertices)");
}
TEST_CASE("bad input: PLY binary NaN coordinate", "[bad_input]") {
    Bin b{false, {}};
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float p[9] = {0, 0, 0, nan, 0, 0, 0, 1, 0};
    for (float f : p) b.put(f);
    b.put(uint8_t(3)).put(int32_t(0)).put(int32_t(1)).put(int32_t(2));
    expect_bad("a.ply", kPlyBinHeader + b.b, ": byte " + std::to_string(kPlyBinHeader.size() + 12) + ":",
               "vertex 1: property 'x' is not a finite float");
}
TEST_CASE("bad input: PLY binary double out of float range", "[bad_input]") {
    const std::string h =
        "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
        "property double z\nend_header\n";
    Bin b{true, {}};
    b.put(0.0).put(1e300).put(0.0);
    expect_bad("a.ply", h + b.b, ": byte " + std::to_string(h.size()) + ":", "vertex 0: property 'y' is not a finite float");
}
TEST_CASE("bad input: PLY binary data after the last element", "[bad_input]") {
    Bin b = three_vertices();
    b.put(uint8_t(3)).put(int32_t(0)).put(int32_t(1)).put(int32_t(2));
    expect_bad("a.ply", kPlyBinHeader + b.b + "garbage", ": byte " + std::to_string(kPlyBinHeader.size() + 49) + ":",
               "7 bytes of data after the last element the header declares");
}
TEST_CASE("bad input: PLY binary big-endian face with two vertices", "[bad_input]") {
    std::string h = kPlyBinHeader;
    h.replace(h.find("little"), 6, "big");
    Bin b = three_vertices(true);
    b.put(uint8_t(2)).put(int32_t(0)).put(int32_t(1));
    expect_bad("a.ply", h + b.b, ": byte " + std::to_string(h.size() + 36) + ":", "face 0: face has 2 vertices");
}
TEST_CASE("bad input: PLY binary list length larger than the file", "[bad_input]") {
    std::string h = kPlyBinHeader;
    h.replace(h.find("uchar int"), 9, "uint int");
    Bin b = three_vertices();
    b.put(uint32_t(1000000000)).put(int32_t(0)).put(int32_t(1)).put(int32_t(2));
    expect_bad("a.ply", h + b.b, ": byte " + std::to_string(h.size() + 36) + ":",
               "list 'vertex_indices' of 1000000000 entries runs past the end of the file");
}

// ---- OFF ----

TEST_CASE("bad input: OFF ends before the declared vertices", "[bad_input]") {
    expect_bad("a.off", "OFF\n4 1 0\n0.000000 0.000000 0.000000\n1.000000 0.000000 0.000000\n0.000000 1.000000 0.000000\n",
               ":6:", "file ends after 3 of 4 vertices");
}
TEST_CASE("bad input: OFF huge declared counts", "[bad_input]") {
    expect_bad("a.off", "OFF\n4000000000 1 0\n0 0 0\n", ":2:", "declares 4000000000 vertices and 1 faces but only 6 bytes follow");
}
TEST_CASE("bad input: OFF face index out of range", "[bad_input]") {
    expect_bad("a.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", ":6:", "face 0: vertex index 5 is out of range (3 vertices)");
}
TEST_CASE("bad input: OFF face with two vertices", "[bad_input]") {
    expect_bad("a.off", "OFF\n3 1 0\n0.0 0 0\n1 0 0\n0 1 0\n2 0 1\n", ":6:", "face 0 has 2 vertices; at least 3 are needed");
}
TEST_CASE("bad input: OFF more faces than declared", "[bad_input]") {
    expect_bad("a.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 2 1 0\n", ":7:",
               "unexpected '3' after the last face (the header declares 3 vertices and 1 faces)");
}
TEST_CASE("bad input: OFF infinite coordinate", "[bad_input]") {
    expect_bad("a.off", "OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n", ":4:", "vertex 1: value 'inf' is not a finite number");
}
TEST_CASE("bad input: OFF wrong keyword", "[bad_input]") {
    expect_bad("a.off", "OFX\n3 1 0\n", ":1:", "not an OFF file: expected the keyword OFF, found 'OFX'");
}
TEST_CASE("bad input: OFF of another dimension", "[bad_input]") {
    expect_bad("a.off", "4OFF\n3 1 0\n", ":1:", "only 3-dimensional OFF is supported");
}
TEST_CASE("bad input: OFF garbage in a face line", "[bad_input]") {
    expect_bad("a.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 red\n", ":6:", "face 0: unexpected 'red'");
}
TEST_CASE("bad input: binary OFF truncated", "[bad_input]") {
    std::string b = "OFF BINARY\n";
    auto be32 = [&](uint32_t v) {
        for (int s = 24; s >= 0; s -= 8) b += char((v >> s) & 0xff);
    };
    be32(3), be32(2), be32(0);
    for (int i = 0; i < 9; ++i) be32(0);        // three vertices at the origin
    be32(3), be32(0), be32(1), be32(2), be32(0);  // face 0
    be32(100), be32(0), be32(1), be32(2), be32(0);  // face 1 claims 100 vertices
    expect_bad("a.off", b, ": byte 79:", "face 1 of 2 is cut off by the end of the file");
}
TEST_CASE("bad input: binary OFF counts larger than the file", "[bad_input]") {
    std::string b = "OFF BINARY\n";
    b += std::string("\x00\x00\x00\x03\x00\x00\x00\x01\x00\x00\x00\x00", 12);
    b += std::string(24, '\0');
    expect_bad("a.off", b, ": byte 11:", "declares 3 vertices and 1 faces but only 24 bytes follow");
}

// ---- writers ----

namespace {

PolygonSoup one_quad() {
    PolygonSoup s;
    s.positions.push_back({0, 0, 0});
    s.positions.push_back({1, 0, 0});
    s.positions.push_back({1, 1, 0});
    s.positions.push_back({0, 1, 0});
    const uint32_t q[4] = {0, 1, 2, 3};
    s.add_face(q, 4);
    return s;
}

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

size_t files_in(const std::string& dir) {
    size_t n = 0;
    for (auto& e : std::filesystem::directory_iterator(dir)) (void)e, ++n;
    return n;
}

}  // namespace

TEST_CASE("bad output: a directory that does not exist", "[bad_input][write]") {
    test::TempDir dir("wr-nodir");
    const std::string path = dir.file("missing/out.obj");
    Status st = write_mesh(path, one_quad());
    REQUIRE_FALSE(st);
    CHECK(st.kind() == ErrorKind::io);
    CHECK_THAT(st.message(), Contains(path + ": cannot create a file in"));
    CHECK_FALSE(std::filesystem::exists(path));
    CHECK(files_in(dir.path.string()) == 0);
}

TEST_CASE("bad output: unknown extension", "[bad_input][write]") {
    test::TempDir dir("wr-ext");
    Status st = write_mesh(dir.file("out.stl"), one_quad());
    CHECK(st.kind() == ErrorKind::usage);
    CHECK_THAT(st.message(), Contains("out.stl: cannot write meshes with extension '.stl'"));
    CHECK(files_in(dir.path.string()) == 0);
}

TEST_CASE("bad output: a soup with an index out of range leaves the old file alone", "[bad_input][write]") {
    test::TempDir dir("wr-bad");
    for (const char* name : {"old.obj", "old.ply"}) {
        const std::string path = write_bytes(dir, name, "previous contents\n");
        PolygonSoup s = one_quad();
        s.corner_vert[2] = 9;
        Status st = write_mesh(path, s);
        REQUIRE_FALSE(st);
        CHECK(st.kind() == ErrorKind::internal);
        CHECK_THAT(st.message(), Contains(path + ": cannot write: corner 2 refers to vertex 9 of 4"));
        CHECK(slurp(path) == "previous contents\n");
    }
    CHECK(files_in(dir.path.string()) == 2);
}

TEST_CASE("bad output: the disk fills up mid-write (file size limit)", "[bad_input][write]") {
    test::TempDir dir("wr-full");
    PolygonSoup big;
    for (uint32_t i = 0; i < 200000; ++i) big.positions.push_back({float(i), 0.5f, -float(i)});
    for (uint32_t i = 0; i + 2 < 200000; ++i) {
        const uint32_t t[3] = {i, i + 1, i + 2};
        big.add_face(t, 3);
    }
    for (const char* name : {"full.obj", "full.ply"}) {
        const std::string path = write_bytes(dir, name, "previous contents\n");
        // RLIMIT_FSIZE makes write(2) fail with EFBIG past 64 KiB, as a full disk fails with ENOSPC.
        struct rlimit old {};
        REQUIRE(::getrlimit(RLIMIT_FSIZE, &old) == 0);
        auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
        struct rlimit lim = old;
        lim.rlim_cur = 64 << 10;
        REQUIRE(::setrlimit(RLIMIT_FSIZE, &lim) == 0);
        Status st = write_mesh(path, big);
        ::setrlimit(RLIMIT_FSIZE, &old);
        std::signal(SIGXFSZ, old_handler);
        INFO(st.message());
        REQUIRE_FALSE(st);
        CHECK(st.kind() == ErrorKind::io);
        CHECK_THAT(st.message(), Contains(path + ": cannot write: File too large"));
        CHECK(slurp(path) == "previous contents\n");
    }
    CHECK(files_in(dir.path.string()) == 2);  // the two old files, no temporaries
}
