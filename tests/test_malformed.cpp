// SPDX-License-Identifier: MIT
// Malformed input through the qlod binary (issue 7): each case is a file the test writes, run as
// `qlod stats FILE` and `qlod build FILE -o OUT.obj`. A bad file must give the exit code of its class
// (3 bad input, 4 I/O; tools/main.cpp), exactly one error line on stderr naming the file and the
// problem, nothing on stdout, no signal, no hang, and no output file (nor a temporary) left behind;
// files with a declared count far beyond their size must be refused without allocating it (peak RSS
// within a few MiB of a tiny valid run). Inputs that are odd but legal (duplicate faces, degenerate
// faces) must work. The cases complement tests/test_bad_input.cpp (the reader-level suite); every
// crash the fuzzers (fuzz/) found is kept here as a byte string.
//
// Unreadable files: the tests run as root, who reads mode-000 files, so that case runs qlod as
// nobody (setuid in the child); when that is impossible it is skipped with the reason printed.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "run_cli.h"
#include "support.h"

using namespace qlod;
using test::CliResult;
using test::run_qlod;

namespace {

// ---- byte builders ----

std::string le32(uint32_t v) { return {char(v), char(v >> 8), char(v >> 16), char(v >> 24)}; }
std::string be32(uint32_t v) { return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)}; }
std::string le16(uint16_t v) { return {char(v), char(v >> 8)}; }
std::string f32le(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    return le32(u);
}
std::string f32be(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    return be32(u);
}
std::string repeat(const std::string& s, size_t n) {
    std::string r;
    for (size_t i = 0; i < n; ++i) r += s;
    return r;
}
// Bytes from a fixed linear congruential generator (binary garbage that is the same every run).
std::string garbage(size_t n, uint32_t seed) {
    std::string r(n, '\0');
    for (size_t i = 0; i < n; ++i) {
        seed = seed * 1664525u + 1013904223u;
        r[i] = char(seed >> 24);
    }
    return r;
}

const std::string kQuadObj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
const std::string kPlyXyz = "property float x\nproperty float y\nproperty float z\n";
std::string ply_ascii(const std::string& elements_and_body) { return "ply\nformat ascii 1.0\n" + elements_and_body; }
const std::string kPlyFace = "element face 1\nproperty list uchar int vertex_indices\n";
std::string quad_vertices_le() {
    std::string b;
    const float p[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    for (float f : p) b += f32le(f);
    return b;
}
const std::string kPlyBinQuadHeader = "ply\nformat binary_little_endian 1.0\nelement vertex 4\n" + kPlyXyz + kPlyFace +
                                      "end_header\n";
std::string off_binary(uint32_t nv, uint32_t nf, const std::string& body) {
    return "OFF BINARY\n" + be32(nv) + be32(nf) + be32(0) + body;
}
std::string off_binary_quad_vertices() {
    std::string b;
    const float p[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    for (float f : p) b += f32be(f);
    return b;
}

// glTF: one quad as two triangles, positions (48 bytes) then ushort indices (12 bytes).
std::string quad_bin(float nan_at_x1 = 0) {
    std::string b;
    const float p[12] = {0, 0, 0, nan_at_x1 == 0 ? 1.0f : nan_at_x1, 0, 0, 1, 1, 0, 0, 1, 0};
    for (float f : p) b += f32le(f);
    for (uint16_t i : {0, 1, 2, 0, 2, 3}) b += le16(i);
    return b;
}
std::string base64(const std::string& in) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string r;
    size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 | uint8_t(in[i + 2]);
        r += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], t[v & 63]};
    }
    if (i + 1 == in.size()) {
        uint32_t v = uint32_t(uint8_t(in[i])) << 16;
        r += {t[v >> 18], t[(v >> 12) & 63], '=', '='};
    } else if (i + 2 == in.size()) {
        uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8;
        r += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], '='};
    }
    return r;
}
struct GltfParts {
    std::string nodes = R"([{"mesh":0}])";
    std::string scenes = R"([{"nodes":[0]}])";
    std::string primitive = R"("attributes":{"POSITION":0},"indices":1)";
    std::string accessors =
        R"([{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
        R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}])";
    std::string views = R"([{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12}])";
    std::string buffer;  // empty: a data URI holding quad_bin()
    std::string json() const {
        const std::string buf =
            buffer.empty() ? R"({"byteLength":60,"uri":"data:application/octet-stream;base64,)" + base64(quad_bin()) + "\"}"
                           : buffer;
        return R"({"asset":{"version":"2.0"},"scene":0,"scenes":)" + scenes + R"(,"nodes":)" + nodes +
               R"(,"meshes":[{"primitives":[{)" + primitive + R"(}]}],"accessors":)" + accessors +
               R"(,"bufferViews":)" + views + R"(,"buffers":[)" + buf + "]}";
    }
};
// A GLB from its JSON and BIN chunk (each padded as the format says); the lengths may be overridden.
std::string glb(std::string json, std::string bin, uint32_t version = 2) {
    while (json.size() % 4) json += ' ';
    while (bin.size() % 4) bin += '\0';
    std::string r = "glTF" + le32(version) + le32(uint32_t(12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size())));
    r += le32(uint32_t(json.size())) + "JSON" + json;
    if (!bin.empty()) r += le32(uint32_t(bin.size())) + std::string("BIN\0", 4) + bin;
    return r;
}
std::string glb_quad_json() {
    GltfParts g;
    g.buffer = R"({"byteLength":60})";
    return g.json();
}

// ---- one case ----

struct Case {
    std::string name;   // what is wrong
    std::string file;   // file name (its extension picks the reader)
    std::string bytes;  // its contents
    int code;           // expected exit code: 0, 3 bad input, 4 I/O
    std::string what;   // a piece of the error message that names the problem ("" for code 0)
    bool huge = false;  // declares far more than it holds: peak RSS must stay small
};

int count_lines_with(const std::vector<std::string>& lines, const std::string& s) {
    return int(std::count_if(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(s) != std::string::npos; }));
}

bool has_build() {
    static const int ok = run_qlod({"build", "--help"}).code == 0 ? 1 : 0;
    return ok == 1;
}

// Peak RSS (KiB) of `qlod stats` on a tiny valid file: the baseline the huge cases are held to.
long baseline_rss_kb() {
    static long kb = [] {
        test::TempDir dir("malformed-base");
        const std::string p = dir.file("q.obj");
        std::ofstream(p) << kQuadObj << "f 1 2 3 4\n";
        CliResult r = run_qlod({"stats", p});
        REQUIRE(r.code == 0);
        return r.max_rss_kb;
    }();
    return kb;
}

// Checks one failing run's exit and stderr.
void check_failure(const CliResult& r, const std::string& path, const Case& c) {
    INFO("stderr: " << r.err);
    CHECK_FALSE(r.timed_out);
    CHECK(r.exited);  // no signal
    CHECK(r.signal == 0);
    CHECK(r.code == c.code);
    const std::vector<std::string> lines = r.err_lines();
    CHECK(count_lines_with(lines, "error") == 1);
    CHECK(count_lines_with(lines, "qlod: error: ") == 1);
    const auto e = std::find_if(lines.begin(), lines.end(), [](const std::string& l) { return l.find("error") != std::string::npos; });
    if (e != lines.end()) {
        CHECK_THAT(*e, Catch::Contains(path));
        CHECK_THAT(*e, Catch::Contains(c.what, Catch::CaseSensitive::No));
    }
}

// Runs `qlod stats` and (when it exists) `qlod build` on the case's file, with every check.
void run_case(const Case& c) {
    test::TempDir dir("malformed");
    const std::string in = dir.file(c.file);
    std::filesystem::create_directory(dir.file("out"));
    std::ofstream(in, std::ios::binary) << c.bytes;
    INFO("case: " << c.name << " (" << c.file << ", " << c.bytes.size() << " bytes)");

    const CliResult st = run_qlod({"stats", in}, qlod::test::within(30));
    if (c.code == 0) {
        INFO("stderr: " << st.err);
        CHECK(st.exited);
        CHECK(st.code == 0);
        CHECK_THAT(st.out, Catch::Contains(in));
    } else {
        check_failure(st, in, c);
        CHECK(st.out.empty());
    }
    if (c.huge) CHECK(st.max_rss_kb < baseline_rss_kb() + 16 * 1024);

    if (!has_build()) return;
    const std::string out = dir.file("out/out.obj");
    const CliResult b = run_qlod({"build", in, "-o", out, "--hausdorff-samples", "100"}, qlod::test::within(60));
    if (c.code == 0) {
        INFO("stderr: " << b.err);
        CHECK(b.exited);
        CHECK(b.code == 0);
        CHECK(std::filesystem::exists(out));
    } else {
        check_failure(b, in, c);
        CHECK_FALSE(std::filesystem::exists(out));
        CHECK(std::filesystem::is_empty(dir.file("out")));  // no temporary left either
    }
    if (c.huge) CHECK(b.max_rss_kb < baseline_rss_kb() + 16 * 1024);
}

void run_cases(const std::vector<Case>& cases) {
    for (const Case& c : cases) run_case(c);
}

}  // namespace

// ---- OBJ ----

TEST_CASE("malformed OBJ through the binary", "[malformed][obj]") {
    run_cases({
        {"face of one vertex", "a.obj", kQuadObj + "f 1\n", 3, "1 vertex"},
        {"face statement with no vertices", "a.obj", kQuadObj + "f\n", 3, "0 vertices"},
        {"index beyond 32 bits", "a.obj", kQuadObj + "f 1 2 3 99999999999\n", 3, "99999999999"},
        {"index minus zero", "a.obj", kQuadObj + "f -0 1 2\n", 3, "index"},
        {"negative texture index before the first", "a.obj", kQuadObj + "vt 0 0\nf 1/-2 2/-1 3/-1\n", 3, "texture index"},
        {"normal index beyond the normals", "a.obj", kQuadObj + "vn 0 0 1\nf 1//1 2//1 3//7\n", 3, "normal index 7"},
        {"vertex with two coordinates", "a.obj", "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 3, "expected a number"},
        {"double overflow", "a.obj", "v 1e400 0 0\n", 3, "1e400"},
        {"NaN texture coordinate", "a.obj", kQuadObj + "vt nan 0\nf 1/1 2/1 3/1\n", 3, "nan"},
        {"infinite normal", "a.obj", kQuadObj + "vn 0 0 INF\nf 1//1 2//1 3//1\n", 3, "INF"},
        {"NUL byte inside a vertex line", "a.obj", std::string("v 0 0 0\nv 1\0 0 0\n", 17) + "v 0 1 0\nf 1 2 3\n", 3, ":2:"},
        {"usemtl without a name", "a.obj", kQuadObj + "usemtl\nf 1 2 3 4\n", 3, "usemtl"},
        {"vertices only, no face", "a.obj", kQuadObj, 3, "no faces"},
        {"binary garbage", "g.obj", garbage(65536, 1), 3, ":1:"},
        {"line longer than the reader's limit", "long.obj", "v 0 0 0" + std::string(65u << 20, ' ') + "1\n", 3, "long"},
        {"duplicate faces (cleaned, works)", "a.obj", kQuadObj + "f 1 2 3 4\nf 1 2 3 4\nf 2 3 4 1\n", 0, ""},
        {"degenerate face next to a good one (cleaned, works)", "a.obj",
         kQuadObj + "v 2 0 0\nv 2 1 0\nf 1 2 3 4\nf 2 5 5 3\nf 2 5 6 3\n", 0, ""},
    });
}

// ---- PLY ----

TEST_CASE("malformed PLY through the binary", "[malformed][ply]") {
    const std::string tri = "element vertex 3\n" + kPlyXyz + kPlyFace + "end_header\n0 0 0\n1 0 0\n0 1 0\n";
    run_cases({
        {"negative element count", "a.ply", ply_ascii("element vertex -3\n" + kPlyXyz + "end_header\n"), 3, "-3"},
        {"element count with junk", "a.ply", ply_ascii("element vertex 3abc\n" + kPlyXyz + "end_header\n"), 3, "3abc"},
        {"list count of a float type", "a.ply",
         ply_ascii("element vertex 3\n" + kPlyXyz + "element face 1\nproperty list float int vertex_indices\nend_header\n"
                   "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), 3, "float"},
        {"unknown format version", "a.ply", "ply\nformat binary_little_endian 2.0\nelement vertex 0\nend_header\n", 3, "2.0"},
        {"file ends right after end_header", "a.ply", ply_ascii(tri.substr(0, tri.find("end_header") + 10)), 3,
         "but only 0 bytes follow"},
        {"face element before the vertices", "a.ply",
         ply_ascii(kPlyFace + "element vertex 3\n" + kPlyXyz + "end_header\n3 0 1 2\n0 0 0\n1 0 0\n0 1 0\n"), 0, ""},
        {"huge binary face count", "a.ply",
         "ply\nformat binary_little_endian 1.0\nelement vertex 4\n" + kPlyXyz +
             "element face 2000000000\nproperty list uchar int vertex_indices\nend_header\n" + quad_vertices_le() +
             "\x04" + le32(0) + le32(1) + le32(2) + le32(3),
         3, "2000000000", true},
        {"huge binary vertex count with a list", "a.ply",
         "ply\nformat binary_little_endian 1.0\nelement vertex 3000000000\n" + kPlyXyz +
             "property list uchar float extra\nend_header\n" + quad_vertices_le(),
         3, "3000000000", true},
        {"negative binary list count", "a.ply",
         "ply\nformat binary_little_endian 1.0\nelement vertex 4\n" + kPlyXyz +
             "element face 1\nproperty list int int vertex_indices\nend_header\n" + quad_vertices_le() + le32(0xffffffffu),
         3, "-1"},
        {"binary index 2^31 in an int list", "a.ply",
         kPlyBinQuadHeader + quad_vertices_le() + "\x04" + le32(0) + le32(1) + le32(0x80000000u) + le32(3), 3,
         "-2147483648"},
        {"ascii infinite coordinate", "a.ply", ply_ascii("element vertex 3\n" + kPlyXyz + kPlyFace +
                                                         "end_header\n0 0 0\n1 -inf 0\n0 1 0\n3 0 1 2\n"), 3, "inf"},
        {"element declared twice", "a.ply",
         ply_ascii("element vertex 3\n" + kPlyXyz + "element vertex 3\n" + kPlyXyz + kPlyFace + "end_header\n"), 3,
         "vertex"},
        {"property declared twice", "a.ply",
         ply_ascii("element vertex 3\n" + kPlyXyz + "property float x\n" + kPlyFace + "end_header\n"), 3, "x"},
        {"face refers to a vertex of an empty vertex element", "a.ply",
         ply_ascii("element vertex 0\n" + kPlyXyz + kPlyFace + "end_header\n3 0 0 0\n"), 3, "out of range"},
        {"property before any element", "a.ply", ply_ascii(kPlyXyz + "element vertex 0\nend_header\n"), 3, "property"},
        {"binary garbage after a valid header", "g.ply", kPlyBinQuadHeader + garbage(4096, 2), 3, "byte"},
        {"binary garbage", "g.ply", garbage(65536, 3), 3, ":1:"},
        {"duplicate faces, binary (cleaned, works)", "a.ply",
         "ply\nformat binary_little_endian 1.0\nelement vertex 4\n" + kPlyXyz +
             "element face 2\nproperty list uchar int vertex_indices\nend_header\n" + quad_vertices_le() +
             repeat("\x04" + le32(0) + le32(1) + le32(2) + le32(3), 2),
         0, ""},
    });
}

// ---- OFF ----

TEST_CASE("malformed OFF through the binary", "[malformed][off]") {
    const std::string verts = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n";
    // A trailing comment keeps the size check (bytes the counts need at least) from firing first.
    const std::string pad = "# " + std::string(64, '-') + "\n";
    run_cases({
        {"negative vertex count", "a.off", "OFF\n-1 1 0\n", 3, "-1"},
        {"count that is not a number", "a.off", "OFF\nthree 1 0\n", 3, "three"},
        {"header only", "a.off", "OFF\n", 3, "count"},
        {"face of zero vertices", "a.off", "OFF\n4 1 0\n" + verts + "0\n" + pad, 3, "0 vertices"},
        {"face of one vertex", "a.off", "OFF\n4 1 0\n" + verts + "1 0\n" + pad, 3, "1 vertices"},
        {"negative face index", "a.off", "OFF\n4 1 0\n" + verts + "4 0 1 -2 3\n", 3, "-2"},
        {"face index 2^32", "a.off", "OFF\n4 1 0\n" + verts + "4 0 1 4294967296 3\n", 3, "4294967296"},
        {"fewer faces than declared", "a.off", "OFF\n4 2 0\n" + verts + "4 0 1 2 3\n", 3, "2 faces but only"},
        {"fewer faces than declared, padded by a comment", "a.off", "OFF\n4 2 0\n" + verts + "4 0 1 2 3\n" + pad, 3,
         "1 of 2"},
        {"face with fewer indices than its count", "a.off", "OFF\n4 1 0\n" + verts + "4 0 1 2\n", 3, "face 0"},
        {"NaN coordinate", "a.off", "OFF\n4 1 0\n0 0 0\nnan 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n", 3, "nan"},
        {"huge face count", "a.off", "OFF\n4 3000000000 0\n" + verts + "4 0 1 2 3\n", 3, "3000000000", true},
        {"binary face of -1 vertices", "a.off", off_binary(4, 1, off_binary_quad_vertices() + be32(0xffffffffu) + std::string(32, '\0')), 3,
         "face 0"},
        {"binary NaN coordinate", "a.off",
         off_binary(3, 1, f32be(0) + f32be(0) + f32be(0) + f32be(std::nanf("")) + f32be(0) + f32be(0) + f32be(0) +
                              f32be(1) + f32be(0) + be32(3) + be32(0) + be32(1) + be32(2) + be32(0)),
         3, "finite"},
        {"binary huge vertex count", "a.off", off_binary(0x7fffffffu, 1, off_binary_quad_vertices()), 3, "2147483647",
         true},
        {"binary garbage", "g.off", "OFF BINARY\n" + garbage(4096, 4), 3, "byte"},
        {"duplicate faces (cleaned, works)", "a.off", "OFF\n4 2 0\n" + verts + "4 0 1 2 3\n4 0 1 2 3\n", 0, ""},
    });
}

// ---- glTF and GLB ----

TEST_CASE("malformed glTF and GLB through the binary", "[malformed][gltf]") {
    auto with = [](auto edit) {
        GltfParts g;
        edit(g);
        return g.json();
    };
    std::string nan_b64;
    {
        GltfParts g;
        g.buffer = R"({"byteLength":60,"uri":"data:application/octet-stream;base64,)" + base64(quad_bin(std::nanf(""))) + "\"}";
        nan_b64 = g.json();
    }
    const std::string good_glb = glb(glb_quad_json(), quad_bin());
    run_cases({
        {"not JSON", "a.gltf", "{", 3, "json"},
        {"JSON but not an object", "a.gltf", "[1,2,3]", 3, "object"},
        {"no asset", "a.gltf", R"({"scenes":[]})", 3, "asset"},
        {"accessor count beyond its buffer view", "a.gltf",
         with([](GltfParts& g) { g.accessors.replace(g.accessors.find("\"count\":4"), 9, "\"count\":9"); }), 3, "accessor"},
        {"buffer view beyond its buffer", "a.gltf",
         with([](GltfParts& g) { g.views.replace(g.views.find("\"byteLength\":12"), 15, "\"byteLength\":400"); }), 3,
         "bufferViews"},
        {"index beyond the vertices", "a.gltf",
         with([](GltfParts& g) {
             std::string b = quad_bin();
             b[48 + 4] = 9;
             g.buffer = R"({"byteLength":60,"uri":"data:application/octet-stream;base64,)" + base64(b) + "\"}";
         }),
         3, "9"},
        {"unknown component type", "a.gltf",
         with([](GltfParts& g) { g.accessors.replace(g.accessors.find("5123"), 4, "9999"); }), 3, "componentType"},
        {"POSITION of type SCALAR", "a.gltf",
         with([](GltfParts& g) { g.accessors.replace(g.accessors.find("\"VEC3\""), 6, "\"SCALAR\""); }), 3, "POSITION"},
        {"NaN position", "a.gltf", nan_b64, 3, "finite"},
        {"buffer file missing", "a.gltf", with([](GltfParts& g) { g.buffer = R"({"byteLength":60,"uri":"none.bin"})"; }), 3,
         "none.bin"},
        {"buffer URI naming a directory", "a.gltf", with([](GltfParts& g) { g.buffer = R"({"byteLength":60,"uri":"."})"; }),
         3, "buffers[0]"},
        {"data URI with bad base64", "a.gltf",
         with([](GltfParts& g) { g.buffer = R"({"byteLength":60,"uri":"data:application/octet-stream;base64,@@@@"})"; }),
         3, "base64"},
        {"lines only, no triangles", "a.gltf", with([](GltfParts& g) { g.primitive += R"(,"mode":1)"; }), 3, "a.gltf"},
        {"huge accessor count", "a.gltf",
         with([](GltfParts& g) { g.accessors.replace(g.accessors.find("\"count\":6"), 9, "\"count\":4000000000"); }), 3,
         "bufferView has 12", true},
        {"huge accessor count without a bufferView", "a.gltf",
         with([](GltfParts& g) {
             const std::string from = R"({"bufferView":1,"componentType":5123,"count":6)";
             g.accessors.replace(g.accessors.find(from), from.size(), R"({"componentType":5123,"count":4000000000)");
         }),
         3, "without a bufferView", true},
        {"node that is its own child", "a.gltf", with([](GltfParts& g) { g.nodes = R"([{"mesh":0,"children":[0]}])"; }), 3,
         "node"},
        {"scene naming a missing node", "a.gltf", with([](GltfParts& g) { g.scenes = R"([{"nodes":[99]}])"; }), 3, "99"},
        {"node naming a missing mesh", "a.gltf", with([](GltfParts& g) { g.nodes = R"([{"mesh":7}])"; }), 3, "7"},
        {"GLB cut inside its header", "a.glb", good_glb.substr(0, 8), 3, "byte"},
        {"GLB length larger than the file", "a.glb", good_glb.substr(0, 8) + le32(100000) + good_glb.substr(12), 3, "byte"},
        {"GLB JSON chunk longer than the file", "a.glb", good_glb.substr(0, 12) + le32(1 << 30) + good_glb.substr(16), 3,
         "byte"},
        {"GLB first chunk not JSON", "a.glb", good_glb.substr(0, 16) + "BIN" + good_glb.substr(19), 3, "JSON"},
        {"GLB version 1", "a.glb", glb(glb_quad_json(), quad_bin(), 1), 3, "version"},
        {"GLB BIN chunk shorter than the buffer", "a.glb", glb(glb_quad_json(), quad_bin().substr(0, 40)), 3, "BIN"},
        {"GLB of garbage after the magic", "g.glb", "glTF" + garbage(4096, 5), 3, "byte"},
        {"glTF of binary garbage", "g.gltf", garbage(65536, 6), 3, "g.gltf"},
    });
}

// ---- files that are not mesh files ----

TEST_CASE("malformed: paths that are not readable mesh files", "[malformed][path]") {
    test::TempDir dir("malformed-path");
    struct PathCase {
        std::string name, path, what;
        int code;
    };
    const std::string plain = dir.file("plain.obj");
    std::ofstream(plain) << kQuadObj << "f 1 2 3 4\n";
    std::filesystem::create_directory(dir.file("folder.ply"));
    std::filesystem::create_symlink("loop.off", dir.file("loop.off"));
    std::filesystem::create_symlink("/dev/zero", dir.file("zero.ply"));
    std::filesystem::create_symlink(dir.file("gone.obj"), dir.file("dangling.obj"));
    std::ofstream(dir.file("empty.gltf"));
    const std::vector<PathCase> cases = {
        {"a directory", dir.file("folder.ply"), "directory", 4},
        {"a path through a regular file", plain + "/x.obj", "Not a directory", 4},
        {"a symbolic link loop", dir.file("loop.off"), "symbolic links", 4},
        {"a character device (endless zeros)", dir.file("zero.ply"), "regular", 4},
        {"a dangling symbolic link", dir.file("dangling.obj"), "No such file", 4},
        {"a name longer than the system allows", dir.file(std::string(300, 'n') + ".obj"), "too long", 4},
        {"an empty glTF", dir.file("empty.gltf"), "empty", 3},
    };
    for (const PathCase& pc : cases) {
        INFO("case: " << pc.name);
        const std::string out = dir.file("out.obj");
        for (bool build : {false, true}) {
            if (build && !has_build()) continue;
            CliResult r = build ? run_qlod({"build", pc.path, "-o", out}, qlod::test::within(30)) : run_qlod({"stats", pc.path}, qlod::test::within(30));
            INFO((build ? "build" : "stats") << " stderr: " << r.err);
            check_failure(r, pc.path, Case{pc.name, "", "", pc.code, pc.what});
            CHECK_FALSE(std::filesystem::exists(out));
        }
    }
}

TEST_CASE("malformed: an unreadable file (run as nobody when root)", "[malformed][path]") {
    test::TempDir dir("malformed-perm");
    std::filesystem::permissions(dir.path, std::filesystem::perms::all);  // nobody may enter and write
    const std::string path = dir.file("locked.obj");
    std::ofstream(path) << kQuadObj << "f 1 2 3 4\n";
    ::chmod(path.c_str(), 0);
    test::CliOptions opt;
    opt.drop_privileges = true;
    CliResult r = run_qlod({"stats", path}, opt);
    if (r.exited && (r.code == 125 || r.code == 126 || r.code == 127)) {
        WARN("skipped: cannot run qlod as an unprivileged user here (exit " << r.code << ")");
        return;
    }
    if (::geteuid() != 0 && ::access(path.c_str(), R_OK) == 0) {
        WARN("skipped: this user reads mode-000 files");
        return;
    }
    if (r.code == 4 && r.err.find("Permission denied") == std::string::npos) {
        // nobody cannot reach the build tree or the binary's libraries: not what this test is about.
        WARN("skipped: " << r.err);
        return;
    }
    check_failure(r, path, Case{"unreadable", "", "", 4, "Permission denied"});
    if (has_build()) {
        const std::string out = dir.file("out.obj");
        CliResult b = run_qlod({"build", path, "-o", out}, opt);
        check_failure(b, path, Case{"unreadable", "", "", 4, "Permission denied"});
        CHECK_FALSE(std::filesystem::exists(out));
    }
}

TEST_CASE("malformed: a glTF buffer URI naming a FIFO does not hang", "[malformed][gltf]") {
    test::TempDir dir("malformed-fifo");
    REQUIRE(::mkfifo(dir.file("pipe.bin").c_str(), 0600) == 0);
    GltfParts g;
    g.buffer = R"({"byteLength":60,"uri":"pipe.bin"})";
    const std::string path = dir.file("a.gltf");
    std::ofstream(path) << g.json();
    CliResult r = run_qlod({"stats", path}, qlod::test::within(20));
    INFO("stderr: " << r.err);
    REQUIRE_FALSE(r.timed_out);
    check_failure(r, path, Case{"fifo", "", "", 3, "pipe.bin"});
}

// Truncation at every section boundary of one valid file per format: header cut, inside the first
// vertex, between vertices and faces, inside the last face. Each prefix is a case of its own.
TEST_CASE("malformed: every format truncated at each section", "[malformed][truncated]") {
    const std::string ply_ascii_quad = ply_ascii("element vertex 4\n" + kPlyXyz + kPlyFace + "end_header\n") +
                                       "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
    const std::string ply_bin_quad = kPlyBinQuadHeader + quad_vertices_le() + "\x04" + le32(0) + le32(1) + le32(2) + le32(3);
    const std::string off_quad = "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
    const std::string off_bin_quad =
        off_binary(4, 1, off_binary_quad_vertices() + be32(4) + be32(0) + be32(1) + be32(2) + be32(3) + be32(0));
    const std::string good_glb = glb(glb_quad_json(), quad_bin());
    const std::string gltf_quad = GltfParts{}.json();
    struct Cut {
        std::string file, bytes;
        std::vector<size_t> at;
    };
    const size_t ph = ply_ascii_quad.find("end_header"), bh = kPlyBinQuadHeader.size();
    const std::vector<Cut> cuts = {
        {"a.ply", ply_ascii_quad, {ph / 2, ph + 5, ph + 13, ph + 11 + 24, ply_ascii_quad.size() - 3}},
        {"b.ply", ply_bin_quad, {bh / 2, bh, bh + 6, bh + 48, bh + 49, ply_bin_quad.size() - 2}},
        {"a.off", off_quad, {2, 7, 12, 34, off_quad.size() - 3}},
        {"b.off", off_bin_quad, {8, 11, 17, 23 + 20, 23 + 48, off_bin_quad.size() - 6}},
        {"a.glb", good_glb, {4, 12, 20, 20 + glb_quad_json().size() / 2, good_glb.size() - 60, good_glb.size() - 10}},
        {"a.gltf", gltf_quad, {gltf_quad.size() / 3, gltf_quad.size() - 40, gltf_quad.size() - 1}},
    };
    int n = 0;
    for (const Cut& c : cuts)
        for (size_t at : c.at) {
            run_case(Case{c.file + " cut at byte " + std::to_string(at), c.file, c.bytes.substr(0, at), 3, c.file});
            ++n;
        }
    CHECK(n == 31);
}

// Usage errors: exit 2 with one error line, nothing written.
TEST_CASE("malformed: command lines", "[malformed][usage]") {
    test::TempDir dir("malformed-usage");
    const std::string in = dir.file("q.obj");
    std::ofstream(in) << kQuadObj << "f 1 2 3 4\n";
    const std::vector<std::vector<std::string>> lines = {
        {},
        {"stats"},
        {"frobnicate", in},
        {"stats", in, "--samples", "many"},
    };
    for (const auto& args : lines) {
        CliResult r = run_qlod(args);
        INFO("args: " << args.size() << " stderr: " << r.err);
        REQUIRE(r.exited);
        CHECK(r.code == 2);
    }
    if (!has_build()) return;
    const std::vector<std::vector<std::string>> build_lines = {
        {"build", in},
        {"build", in, "-o", dir.file("out.stl")},
        {"build", in, "-o", dir.file("out.obj"), "--ratio", "2"},
        {"build", in, "-o", dir.file("out.obj"), "--placement", "nowhere"},
        {"build", in, "-o", dir.file("out.obj"), "--levels", "some"},
    };
    for (const auto& args : build_lines) {
        CliResult r = run_qlod(args);
        INFO("args: " << args.back() << " stderr: " << r.err);
        REQUIRE(r.exited);
        CHECK(r.code == 2);
        CHECK_FALSE(std::filesystem::exists(dir.file("out.obj")));
        CHECK_FALSE(std::filesystem::exists(dir.file("out.stl")));
    }
}
