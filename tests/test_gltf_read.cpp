// SPDX-License-Identifier: MIT
// read_gltf(): small glTF and GLB files built here (JSON by hand, buffers as base64 data URIs, a
// BIN chunk or an external .bin; Draco blobs made with Draco's encoder), checked for exact counts
// and coordinates; and one test per kind of bad input.
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <draco/compression/expert_encode.h>
#include <draco/mesh/mesh.h>
#include <nlohmann/json.hpp>

#include "gltf.h"
#include "support.h"

using nlohmann::json;
using qlod::PolygonSoup;
using qlod::Status;

namespace {

std::string base64(const std::vector<uint8_t>& d) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string r;
    for (size_t i = 0; i < d.size(); i += 3) {
        uint32_t v = uint32_t(d[i]) << 16;
        if (i + 1 < d.size()) v |= uint32_t(d[i + 1]) << 8;
        if (i + 2 < d.size()) v |= d[i + 2];
        r += t[(v >> 18) & 63];
        r += t[(v >> 12) & 63];
        r += i + 1 < d.size() ? t[(v >> 6) & 63] : '=';
        r += i + 2 < d.size() ? t[v & 63] : '=';
    }
    return r;
}

void write_bytes(const std::string& path, const void* data, size_t n) {
    std::ofstream f(path, std::ios::binary);
    f.write(static_cast<const char*>(data), std::streamsize(n));
}
void write_text(const std::string& path, const std::string& s) { write_bytes(path, s.data(), s.size()); }

// Builds a glTF document with one binary buffer.
struct Builder {
    json j = {{"asset", {{"version", "2.0"}}}};
    std::vector<uint8_t> bin;

    int view(const void* p, size_t n) {
        while (bin.size() % 4) bin.push_back(0);
        size_t off = bin.size();
        bin.insert(bin.end(), static_cast<const uint8_t*>(p), static_cast<const uint8_t*>(p) + n);
        j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", off}, {"byteLength", n}});
        return int(j["bufferViews"].size() - 1);
    }
    int accessor(int view, int ctype, size_t count, const char* type) {
        json a = {{"componentType", ctype}, {"count", count}, {"type", type}};
        if (view >= 0) a["bufferView"] = view;
        j["accessors"].push_back(a);
        return int(j["accessors"].size() - 1);
    }
    int floats(const std::vector<float>& v, int comps) {
        const char* type = comps == 2 ? "VEC2" : "VEC3";
        return accessor(view(v.data(), v.size() * 4), 5126, v.size() / size_t(comps), type);
    }
    int indices(const std::vector<uint16_t>& v) { return accessor(view(v.data(), v.size() * 2), 5123, v.size(), "SCALAR"); }
    // A mesh with one primitive; returns the mesh index.
    int mesh(json prim) {
        j["meshes"].push_back({{"primitives", json::array({prim})}});
        return int(j["meshes"].size() - 1);
    }
    // One node per mesh index, all in scene 0.
    void scene(const std::vector<int>& meshes) {
        j["scenes"] = json::array({{{"nodes", json::array()}}});
        for (int m : meshes) {
            j["nodes"].push_back({{"mesh", m}});
            j["scenes"][0]["nodes"].push_back(j["nodes"].size() - 1);
        }
        j["scene"] = 0;
    }
    std::string gltf_embedded() {
        json d = j;
        d["buffers"] = json::array({{{"byteLength", bin.size()},
                                     {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
        return d.dump();
    }
    std::vector<uint8_t> glb() {
        json d = j;
        std::vector<uint8_t> b = bin;
        while (b.size() % 4) b.push_back(0);
        d["buffers"] = json::array({{{"byteLength", bin.size()}}});
        std::string js = d.dump();
        while (js.size() % 4) js += ' ';
        std::vector<uint8_t> out;
        auto u32 = [&](uint32_t v) { for (int k = 0; k < 4; ++k) out.push_back(uint8_t(v >> (8 * k))); };
        u32(0x46546C67), u32(2), u32(uint32_t(12 + 8 + js.size() + 8 + b.size()));
        u32(uint32_t(js.size())), u32(0x4E4F534A);
        out.insert(out.end(), js.begin(), js.end());
        u32(uint32_t(b.size())), u32(0x004E4942);
        out.insert(out.end(), b.begin(), b.end());
        return out;
    }
};

// A unit quad in z = 0 as two triangles (0,1,2), (0,2,3): fan-ordered, so FB_ngon gives one quad.
Builder unit_quad() {
    Builder b;
    int pos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, 3);
    int ind = b.indices({0, 1, 2, 0, 2, 3});
    b.scene({b.mesh({{"attributes", {{"POSITION", pos}}}, {"indices", ind}})});
    return b;
}

std::vector<uint32_t> face_verts(const PolygonSoup& s, size_t f) {
    return std::vector<uint32_t>(s.face(f), s.face(f) + s.face_size(f));
}

Status read_text(const qlod::test::TempDir& dir, const std::string& text, PolygonSoup& soup,
                 const qlod::GltfReadSettings& st = {}) {
    std::string p = dir.file("in.gltf");
    write_text(p, text);
    return qlod::read_gltf(p, soup, st);
}

// A Draco-compressed n x n grid of unit quads, each split (a,b,c), (a,c,d) in row order, with
// TEXCOORD_0 = (x/n, y/n). sequential: MESH_SEQUENTIAL_ENCODING (keeps the triangle order).
std::string draco_grid_gltf(int n, bool sequential, bool ngon, std::vector<uint8_t>* blob_out = nullptr) {
    draco::Mesh mesh;
    const int nv = (n + 1) * (n + 1);
    mesh.set_num_points(uint32_t(nv));
    draco::GeometryAttribute pa, ta;
    pa.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
    ta.Init(draco::GeometryAttribute::TEX_COORD, nullptr, 2, draco::DT_FLOAT32, false, 8, 0);
    const int pid = mesh.AddAttribute(pa, true, uint32_t(nv));
    const int tid = mesh.AddAttribute(ta, true, uint32_t(nv));
    for (int y = 0; y <= n; ++y)
        for (int x = 0; x <= n; ++x) {
            float p[3] = {float(x), float(y), 0}, t[2] = {float(x) / float(n), float(y) / float(n)};
            mesh.attribute(pid)->SetAttributeValue(draco::AttributeValueIndex(uint32_t(y * (n + 1) + x)), p);
            mesh.attribute(tid)->SetAttributeValue(draco::AttributeValueIndex(uint32_t(y * (n + 1) + x)), t);
        }
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            auto v = [&](int i, int k) { return draco::PointIndex(uint32_t(k * (n + 1) + i)); };
            mesh.AddFace({v(x, y), v(x + 1, y), v(x + 1, y + 1)});
            mesh.AddFace({v(x, y), v(x + 1, y + 1), v(x, y + 1)});
        }
    draco::ExpertEncoder enc(mesh);
    enc.SetAttributeQuantization(pid, 14);
    enc.SetAttributeQuantization(tid, 12);
    enc.SetEncodingMethod(sequential ? draco::MESH_SEQUENTIAL_ENCODING : draco::MESH_EDGEBREAKER_ENCODING);
    enc.SetTrackEncodedProperties(true);
    draco::EncoderBuffer buf;
    REQUIRE(enc.EncodeToBuffer(&buf).ok());
    std::vector<uint8_t> blob(buf.data(), buf.data() + buf.size());
    if (blob_out) *blob_out = blob;

    Builder b;
    int view = b.view(blob.data(), blob.size());
    int ind = b.accessor(-1, 5125, size_t(enc.num_encoded_faces()) * 3, "SCALAR");
    int pos = b.accessor(-1, 5126, size_t(enc.num_encoded_points()), "VEC3");
    int uv = b.accessor(-1, 5126, size_t(enc.num_encoded_points()), "VEC2");
    json prim = {{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}},
                 {"indices", ind},
                 {"extensions",
                  {{"KHR_draco_mesh_compression",
                    {{"bufferView", view},
                     {"attributes",
                      {{"POSITION", mesh.attribute(pid)->unique_id()}, {"TEXCOORD_0", mesh.attribute(tid)->unique_id()}}}}}}}};
    b.scene({b.mesh(prim)});
    b.j["extensionsUsed"] = json::array({"KHR_draco_mesh_compression"});
    b.j["extensionsRequired"] = json::array({"KHR_draco_mesh_compression"});
    if (ngon) b.j["extensionsUsed"].push_back("FB_ngon_encoding");
    return b.gltf_embedded();
}

void require_bad(const Status& s, const PolygonSoup& soup, const std::string& part) {
    INFO(s.message());
    REQUIRE(!s);
    CHECK(s.kind() == qlod::ErrorKind::bad_input);
    CHECK(s.message().find(part) != std::string::npos);
    CHECK(s.message().find('\n') == std::string::npos);
    CHECK(soup.num_faces() == 0);
}

}  // namespace

TEST_CASE("gltf: embedded quad as two triangles, exact coordinates", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    PolygonSoup soup;
    Status s = read_text(dir, unit_quad().gltf_embedded(), soup);
    INFO(s.message());
    REQUIRE(s);
    REQUIRE(soup.num_vertices() == 4);
    REQUIRE(soup.num_faces() == 2);
    CHECK(face_verts(soup, 0) == std::vector<uint32_t>{0, 1, 2});
    CHECK(face_verts(soup, 1) == std::vector<uint32_t>{0, 2, 3});
    CHECK(soup.positions[2].x == 1.0f);
    CHECK(soup.positions[2].y == 1.0f);
    CHECK(soup.positions[3].x == 0.0f);
    CHECK(soup.positions[3].y == 1.0f);
    CHECK(soup.corner_uv.empty());
    CHECK(soup.corner_nrm.empty());
    CHECK(soup.face_material.empty());
}

TEST_CASE("gltf: FB_ngon_encoding rebuilds the quad, the setting turns it off", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    Builder b = unit_quad();
    b.j["extensionsUsed"] = json::array({"FB_ngon_encoding"});
    PolygonSoup soup;
    REQUIRE(read_text(dir, b.gltf_embedded(), soup));
    REQUIRE(soup.num_faces() == 1);
    CHECK(face_verts(soup, 0) == std::vector<uint32_t>{0, 1, 2, 3});

    qlod::GltfReadSettings off;
    off.rebuild_ngons = false;
    REQUIRE(read_text(dir, b.gltf_embedded(), soup, off));
    CHECK(soup.num_faces() == 2);

    // Declared on the primitive only.
    Builder c = unit_quad();
    c.j["meshes"][0]["primitives"][0]["extensions"] = {{"FB_ngon_encoding", json::object()}};
    REQUIRE(read_text(dir, c.gltf_embedded(), soup));
    CHECK(soup.num_faces() == 1);

    // Undeclared: triangles, unless assumed.
    REQUIRE(read_text(dir, unit_quad().gltf_embedded(), soup));
    CHECK(soup.num_faces() == 2);
    qlod::GltfReadSettings assume;
    assume.assume_ngons = true;
    REQUIRE(read_text(dir, unit_quad().gltf_embedded(), soup, assume));
    CHECK(soup.num_faces() == 1);
}

TEST_CASE("gltf: FB_ngon runs that do not chain as a fan stay triangles", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    Builder b;
    int pos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0, 0, 2, 1, 0}, 3);
    // Quad (0,1,2,3) as a fan, then a run from vertex 1 whose second triangle does not continue the
    // fan: (1,4,5), (1,2,5) (its second index 2 is not the previous third index 5).
    int ind = b.indices({0, 1, 2, 0, 2, 3, 1, 4, 5, 1, 2, 5});
    b.scene({b.mesh({{"attributes", {{"POSITION", pos}}}, {"indices", ind}})});
    b.j["extensionsUsed"] = json::array({"FB_ngon_encoding"});
    PolygonSoup soup;
    REQUIRE(read_text(dir, b.gltf_embedded(), soup));
    REQUIRE(soup.num_faces() == 3);
    CHECK(soup.face_size(0) == 4);
    CHECK(soup.face_size(1) == 3);
    CHECK(soup.face_size(2) == 3);
}

TEST_CASE("gltf: GLB with a BIN chunk and a node hierarchy with TRS and matrix transforms", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    Builder b = unit_quad();
    // Parent: translation (10,0,0) and scale 2; child: matrix translating by (0,0,5); child has the mesh.
    b.j["nodes"] = json::array({{{"translation", {10, 0, 0}}, {"scale", {2, 2, 2}}, {"children", {1}}},
                                {{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1}}, {"mesh", 0}}});
    b.j["scenes"] = json::array({{{"nodes", {0}}}});
    auto glb = b.glb();
    std::string p = dir.file("in.glb");
    write_bytes(p, glb.data(), glb.size());
    PolygonSoup soup;
    Status s = qlod::read_gltf(p, soup);
    INFO(s.message());
    REQUIRE(s);
    REQUIRE(soup.num_vertices() == 4);
    // (1,1,0) -> child (1,1,5) -> parent 2*(1,1,5) + (10,0,0) = (12,2,10)
    CHECK(soup.positions[2].x == 12.0f);
    CHECK(soup.positions[2].y == 2.0f);
    CHECK(soup.positions[2].z == 10.0f);
    CHECK(soup.positions[0].x == 10.0f);
}

TEST_CASE("gltf: rotation quaternion", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    Builder b = unit_quad();
    // 90 degrees about z: (x,y) -> (-y,x).
    const double h = std::sqrt(0.5);
    b.j["nodes"][0]["rotation"] = {0, 0, h, h};
    PolygonSoup soup;
    REQUIRE(read_text(dir, b.gltf_embedded(), soup));
    CHECK(soup.positions[1].x == Approx(0).margin(1e-6));  // (1,0,0) -> (0,1,0)
    CHECK(soup.positions[1].y == Approx(1).margin(1e-6));
    CHECK(soup.positions[3].x == Approx(-1).margin(1e-6));  // (0,1,0) -> (-1,0,0)
}

TEST_CASE("gltf: external .bin buffer", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    Builder b = unit_quad();
    json d = b.j;
    d["buffers"] = json::array({{{"byteLength", b.bin.size()}, {"uri", "quad%20data.bin"}}});
    write_bytes(dir.file("quad data.bin"), b.bin.data(), b.bin.size());
    PolygonSoup soup;
    Status s = read_text(dir, d.dump(), soup);
    INFO(s.message());
    REQUIRE(s);
    CHECK(soup.num_faces() == 2);
    CHECK(soup.num_vertices() == 4);
}

TEST_CASE("gltf: split seam vertices are welded, UVs and normals stay per corner", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    Builder b;
    // Two triangles without indices, 6 glTF vertices on 4 positions; UV seam on the diagonal.
    int pos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0}, 3);
    int uv = b.floats({0, 0, 1, 0, 1, 0.25f, 0.5f, 0, 1, 1, 0, 1}, 2);
    int nrm = b.floats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, 3);
    b.scene({b.mesh({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}, {"NORMAL", nrm}}}})});
    PolygonSoup soup;
    REQUIRE(read_text(dir, b.gltf_embedded(), soup));
    REQUIRE(soup.num_vertices() == 4);
    REQUIRE(soup.num_faces() == 2);
    CHECK(face_verts(soup, 0) == std::vector<uint32_t>{0, 1, 2});
    CHECK(face_verts(soup, 1) == std::vector<uint32_t>{0, 2, 3});
    REQUIRE(soup.corner_uv.size() == 6);
    REQUIRE(soup.uvs.size() == 6);
    // Corner 4 (face 1, second corner) is glTF vertex 4 with uv (1,1): v flipped to 0.
    CHECK(soup.uvs[soup.corner_uv[4]].x == 1.0f);
    CHECK(soup.uvs[soup.corner_uv[4]].y == 0.0f);
    // Corner 2 (face 0, third) is glTF vertex 2 with uv (1,0.25): v flipped to 0.75.
    CHECK(soup.uvs[soup.corner_uv[2]].y == 0.75f);
    CHECK(soup.uvs[soup.corner_uv[3]].x == 0.5f);
    REQUIRE(soup.corner_nrm.size() == 6);
    CHECK(soup.normals[soup.corner_nrm[5]].z == 1.0f);

    qlod::GltfReadSettings nowe;
    nowe.weld = false;
    REQUIRE(read_text(dir, b.gltf_embedded(), soup, nowe));
    CHECK(soup.num_vertices() == 6);
}

TEST_CASE("gltf: a mirroring transform reverses the winding and keeps normals outward", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    Builder b;
    int pos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0}, 3);
    int nrm = b.floats({1, 0, 1, 1, 0, 1, 1, 0, 1}, 3);
    b.scene({b.mesh({{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}})});
    b.j["nodes"][0]["scale"] = {-1, 1, 1};
    PolygonSoup soup;
    REQUIRE(read_text(dir, b.gltf_embedded(), soup));
    REQUIRE(soup.num_faces() == 1);
    CHECK(face_verts(soup, 0) == std::vector<uint32_t>{0, 1, 2});  // renumbered in corner order
    // Corner order is glTF (0,2,1): the second soup vertex is (-1,1,0).
    CHECK(soup.positions[1].x == -1.0f);
    CHECK(soup.positions[1].y == 1.0f);
    const float r = float(std::sqrt(0.5));
    CHECK(soup.normals[soup.corner_nrm[0]].x == Approx(-r));
    CHECK(soup.normals[soup.corner_nrm[0]].z == Approx(r));
}

TEST_CASE("gltf: triangle strip and fan modes, points skipped", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    Builder b;
    int pos = b.floats({0, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 2, 0, 0}, 3);
    b.mesh({{"attributes", {{"POSITION", pos}}}, {"mode", 5}});  // strip of 5: 3 triangles
    b.mesh({{"attributes", {{"POSITION", pos}}}, {"mode", 6}});  // fan of 5: 3 triangles
    b.mesh({{"attributes", {{"POSITION", pos}}}, {"mode", 0}});  // points
    b.scene({0, 1, 2});
    PolygonSoup soup;
    REQUIRE(read_text(dir, b.gltf_embedded(), soup));
    REQUIRE(soup.num_faces() == 6);
    REQUIRE(soup.num_vertices() == 5);
    // Strip triangles {p_i, p_(i+1+i%2), p_(i+2-i%2)}: (0,1,2), (1,3,2), (2,3,4), in glTF numbering;
    // soup vertices are numbered by first use, which for the strip is the glTF order.
    CHECK(face_verts(soup, 0) == std::vector<uint32_t>{0, 1, 2});
    CHECK(face_verts(soup, 1) == std::vector<uint32_t>{1, 3, 2});
    CHECK(face_verts(soup, 2) == std::vector<uint32_t>{2, 3, 4});
    CHECK(face_verts(soup, 3) == std::vector<uint32_t>{0, 1, 2});
    CHECK(face_verts(soup, 4) == std::vector<uint32_t>{0, 2, 3});
    CHECK(face_verts(soup, 5) == std::vector<uint32_t>{0, 3, 4});
}

TEST_CASE("gltf: materials by name, unnamed and missing", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    Builder b;
    int pos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0}, 3);
    b.j["materials"] = json::array({{{"name", "red"}}, json::object()});
    b.j["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", pos}}}, {"material", 1}},
                                                              {{"attributes", {{"POSITION", pos}}}},
                                                              {{"attributes", {{"POSITION", pos}}}, {"material", 0}},
                                                              {{"attributes", {{"POSITION", pos}}}, {"material", 1}}})}}});
    b.scene({0});
    PolygonSoup soup;
    REQUIRE(read_text(dir, b.gltf_embedded(), soup));
    REQUIRE(soup.num_faces() == 4);
    REQUIRE(soup.materials == std::vector<std::string>{"material_1", "default", "red"});
    REQUIRE(soup.face_material.size() == 4);
    CHECK(soup.face_material[0] == 0);
    CHECK(soup.face_material[1] == 1);
    CHECK(soup.face_material[2] == 2);
    CHECK(soup.face_material[3] == 0);
}

TEST_CASE("gltf: MSFT_lod reads the scene's node, the finest level only", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    Builder b;
    int fine = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, 3);
    int fi = b.indices({0, 1, 2, 0, 2, 3});
    int coarse = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0}, 3);
    b.mesh({{"attributes", {{"POSITION", fine}}}, {"indices", fi}});
    b.mesh({{"attributes", {{"POSITION", coarse}}}});
    b.j["nodes"] = json::array({{{"mesh", 0}, {"extensions", {{"MSFT_lod", {{"ids", {1}}}}}}},
                                {{"mesh", 1}}});
    b.j["scenes"] = json::array({{{"nodes", {0}}}});
    b.j["extensionsUsed"] = json::array({"MSFT_lod"});
    PolygonSoup soup;
    REQUIRE(read_text(dir, b.gltf_embedded(), soup));
    CHECK(soup.num_faces() == 2);
    CHECK(soup.num_vertices() == 4);
}

TEST_CASE("gltf: sparse accessor overrides base values", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    Builder b = unit_quad();
    std::vector<uint16_t> si = {2};
    std::vector<float> sv = {3, 4, 5};
    int iv = b.view(si.data(), 2);
    int vv = b.view(sv.data(), 12);
    b.j["accessors"][0]["sparse"] = {{"count", 1},
                                     {"indices", {{"bufferView", iv}, {"componentType", 5123}}},
                                     {"values", {{"bufferView", vv}}}};
    PolygonSoup soup;
    Status s = read_text(dir, b.gltf_embedded(), soup);
    INFO(s.message());
    REQUIRE(s);
    CHECK(soup.positions[2].x == 3.0f);
    CHECK(soup.positions[2].y == 4.0f);
    CHECK(soup.positions[2].z == 5.0f);
}

TEST_CASE("gltf: quantized positions (KHR_mesh_quantization style) and normalized UVs", "[gltf]") {
    qlod::test::TempDir dir("gltf");
    Builder b;
    // Unsigned short positions scaled by the node; UVs as normalized unsigned bytes.
    std::vector<uint16_t> pos = {0, 0, 0, 4, 0, 0, 4, 6, 0};
    std::vector<uint8_t> uv = {0, 0, 255, 0, 255, 51, 0, 0};
    int pv = b.view(pos.data(), pos.size() * 2);
    int tv = b.view(uv.data(), 6);
    int pa = b.accessor(pv, 5123, 3, "VEC3");
    int ta = b.accessor(tv, 5121, 3, "VEC2");
    b.j["accessors"][size_t(ta)]["normalized"] = true;
    b.scene({b.mesh({{"attributes", {{"POSITION", pa}, {"TEXCOORD_0", ta}}}})});
    b.j["nodes"][0]["scale"] = {0.25, 0.5, 1};
    b.j["extensionsUsed"] = json::array({"KHR_mesh_quantization"});
    b.j["extensionsRequired"] = json::array({"KHR_mesh_quantization"});
    PolygonSoup soup;
    Status s = read_text(dir, b.gltf_embedded(), soup);
    INFO(s.message());
    REQUIRE(s);
    CHECK(soup.positions[1].x == 1.0f);
    CHECK(soup.positions[2].x == 1.0f);
    CHECK(soup.positions[2].y == 3.0f);
    CHECK(soup.uvs[soup.corner_uv[2]].x == 1.0f);
    CHECK(soup.uvs[soup.corner_uv[2]].y == Approx(0.8f));  // 1 - 51/255
}

TEST_CASE("gltf: Draco quad grid, sequential with FB_ngon gives back the quads", "[gltf][draco]") {
    qlod::test::TempDir dir("gltf");
    const int n = 8;
    PolygonSoup soup;
    Status s = read_text(dir, draco_grid_gltf(n, true, true), soup);
    INFO(s.message());
    REQUIRE(s);
    CHECK(soup.num_vertices() == size_t((n + 1) * (n + 1)));
    REQUIRE(soup.num_faces() == size_t(n * n));
    for (size_t f = 0; f < soup.num_faces(); ++f) REQUIRE(soup.face_size(f) == 4);
    // Quad f = y*n + x has corners (x,y), (x+1,y), (x+1,y+1), (x,y+1), exactly (integers survive 14 bits
    // on an 8-unit box: step 8/16383 is not exact, so compare within the quantization step).
    const double step = 8.0 / 16383.0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const uint32_t* q = soup.face(size_t(y * n + x));
            const int cx[4] = {x, x + 1, x + 1, x}, cy[4] = {y, y, y + 1, y + 1};
            for (int k = 0; k < 4; ++k) {
                CHECK(std::fabs(soup.positions[q[k]].x - cx[k]) <= step);
                CHECK(std::fabs(soup.positions[q[k]].y - cy[k]) <= step);
            }
        }
    REQUIRE(soup.corner_uv.size() == size_t(4 * n * n));
    // The last corner of the last quad is (0+..., n): uv (x/n, 1) in glTF, flipped: v = 0.
    const qlod::Vec2f t = soup.uvs[soup.corner_uv[4 * n * n - 1]];
    CHECK(t.x == Approx(double(n - 1) / n).margin(1.0 / 4095));
    CHECK(t.y == Approx(0.0).margin(1.0 / 4095));
}

TEST_CASE("gltf: Draco Edgebreaker grid gives triangles over the same vertices", "[gltf][draco]") {
    qlod::test::TempDir dir("gltf");
    const int n = 8;
    PolygonSoup soup;
    REQUIRE(read_text(dir, draco_grid_gltf(n, false, false), soup));
    CHECK(soup.num_vertices() == size_t((n + 1) * (n + 1)));
    CHECK(soup.num_faces() == size_t(2 * n * n));
    float maxx = -1, maxy = -1;
    for (const qlod::Vec3f& p : soup.positions) maxx = std::max(maxx, p.x), maxy = std::max(maxy, p.y);
    CHECK(maxx == Approx(n).margin(1e-3));
    CHECK(maxy == Approx(n).margin(1e-3));
}

TEST_CASE("gltf: bad input gives one line naming the problem", "[gltf][bad]") {
    qlod::test::TempDir dir("gltf");
    PolygonSoup soup;

    SECTION("malformed JSON names the line") {
        require_bad(read_text(dir, "{\"asset\": {\"version\": \"2.0\"},\n \"meshes\": [ }", soup), soup, "in.gltf:2:");
    }
    SECTION("not glTF 2") {
        require_bad(read_text(dir, "{\"asset\": {\"version\": \"1.0\"}}", soup), soup, "asset.version");
    }
    SECTION("empty file") {
        require_bad(read_text(dir, "", soup), soup, "empty");
    }
    SECTION("missing external buffer") {
        Builder b = unit_quad();
        json d = b.j;
        d["buffers"] = json::array({{{"byteLength", b.bin.size()}, {"uri", "nowhere.bin"}}});
        require_bad(read_text(dir, d.dump(), soup), soup, "buffers[0]: cannot open");
    }
    SECTION("external buffer shorter than byteLength") {
        Builder b = unit_quad();
        json d = b.j;
        d["buffers"] = json::array({{{"byteLength", b.bin.size()}, {"uri", "short.bin"}}});
        write_bytes(dir.file("short.bin"), b.bin.data(), 10);
        require_bad(read_text(dir, d.dump(), soup), soup, "byteLength says");
    }
    SECTION("accessor past its buffer view") {
        Builder b = unit_quad();
        b.j["accessors"][0]["count"] = 5;
        require_bad(read_text(dir, b.gltf_embedded(), soup), soup, "POSITION accessors[0]: count 5 needs bytes up to 60");
    }
    SECTION("buffer view past its buffer") {
        Builder b = unit_quad();
        b.j["bufferViews"][1]["byteLength"] = 400;
        require_bad(read_text(dir, b.gltf_embedded(), soup), soup, "bufferViews[1]: bytes");
    }
    SECTION("accessor index out of range") {
        Builder b = unit_quad();
        b.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 9;
        require_bad(read_text(dir, b.gltf_embedded(), soup), soup, "meshes[0] primitives[0]: POSITION accessor 9");
    }
    SECTION("vertex index out of range") {
        Builder b;
        int pos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0}, 3);
        int ind = b.indices({0, 1, 3});
        b.scene({b.mesh({{"attributes", {{"POSITION", pos}}}, {"indices", ind}})});
        b.j["meshes"][0]["name"] = "Tri";
        require_bad(read_text(dir, b.gltf_embedded(), soup), soup,
                    "meshes[0] 'Tri' primitives[0]: index 3 at position 2 is out of range (3 vertices)");
    }
    SECTION("NaN position") {
        Builder b;
        int pos = b.floats({0, 0, 0, 1, std::nanf(""), 0, 1, 1, 0}, 3);
        b.scene({b.mesh({{"attributes", {{"POSITION", pos}}}})});
        require_bad(read_text(dir, b.gltf_embedded(), soup), soup, "POSITION 1 is not finite");
    }
    SECTION("index count not a multiple of 3") {
        Builder b;
        int pos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0}, 3);
        int ind = b.indices({0, 1, 2, 0});
        b.scene({b.mesh({{"attributes", {{"POSITION", pos}}}, {"indices", ind}})});
        require_bad(read_text(dir, b.gltf_embedded(), soup), soup, "not a multiple of 3");
    }
    SECTION("node cycle") {
        Builder b = unit_quad();
        b.j["nodes"][0]["children"] = {0};
        require_bad(read_text(dir, b.gltf_embedded(), soup), soup, "nodes[0]: is reached twice");
    }
    SECTION("truncated GLB") {
        auto glb = unit_quad().glb();
        std::string p = dir.file("cut.glb");
        write_bytes(p, glb.data(), glb.size() - 9);
        require_bad(qlod::read_gltf(p, soup), soup, "cut.glb: byte 8: GLB length");
    }
    SECTION("GLB chunk longer than the file says") {
        auto glb = unit_quad().glb();
        uint32_t json_len;
        std::memcpy(&json_len, glb.data() + 12, 4);
        uint32_t bad = uint32_t(glb.size());
        std::memcpy(glb.data() + 20 + json_len, &bad, 4);  // BIN chunk length
        std::string p = dir.file("bad.glb");
        write_bytes(p, glb.data(), glb.size());
        require_bad(qlod::read_gltf(p, soup), soup, "bad.glb: byte " + std::to_string(20 + json_len) + ": chunk of");
    }
    SECTION("garbage Draco payload") {
        std::vector<uint8_t> blob;
        json d = json::parse(draco_grid_gltf(4, true, false, &blob));
        std::vector<uint8_t> junk(blob.size());
        for (size_t i = 0; i < junk.size(); ++i) junk[i] = uint8_t(i * 37 + 11);
        d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(junk);
        require_bad(read_text(dir, d.dump(), soup), soup, "KHR_draco_mesh_compression: Draco cannot decode");
    }
    SECTION("truncated Draco payload") {
        std::vector<uint8_t> blob;
        json d = json::parse(draco_grid_gltf(4, false, false, &blob));
        blob.resize(blob.size() / 2);
        d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(blob);
        d["buffers"][0]["byteLength"] = blob.size();
        d["bufferViews"][0]["byteLength"] = blob.size();
        require_bad(read_text(dir, d.dump(), soup), soup, "KHR_draco_mesh_compression");
    }
    SECTION("Draco attribute id not in the blob") {
        json d = json::parse(draco_grid_gltf(4, true, false));
        d["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]["POSITION"] = 7;
        require_bad(read_text(dir, d.dump(), soup), soup, "POSITION id 7 is not in the Draco mesh");
    }
    SECTION("no triangles") {
        Builder b;
        int pos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0}, 3);
        b.scene({b.mesh({{"attributes", {{"POSITION", pos}}}, {"mode", 1}})});
        require_bad(read_text(dir, b.gltf_embedded(), soup), soup, "no triangles");
    }
}

TEST_CASE("gltf: missing file is an io error", "[gltf][bad]") {
    PolygonSoup soup;
    Status s = qlod::read_gltf("/nonexistent/dir/x.glb", soup);
    REQUIRE(!s);
    CHECK(s.kind() == qlod::ErrorKind::io);
}
