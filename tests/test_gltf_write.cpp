// SPDX-License-Identifier: MIT
// write_gltf_lods(): LOD chains drawn in code (grids of 16x16, 8x8, 4x4 quads) and one from a shared
// model (spot, simplified by build_lod_chain), written as GLB and .gltf, with and without Draco,
// with keep-quads and split. Checks: the layout issue 4 asks for (MSFT_lod, scene, extensions,
// coarsest-first BIN, screen coverage, extras), every Draco blob decoded and compared with its
// accessors, reading back (read_gltf) gives the finest level, keep-quads gives the level's quads
// exactly, and the Khronos validator (tests/validate_gltf.mjs) reports no error and no warning.
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <draco/compression/decode.h>
#include <nlohmann/json.hpp>

#include "build_store.h"
#include "gltf.h"
#include "gltf_level_mesh.h"
#include "gltf_store_level.h"
#include "scratch_dir.h"
#include "gltf_write.h"
#include "catmull_clark.h"
#include "gltf_test_util.h"
#include "mesh_io.h"
#include "support.h"

using nlohmann::json;
using qlod::GltfWriteSettings;
using qlod::LodLevelOut;
using qlod::PolygonSoup;
using qlod::Status;
namespace fs = std::filesystem;

namespace {

// An n x n grid of quads over [0,1]^2 with z = 0.1 sin(3x) cos(2y), optional UVs (x, y), row order.
PolygonSoup grid(int n, bool uv = false) {
    PolygonSoup s;
    for (int y = 0; y <= n; ++y)
        for (int x = 0; x <= n; ++x) {
            const float fx = float(x) / float(n), fy = float(y) / float(n);
            s.positions.push_back({fx, fy, 0.1f * std::sin(3 * fx) * std::cos(2 * fy)});
            if (uv) s.uvs.push_back({fx, fy});
        }
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const uint32_t a = uint32_t(y * (n + 1) + x);
            const uint32_t q[4] = {a, a + 1, a + 1 + uint32_t(n + 1), a + uint32_t(n + 1)};
            s.add_face(q, 4, uv ? q : nullptr);
        }
    return s;
}

std::vector<uint8_t> read_all(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

uint32_t u32(const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

// A written asset: its JSON and its buffers' bytes.
struct Asset {
    json doc;
    std::vector<std::vector<uint8_t>> buffers;
};

Asset load_asset(const std::string& path) {
    Asset a;
    std::vector<uint8_t> bytes = read_all(path);
    REQUIRE(bytes.size() > 20);
    if (u32(bytes.data()) == 0x46546C67) {
        REQUIRE(u32(bytes.data() + 8) == bytes.size());
        const uint32_t jl = u32(bytes.data() + 12);
        REQUIRE(jl % 4 == 0);
        a.doc = json::parse(bytes.begin() + 20, bytes.begin() + 20 + jl);
        const size_t off = 20 + jl;
        REQUIRE(u32(bytes.data() + off + 4) == 0x004E4942);
        const uint32_t bl = u32(bytes.data() + off);
        a.buffers.emplace_back(bytes.begin() + off + 8, bytes.begin() + off + 8 + bl);
    } else {
        a.doc = json::parse(bytes.begin(), bytes.end());
        for (const json& b : a.doc["buffers"])
            a.buffers.push_back(read_all((fs::path(path).parent_path() / b["uri"].get<std::string>()).string()));
    }
    return a;
}

// Decodes every Draco blob of the asset and checks its counts and POSITION bounds against the
// accessors. Returns the number of blobs.
int check_draco_blobs(const Asset& a) {
    int blobs = 0;
    for (const json& mesh : a.doc["meshes"])
        for (const json& prim : mesh["primitives"]) {
            const json& ext = prim["extensions"]["KHR_draco_mesh_compression"];
            const json& view = a.doc["bufferViews"][ext["bufferView"].get<size_t>()];
            CHECK(!view.contains("target"));
            const std::vector<uint8_t>& buf = a.buffers[view["buffer"].get<size_t>()];
            const size_t off = view.value("byteOffset", size_t(0)), len = view["byteLength"].get<size_t>();
            CHECK(off % 4 == 0);
            REQUIRE(off + len <= buf.size());
            draco::DecoderBuffer in;
            in.Init(reinterpret_cast<const char*>(buf.data() + off), len);
            draco::Decoder dec;
            auto res = dec.DecodeMeshFromBuffer(&in);
            REQUIRE(res.ok());
            const draco::Mesh& m = *res.value();
            const json& acc = a.doc["accessors"];
            for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
                const json& ac = acc[it.value().get<size_t>()];
                CHECK(!ac.contains("bufferView"));
                CHECK(ac["count"].get<size_t>() == m.num_points());
                const draco::PointAttribute* att = m.GetAttributeByUniqueId(ext["attributes"][it.key()].get<uint32_t>());
                REQUIRE(att != nullptr);
                if (it.key() == "POSITION") {
                    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
                    for (uint32_t i = 0; i < m.num_points(); ++i) {
                        float p[3];
                        att->ConvertValue<float>(att->mapped_index(draco::PointIndex(i)), 3, p);
                        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
                    }
                    for (int k = 0; k < 3; ++k) {
                        CHECK(ac["min"][k].get<float>() == lo[k]);
                        CHECK(ac["max"][k].get<float>() == hi[k]);
                    }
                }
            }
            CHECK(acc[prim["indices"].get<size_t>()]["count"].get<size_t>() == size_t(m.num_faces()) * 3);
            ++blobs;
        }
    return blobs;
}

// Every decoded POSITION of mesh `mesh` lies within `step` (per coordinate) of a vertex of `level`.
void check_positions_near(const Asset& a, size_t mesh, const PolygonSoup& level, double step) {
    // Buckets of cell size 2 * step: a point within step of p lies in p's cell or a neighbour.
    const double cell = 2 * step;
    std::map<std::array<long, 3>, std::vector<qlod::Vec3f>> grid_cells;
    for (const qlod::Vec3f& p : level.positions)
        grid_cells[{long(std::floor(p.x / cell)), long(std::floor(p.y / cell)), long(std::floor(p.z / cell))}].push_back(p);
    for (const json& prim : a.doc["meshes"][mesh]["primitives"]) {
        const json& ext = prim["extensions"]["KHR_draco_mesh_compression"];
        const json& view = a.doc["bufferViews"][ext["bufferView"].get<size_t>()];
        const std::vector<uint8_t>& buf = a.buffers[view["buffer"].get<size_t>()];
        draco::DecoderBuffer in;
        in.Init(reinterpret_cast<const char*>(buf.data() + view.value("byteOffset", size_t(0))), view["byteLength"].get<size_t>());
        draco::Decoder dec;
        auto res = dec.DecodeMeshFromBuffer(&in);
        REQUIRE(res.ok());
        const draco::PointAttribute* att = res.value()->GetAttributeByUniqueId(ext["attributes"]["POSITION"].get<uint32_t>());
        size_t far = 0;
        for (uint32_t i = 0; i < res.value()->num_points(); ++i) {
            float p[3];
            att->ConvertValue<float>(att->mapped_index(draco::PointIndex(i)), 3, p);
            const long cx = long(std::floor(p[0] / cell)), cy = long(std::floor(p[1] / cell)), cz = long(std::floor(p[2] / cell));
            bool near = false;
            for (long dx = -1; dx <= 1 && !near; ++dx)
                for (long dy = -1; dy <= 1 && !near; ++dy)
                    for (long dz = -1; dz <= 1 && !near; ++dz) {
                        auto it = grid_cells.find({cx + dx, cy + dy, cz + dz});
                        if (it == grid_cells.end()) continue;
                        for (const qlod::Vec3f& q : it->second)
                            if (std::fabs(q.x - p[0]) <= step && std::fabs(q.y - p[1]) <= step && std::fabs(q.z - p[2]) <= step) {
                                near = true;
                                break;
                            }
                    }
            far += near ? 0 : 1;
        }
        CHECK(far == 0);
    }
}

// Three grid levels, finest first.
struct GridChain {
    std::vector<PolygonSoup> soups;
    std::vector<LodLevelOut> levels;
    explicit GridChain(bool uv = false) {
        for (int n : {16, 8, 4}) soups.push_back(grid(n, uv));
        const double err[3] = {0, 0.002, 0.01};
        for (size_t i = 0; i < 3; ++i) {
            LodLevelOut l;
            l.soup = &soups[i];
            l.error_rel = err[i];
            l.error_abs = err[i] * std::sqrt(2.0);
            l.stats = {{"quads", soups[i].num_faces()}};
            levels.push_back(l);
        }
    }
};

// The quads of a soup as position-keyed cyclic sequences, each rotated to start at its smallest key.
using Key = std::array<float, 3>;
std::vector<std::vector<Key>> canonical_quads(const PolygonSoup& s) {
    std::vector<std::vector<Key>> out;
    for (size_t f = 0; f < s.num_faces(); ++f) {
        std::vector<Key> q;
        for (uint32_t k = 0; k < s.face_size(f); ++k) {
            const qlod::Vec3f p = s.positions[s.face(f)[k]];
            q.push_back({p.x, p.y, p.z});
        }
        std::rotate(q.begin(), std::min_element(q.begin(), q.end()), q.end());
        out.push_back(q);
    }
    return out;
}

// A valid 1x1 RGB PNG: signature, IHDR, one IDAT (zlib stored block), IEND, with their CRCs.
std::vector<uint8_t> tiny_png() {
    auto crc32 = [](const std::vector<uint8_t>& d, size_t from) {
        uint32_t c = 0xFFFFFFFFu;
        for (size_t i = from; i < d.size(); ++i) {
            c ^= d[i];
            for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
        }
        return ~c;
    };
    std::vector<uint8_t> out = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
    auto be32 = [](std::vector<uint8_t>& v, uint32_t x) {
        for (int k = 3; k >= 0; --k) v.push_back(uint8_t(x >> (8 * k)));
    };
    auto chunk = [&](const char* type, const std::vector<uint8_t>& data) {
        be32(out, uint32_t(data.size()));
        const size_t start = out.size();
        out.insert(out.end(), type, type + 4);
        out.insert(out.end(), data.begin(), data.end());
        be32(out, crc32(out, start));
    };
    chunk("IHDR", {0, 0, 0, 1, 0, 0, 0, 1, 8, 2, 0, 0, 0});
    const std::vector<uint8_t> raw = {0, 200, 100, 50};  // filter byte, one RGB pixel
    uint32_t a = 1, b = 0;
    for (uint8_t x : raw) a = (a + x) % 65521, b = (b + a) % 65521;
    std::vector<uint8_t> z = {0x78, 0x01, 0x01, 4, 0, 0xFB, 0xFF};
    z.insert(z.end(), raw.begin(), raw.end());
    be32(z, (b << 16) | a);
    chunk("IDAT", z);
    chunk("IEND", {});
    return out;
}

}  // namespace

TEST_CASE("gltf write: screen coverage from the levels' errors", "[gltf_write]") {
    CHECK(qlod::screen_coverage({0}, 1, 1000) == std::vector<double>{0});
    // 1 / (0.001 * 1000) = 1, 1 / (0.01 * 1000) = 0.1, last 0.
    auto v = qlod::screen_coverage({0, 0.001, 0.01}, 1, 1000);
    REQUIRE(v.size() == 3);
    CHECK(v[0] == Approx(1.0));
    CHECK(v[1] == Approx(0.1));
    CHECK(v[2] == 0);
    // Errors that do not grow still give non-increasing values: 0.1, min(0.2, 0.1), 0.
    v = qlod::screen_coverage({0, 0.01, 0.005}, 1, 1000);
    CHECK(v[0] == Approx(0.1));
    CHECK(v[1] == Approx(0.1));
    CHECK(v[2] == 0);
    // A zero error for level 1 means level 0 is never needed: coverage 1.
    CHECK(qlod::screen_coverage({0, 0, 0.5}, 1, 1000)[0] == 1.0);
}

TEST_CASE("gltf write: level mesh normals are sharp at feature edges only", "[gltf_write]") {
    // Two unit quads folded 90 degrees along the edge (1,0,0)-(1,1,0): floor z = 0, wall x = 1.
    PolygonSoup s;
    for (qlod::Vec3f p : {qlod::Vec3f{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, 0, 1}, {1, 1, 1}}) s.positions.push_back(p);
    const uint32_t floor[4] = {0, 1, 2, 3}, wall[4] = {1, 4, 5, 2};
    s.add_face(floor, 4);
    s.add_face(wall, 4);
    std::vector<qlod::GltfPrimitiveMesh> prims;
    REQUIRE(qlod::build_level_mesh(s, {}, prims));
    REQUIRE(prims.size() == 1);
    CHECK(prims[0].positions.size() == 6);  // smooth: the fold vertices are shared
    CHECK(prims[0].indices.size() == 12);
    CHECK(prims[0].quads == 2);
    const float r = float(std::sqrt(0.5));
    CHECK(prims[0].normals[1].x == Approx(-r));  // vertex (1,0,0): average of +z and -x
    CHECK(prims[0].normals[1].z == Approx(r));

    s.feature_edges = {2, 1};
    REQUIRE(qlod::build_level_mesh(s, {}, prims));
    REQUIRE(prims[0].positions.size() == 8);  // the two fold vertices split
    for (size_t i = 0; i < 4; ++i) CHECK(prims[0].normals[i].z == Approx(1.0));  // floor corners first
    for (size_t i = 4; i < 8; ++i) CHECK(prims[0].normals[i].x == Approx(-1.0));  // wall normal -x
}

TEST_CASE("gltf write: keep-quads order has consecutive quads start at different vertices", "[gltf_write]") {
    PolygonSoup s = grid(6);
    std::vector<qlod::GltfPrimitiveMesh> prims;
    qlod::LevelMeshSettings ms;
    ms.keep_quads = true;
    REQUIRE(qlod::build_level_mesh(s, ms, prims));
    const std::vector<uint32_t>& ix = prims[0].indices;
    REQUIRE(ix.size() == 36 * 6);
    for (size_t q = 0; q < 36; ++q) {
        CHECK(ix[6 * q] == ix[6 * q + 3]);          // both triangles from the same first vertex
        CHECK(ix[6 * q + 2] == ix[6 * q + 4]);      // the second continues the fan
        if (q > 0) CHECK(ix[6 * q] != ix[6 * q - 6]);  // a new first vertex for every quad
    }
}

TEST_CASE("gltf write: GLB with Draco, MSFT_lod layout, coarsest level first in BIN", "[gltf_write]") {
    qlod::test::TempDir dir("gltfw");
    GridChain chain(true);
    const std::string out = dir.file("grid.glb");
    GltfWriteSettings s;
    Status st = qlod::write_gltf_lods(out, chain.levels, s);
    INFO(st.message());
    REQUIRE(st);
    Asset a = load_asset(out);
    const json& d = a.doc;
    REQUIRE(d["nodes"].size() == 3);
    CHECK(d["scenes"][0]["nodes"] == json::array({0}));
    CHECK(d["nodes"][0]["extensions"]["MSFT_lod"]["ids"] == json::array({1, 2}));
    CHECK(!d["nodes"][1].contains("extensions"));
    const std::vector<std::string> used = d["extensionsUsed"], required = d["extensionsRequired"];
    CHECK(used == std::vector<std::string>{"KHR_draco_mesh_compression", "MSFT_lod"});
    CHECK(required == std::vector<std::string>{"KHR_draco_mesh_compression"});
    const std::vector<double> cov = d["nodes"][0]["extras"]["MSFT_screencoverage"];
    REQUIRE(cov.size() == 3);
    CHECK(cov[0] == Approx(1.0 / (0.002 * 1080)));
    CHECK(cov[1] == Approx(1.0 / (0.01 * 1080)));
    CHECK(cov[2] == 0);
    for (int l = 0; l < 3; ++l) {
        const json& q = d["nodes"][size_t(l)]["extras"]["qlod"];
        CHECK(q["level"] == l);
        CHECK(q["quads"] == (l == 0 ? 256 : l == 1 ? 64 : 16));
        CHECK(q["error_rel"].get<double>() == chain.levels[size_t(l)].error_rel);
        CHECK(q["stats"]["quads"] == q["quads"]);
    }
    // Coarsest first, each level contiguous: level 2's range ends where level 1's begins (4-aligned).
    auto range = [&](int l) { return d["nodes"][size_t(l)]["extras"]["qlod"]["bin_range"]; };
    CHECK(range(2)[0] == 0);
    CHECK(range(1)[0].get<uint64_t>() == (range(2)[0].get<uint64_t>() + range(2)[1].get<uint64_t>() + 3) / 4 * 4);
    CHECK(range(0)[0].get<uint64_t>() == (range(1)[0].get<uint64_t>() + range(1)[1].get<uint64_t>() + 3) / 4 * 4);
    for (int l = 0; l < 3; ++l) {
        const json& prim = d["meshes"][size_t(l)]["primitives"][0];
        const size_t view = prim["extensions"]["KHR_draco_mesh_compression"]["bufferView"];
        const uint64_t off = d["bufferViews"][view]["byteOffset"];
        CHECK(off >= range(l)[0].get<uint64_t>());
        CHECK(off < range(l)[0].get<uint64_t>() + range(l)[1].get<uint64_t>());
        CHECK(prim["attributes"].contains("TEXCOORD_0"));
        CHECK(d["accessors"][prim["indices"].get<size_t>()]["componentType"] == 5123);
    }
    CHECK(check_draco_blobs(a) == 3);
    // The same quantization box for all levels: the grid's corner (0,0,z) decodes identically.
    CHECK(d["accessors"][d["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<size_t>()]["min"][0] ==
          d["accessors"][d["meshes"][2]["primitives"][0]["attributes"]["POSITION"].get<size_t>()]["min"][0]);
    qlod::test::require_gltf_valid({out});

    // Read back: the finest level, positions within the quantization step.
    PolygonSoup back;
    REQUIRE(qlod::read_gltf(out, back));
    CHECK(back.num_vertices() == 17 * 17);
    CHECK(back.num_faces() == 512);
    const double step = d["asset"]["extras"]["qlod"]["quantization"]["position_step"];
    for (const qlod::Vec3f& p : back.positions) {
        const double gx = std::round(p.x * 16) / 16, gy = std::round(p.y * 16) / 16;
        CHECK(std::fabs(p.x - gx) <= step);
        CHECK(std::fabs(p.y - gy) <= step);
        CHECK(std::fabs(p.z - 0.1 * std::sin(3 * gx) * std::cos(2 * gy)) <= step);
    }
}

TEST_CASE("gltf write: plain accessors (no Draco) read back exactly", "[gltf_write]") {
    qlod::test::TempDir dir("gltfw");
    GridChain chain(true);
    const std::string out = dir.file("plain.glb");
    GltfWriteSettings s;
    s.draco = false;
    REQUIRE(qlod::write_gltf_lods(out, chain.levels, s));
    Asset a = load_asset(out);
    CHECK(a.doc["extensionsUsed"] == json::array({"MSFT_lod"}));
    CHECK(!a.doc.contains("extensionsRequired"));
    qlod::test::require_gltf_valid({out});
    PolygonSoup back;
    REQUIRE(qlod::read_gltf(out, back));
    REQUIRE(back.num_vertices() == 17 * 17);
    REQUIRE(back.num_faces() == 512);
    // Every grid position comes back bit-identical; UVs equal (x, y) again after the v flips.
    std::map<Key, int> seen;
    for (const qlod::Vec3f& p : chain.soups[0].positions) seen[{p.x, p.y, p.z}] = 0;
    for (const qlod::Vec3f& p : back.positions) CHECK(seen.count({p.x, p.y, p.z}) == 1);
    REQUIRE(back.corner_uv.size() == back.num_corners());
    for (size_t c = 0; c < back.num_corners(); ++c) {
        const qlod::Vec3f p = back.positions[back.corner_vert[c]];
        const qlod::Vec2f t = back.uvs[back.corner_uv[c]];
        CHECK(t.x == p.x);
        CHECK(t.y == Approx(p.y).margin(1e-6));
    }
}

TEST_CASE("gltf write: keep-quads round trip gives the level's quads exactly", "[gltf_write]") {
    qlod::test::TempDir dir("gltfw");
    GridChain chain;
    for (bool draco : {false, true}) {
        const std::string out = dir.file(draco ? "quads_draco.glb" : "quads.glb");
        GltfWriteSettings s;
        s.keep_quads = true;
        s.draco = draco;
        REQUIRE(qlod::write_gltf_lods(out, chain.levels, s));
        Asset a = load_asset(out);
        const std::vector<std::string> used = a.doc["extensionsUsed"];
        CHECK(std::find(used.begin(), used.end(), "FB_ngon_encoding") != used.end());
        CHECK(a.doc["meshes"][0]["primitives"][0]["extensions"].contains("FB_ngon_encoding"));
        if (draco) CHECK(check_draco_blobs(a) == 3);
        qlod::test::require_gltf_valid({out});

        // The level's quad OBJ, read back, against the glTF read back: the same quads in the same
        // order, each up to rotation (glTF may start a quad at another corner).
        const std::string obj = dir.file("level0.obj");
        REQUIRE(qlod::write_mesh(obj, chain.soups[0]));
        PolygonSoup ref, back;
        REQUIRE(qlod::read_mesh(obj, ref));
        REQUIRE(qlod::read_gltf(out, back));
        REQUIRE(back.num_faces() == ref.num_faces());
        CHECK(back.num_vertices() == ref.num_vertices());
        if (!draco) {
            CHECK(canonical_quads(back) == canonical_quads(ref));
        } else {
            // Quantized: compare the same quads corner by corner within the quantization step.
            const double step = a.doc["asset"]["extras"]["qlod"]["quantization"]["position_step"];
            auto rq = canonical_quads(ref);
            for (size_t f = 0; f < back.num_faces(); ++f) {
                REQUIRE(back.face_size(f) == 4);
                bool match = false;
                for (int rot = 0; rot < 4 && !match; ++rot) {
                    match = true;
                    for (int k = 0; k < 4; ++k) {
                        const qlod::Vec3f p = back.positions[back.face(f)[(k + rot) % 4]];
                        const Key& r = rq[f][size_t(k)];
                        match &= std::fabs(p.x - r[0]) <= step && std::fabs(p.y - r[1]) <= step && std::fabs(p.z - r[2]) <= step;
                    }
                }
                CHECK(match);
            }
        }
    }
}

TEST_CASE("gltf write: .gltf with one .bin per level, and split files", "[gltf_write]") {
    qlod::test::TempDir dir("gltfw");
    GridChain chain;
    const std::string out = dir.file("chain.gltf");
    GltfWriteSettings s;
    s.split = true;
    REQUIRE(qlod::write_gltf_lods(out, chain.levels, s));
    Asset a = load_asset(out);
    REQUIRE(a.doc["buffers"].size() == 3);
    for (int l = 0; l < 3; ++l) CHECK(a.doc["buffers"][size_t(l)]["uri"] == "chain_lod" + std::to_string(l) + ".bin");
    // Each level's views live in its own buffer.
    for (int l = 0; l < 3; ++l) {
        const size_t view = a.doc["meshes"][size_t(l)]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"];
        CHECK(a.doc["bufferViews"][view]["buffer"] == l);
    }
    CHECK(check_draco_blobs(a) == 3);
    std::vector<std::string> files = {out};
    for (int l = 0; l < 3; ++l) {
        const std::string one = dir.file("chain_lod" + std::to_string(l) + ".gltf");
        REQUIRE(fs::exists(one));
        Asset b = load_asset(one);
        CHECK(b.doc["nodes"].size() == 1);
        CHECK(b.doc["buffers"][0]["uri"] == "chain_lod" + std::to_string(l) + ".bin");
        CHECK(!b.doc["nodes"][0].contains("extensions"));
        const std::vector<std::string> used = b.doc["extensionsUsed"];
        CHECK(used == std::vector<std::string>{"KHR_draco_mesh_compression"});
        PolygonSoup back;
        REQUIRE(qlod::read_gltf(one, back));
        CHECK(back.num_faces() == 2 * chain.soups[size_t(l)].num_faces());
        files.push_back(one);
    }
    qlod::test::require_gltf_valid(files);
    // Nothing else in the directory: no temporaries left behind.
    size_t count = 0;
    for (const auto& e : fs::directory_iterator(dir.path)) {
        CHECK(e.path().filename().string()[0] != '.');
        ++count;
    }
    CHECK(count == 1 + 3 + 3);  // chain.gltf, chain_lod<k>.bin (shared by the split files), chain_lod<k>.gltf
    PolygonSoup back;
    REQUIRE(qlod::read_gltf(out, back));
    CHECK(back.num_faces() == 512);
}

TEST_CASE("gltf write: 32-bit indices past 65535 vertices", "[gltf_write]") {
    qlod::test::TempDir dir("gltfw");
    PolygonSoup big = grid(256);  // 66049 vertices
    LodLevelOut l;
    l.soup = &big;
    for (bool draco : {true, false}) {
        const std::string out = dir.file(draco ? "big.glb" : "big_plain.glb");
        GltfWriteSettings s;
        s.draco = draco;
        REQUIRE(qlod::write_gltf_lods(out, {l}, s));
        Asset a = load_asset(out);
        const json& prim = a.doc["meshes"][0]["primitives"][0];
        CHECK(a.doc["accessors"][prim["indices"].get<size_t>()]["componentType"] == 5125);
        CHECK(!a.doc["nodes"][0].contains("extensions"));  // one level: no MSFT_lod
        if (draco) CHECK(check_draco_blobs(a) == 1);
        qlod::test::require_gltf_valid({out});
    }
}

TEST_CASE("gltf write: one primitive per material, definitions from an .mtl", "[gltf_write]") {
    qlod::test::TempDir dir("gltfw");
    PolygonSoup s = grid(4);
    s.materials = {"red", "blue"};
    for (size_t f = 0; f < s.num_faces(); ++f) s.face_material.push_back(uint16_t(f % 2));
    s.material_library = "m.mtl";
    {
        std::ofstream m(dir.file("m.mtl"));
        m << "newmtl red\nKd 1 0 0\nd 0.5\nnewmtl blue\nKd 0 0 1\nmap_Kd missing.png\n";
    }
    LodLevelOut l;
    l.soup = &s;
    GltfWriteSettings st;
    st.material_source = dir.file("in.obj");
    const std::string out = dir.file("mat.glb");
    REQUIRE(qlod::write_gltf_lods(out, {l}, st));
    Asset a = load_asset(out);
    REQUIRE(a.doc["materials"].size() == 2);
    CHECK(a.doc["materials"][0]["name"] == "red");
    CHECK(a.doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] == json::array({1.0, 0.0, 0.0, 0.5}));
    CHECK(a.doc["materials"][0]["alphaMode"] == "BLEND");
    CHECK(!a.doc["materials"][1]["pbrMetallicRoughness"].contains("baseColorTexture"));  // missing file dropped
    const json& prims = a.doc["meshes"][0]["primitives"];
    REQUIRE(prims.size() == 2);
    CHECK(prims[0]["material"] == 0);
    CHECK(prims[1]["material"] == 1);
    CHECK(check_draco_blobs(a) == 2);
    qlod::test::require_gltf_valid({out});
    PolygonSoup back;
    REQUIRE(qlod::read_gltf(out, back));
    CHECK(back.materials == std::vector<std::string>{"red", "blue"});
    CHECK(back.num_faces() == 32);
}

TEST_CASE("gltf write: materials and an embedded texture copied from a glTF input", "[gltf_write]") {
    qlod::test::TempDir dir("gltfw");
    // A source .gltf whose material uses a PNG (1x1, built here) stored in its buffer.
    const std::vector<uint8_t> png = tiny_png();
    json src = {{"asset", {{"version", "2.0"}}},
                {"materials", json::array({{{"name", "skin"}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}})},
                {"textures", json::array({{{"source", 0}, {"sampler", 0}}})},
                {"samplers", json::array({{{"magFilter", 9729}}})},
                {"images", json::array({{{"bufferView", 0}, {"mimeType", "image/png"}}})},
                {"bufferViews", json::array({{{"buffer", 0}, {"byteLength", png.size()}}})},
                {"buffers", json::array({{{"byteLength", png.size()}, {"uri", "src.bin"}}})}};
    {
        std::ofstream f(dir.file("src.gltf"));
        f << src.dump();
        std::ofstream b(dir.file("src.bin"), std::ios::binary);
        b.write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
    }
    PolygonSoup s = grid(4, true);
    s.materials = {"skin"};
    LodLevelOut l;
    l.soup = &s;
    GltfWriteSettings st;
    st.material_source = dir.file("src.gltf");
    for (const char* name : {"tex.glb", "tex.gltf"}) {
        const std::string out = dir.file(name);
        REQUIRE(qlod::write_gltf_lods(out, {l}, st));
        Asset a = load_asset(out);
        CHECK(a.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"] == 0);
        CHECK(a.doc["textures"][0]["sampler"] == 0);
        CHECK(a.doc["samplers"][0]["magFilter"] == 9729);
        const json& im = a.doc["images"][0];
        if (std::string(name) == "tex.glb") CHECK(im.contains("bufferView"));
        else CHECK(im["uri"] == "tex_image0.png");
        qlod::test::require_gltf_valid({out});
    }
}

TEST_CASE("gltf write: a chain from a shared model (spot) validates and reads back", "[gltf_write][model]") {
    // Stand-in levels (the writer does not care how levels were made): spot split once by
    // Catmull-Clark (finest), spot itself, and an 8x8 grid as the coarsest.
    const std::string path = qlod::test::model("quad/spot_quadrangulated.obj");
    if (path.empty()) return;
    PolygonSoup spot, fine, coarse = grid(8);
    REQUIRE(qlod::read_mesh(path, spot));
    qlod::SplitSettings split;
    split.points = qlod::SplitSettings::Points::smooth;
    REQUIRE(qlod::catmull_clark_split(spot, fine, split));
    std::vector<LodLevelOut> levels(3);
    levels[0].soup = &fine;
    levels[1].soup = &spot, levels[1].error_rel = 0.004;
    levels[2].soup = &coarse, levels[2].error_rel = 0.2;
    qlod::test::TempDir dir("gltfw");
    for (bool keep : {false, true}) {
        const std::string out = dir.file(keep ? "spot_quads.glb" : "spot.glb");
        GltfWriteSettings s;
        s.keep_quads = keep;
        s.material_source = path;
        Status st = qlod::write_gltf_lods(out, levels, s);
        INFO(st.message());
        REQUIRE(st);
        Asset a = load_asset(out);
        CHECK(check_draco_blobs(a) == 3);
        // Decoded positions within the quantization error (half a step, plus float rounding) of the level's.
        const double step = a.doc["asset"]["extras"]["qlod"]["quantization"]["position_step"];
        for (size_t l = 0; l < 3; ++l) check_positions_near(a, l, *levels[l].soup, 0.5 * step * 1.01);
        qlod::test::require_gltf_valid({out});
        PolygonSoup back;
        REQUIRE(qlod::read_gltf(out, back));
        CHECK(back.num_faces() == (keep ? 1 : 2) * fine.num_faces());
        if (keep) CHECK(back.num_vertices() == fine.num_vertices());
    }
}

TEST_CASE("gltf write: errors leave nothing behind and keep an existing file", "[gltf_write]") {
    qlod::test::TempDir dir("gltfw");
    GridChain chain;
    GltfWriteSettings s;
    Status st = qlod::write_gltf_lods(dir.file("no/such/dir/x.glb"), chain.levels, s);
    CHECK(!st);
    CHECK(st.kind() == qlod::ErrorKind::io);

    const std::string out = dir.file("keep.glb");
    { std::ofstream f(out); f << "old"; }
    s.qp = 31;
    st = qlod::write_gltf_lods(out, chain.levels, s);
    CHECK(st.kind() == qlod::ErrorKind::usage);
    s.qp = 14;
    st = qlod::write_gltf_lods(dir.file("x.obj"), chain.levels, s);
    CHECK(st.kind() == qlod::ErrorKind::usage);
    PolygonSoup empty;
    LodLevelOut e;
    e.soup = &empty;
    CHECK(qlod::write_gltf_lods(out, {e}, s).kind() == qlod::ErrorKind::usage);
    CHECK(read_all(out) == std::vector<uint8_t>{'o', 'l', 'd'});
    size_t count = 0;
    for (const auto& ent : fs::directory_iterator(dir.path)) (void)ent, ++count;
    CHECK(count == 1);
    // Success replaces it.
    REQUIRE(qlod::write_gltf_lods(out, chain.levels, s));
    CHECK(read_all(out).size() > 100);
}

TEST_CASE("gltf write: plain output transcoded by draco_transcoder reads back", "[gltf_write][gltf]") {
    // An independent Draco glTF writer (Debian's draco_transcoder) checks the reader's Draco path.
    if (std::system("command -v draco_transcoder > /dev/null 2>&1") != 0) {
        WARN("skipped: draco_transcoder not installed (Debian package draco)");
        return;
    }
    qlod::test::TempDir dir("gltfw");
    PolygonSoup s = grid(12, true);
    LodLevelOut l;
    l.soup = &s;
    GltfWriteSettings st;
    st.draco = false;
    const std::string plain = dir.file("plain.glb"), drc = dir.file("drc.glb");
    REQUIRE(qlod::write_gltf_lods(plain, {l}, st));
    const std::string cmd = "draco_transcoder -i '" + plain + "' -o '" + drc + "' -qp 16 > /dev/null 2>&1";
    REQUIRE(std::system(cmd.c_str()) == 0);
    Asset a = load_asset(drc);
    REQUIRE(a.doc["meshes"][0]["primitives"][0]["extensions"].contains("KHR_draco_mesh_compression"));
    PolygonSoup back;
    Status rs = qlod::read_gltf(drc, back);
    INFO(rs.message());
    REQUIRE(rs);
    CHECK(back.num_faces() == 2 * 144);
    CHECK(back.num_vertices() == 13 * 13);
    REQUIRE(back.corner_uv.size() == back.num_corners());
    for (size_t c = 0; c < back.num_corners(); ++c) {
        const qlod::Vec3f p = back.positions[back.corner_vert[c]];
        const qlod::Vec2f t = back.uvs[back.corner_uv[c]];
        CHECK(t.x == Approx(p.x).margin(2e-3));
        CHECK(t.y == Approx(p.y).margin(2e-3));
    }
}

TEST_CASE("gltf write: the Draco chunk of a budget is half its data share over two chunks of 512 B a quad",
          "[gltf_write]") {
    using qlod::chunk_quads_for_budget;
    const uint64_t M = uint64_t(1) << 20;
    // (B - 16M) / 2 / (2 x 512): 8 MiB / 1 KiB at 32M.
    CHECK(chunk_quads_for_budget(32 * M) == 8192);
    CHECK(chunk_quads_for_budget(128 * M) == 57344);
    // The largest chunk from 272M: one byte less gives one quad less.
    CHECK(chunk_quads_for_budget(272 * M) == 131072);
    CHECK(chunk_quads_for_budget(272 * M - 1) == 131071);
    CHECK(chunk_quads_for_budget(2048 * M) == 131072);
    CHECK(chunk_quads_for_budget(uint64_t(1) << 40) == 131072);
    // At least 1,024 quads, down to budgets below the process's own 16M.
    CHECK(chunk_quads_for_budget(uint64_t(16.1 * double(M))) == 1024);
    CHECK(chunk_quads_for_budget(18 * M) == 1024);
    CHECK(chunk_quads_for_budget(18 * M + 2048) == 1025);
    CHECK(chunk_quads_for_budget(1 * M) == 1024);
    CHECK(chunk_quads_for_budget(0) == 1024);
}

TEST_CASE("gltf write: a streamed level in Draco chunks reads back as the plain one, welded into one surface",
          "[gltf_write]") {
    const std::string model = qlod::test::model("quad/blub_quadrangulated.obj");
    if (model.empty()) return;
    PolygonSoup soup;
    REQUIRE(qlod::read_mesh(model, soup));
    qlod::QuadStore store;
    qlod::BuildReport br;
    REQUIRE(qlod::build_store(soup, store, br));
    qlod::test::TempDir dir("gltf_streamed_chunks");
    for (bool keep_quads : {false, true}) {
        INFO("keep_quads " << keep_quads);
        qlod::ScratchDir scratch;
        REQUIRE(scratch.create(dir.path.string()));
        qlod::StoreLevelSettings ls;
        ls.keep_quads = keep_quads;
        qlod::GltfStreamedLevel level;
        REQUIRE(qlod::write_store_level(store, scratch, "lod0", ls, level));
        REQUIRE(level.quads == 7104);
        LodLevelOut out;
        out.streamed = &level;
        GltfWriteSettings plain, chunked;
        plain.draco = false;
        plain.keep_quads = chunked.keep_quads = keep_quads;
        chunked.streamed_chunk_quads = 1000;  // 8 chunks, the last of 104 quads
        const std::string a = dir.file("plain.glb"), b = dir.file("chunked.glb");
        qlod::GltfWriteResult ra, rb;
        REQUIRE(qlod::write_gltf_lods(a, {out}, plain, &ra));
        REQUIRE(qlod::write_gltf_lods(b, {out}, chunked, &rb));
        const json g = qlod::test::gltf_json(b);
        REQUIRE(g["meshes"][0]["primitives"].size() == 8);
        for (const json& p : g["meshes"][0]["primitives"]) CHECK(p["extensions"].contains("KHR_draco_mesh_compression"));
        CHECK(g["nodes"][0]["extras"]["qlod"]["triangles"] == 2 * 7104);
        // Draco: under a quarter of the plain bytes with Edgebreaker, under two thirds with the sequential coding
        // keep_quads needs.
        CHECK(rb.level_bytes[0] * (keep_quads ? 3 : 8) < ra.level_bytes[0] * 2);
        PolygonSoup pa, pb;
        REQUIRE(qlod::read_gltf(a, pa));
        REQUIRE(qlod::read_gltf(b, pb));
        CHECK(pb.num_faces() == pa.num_faces());
        CHECK(pb.num_vertices() == pa.num_vertices());  // the chunks' shared vertices weld: one surface
        if (keep_quads)
            for (size_t f = 0; f < pb.num_faces(); ++f) REQUIRE(pb.face_size(f) == 4);
        // Positions within the quantization step of the plain ones (one box for every chunk): nearest plain
        // vertex of each chunked one.
        const float step = float(g["asset"]["extras"]["qlod"]["quantization"]["position_step"].get<double>());
        float worst = 0;
        for (size_t i = 0; i < pb.num_vertices(); ++i) {
            float best = INFINITY;
            for (size_t k = 0; k < pa.num_vertices(); ++k) {
                const qlod::Vec3f u = pb.positions[i], w = pa.positions[k];
                best = std::min(best, std::max({std::fabs(u.x - w.x), std::fabs(u.y - w.y), std::fabs(u.z - w.z)}));
            }
            worst = std::max(worst, best);
        }
        CHECK(worst <= step);
        // Closed: every edge of the read-back faces is shared by exactly two of them (no crack at a chunk seam).
        std::map<std::pair<uint32_t, uint32_t>, int> edges;
        for (size_t f = 0; f < pb.num_faces(); ++f) {
            const uint32_t n = pb.face_size(f), b0 = pb.face_start[f];
            for (uint32_t k = 0; k < n; ++k) {
                uint32_t u = pb.corner_vert[b0 + k], w = pb.corner_vert[b0 + (k + 1) % n];
                if (u > w) std::swap(u, w);
                ++edges[{u, w}];
            }
        }
        size_t not_two = 0;
        for (const auto& e : edges) not_two += e.second != 2;
        CHECK(not_two == 0);
    }
}
