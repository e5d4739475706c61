// SPDX-License-Identifier: MIT
// The file-backed path of `qlod build --memory` (issue 6, cmd_build_ooc.h) on small PLY inputs with a tiny
// budget and small blocks (the hidden --block-quads, which waives the budget's minimum), so that the input
// and the first level go through scratch files and block passes: the .glb's levels read back (--split
// --keep-quads: one standalone file per level, quads rebuilt) against the --json summary, validate() and
// the level invariants on every level, --obj-dir's levels (written from the store), the glTF validator,
// the scratch directory gone at the end and on error, the same bytes for --threads 1 and 2, and inputs
// that fit the budget written exactly as without it.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "build_store.h"
#include "gltf.h"
#include "gltf_test_util.h"
#include "mesh_io.h"
#include "run_cli.h"
#include "support.h"
#include "validate.h"

using namespace qlod;

namespace {

// spot as a binary PLY in dir; "" when the model is absent.
std::string spot_ply(const test::TempDir& dir) {
    const std::string obj = test::model("quad/spot_quadrangulated.obj");
    if (obj.empty()) return "";
    PolygonSoup s;
    REQUIRE(read_mesh(obj, s));
    const std::string ply = dir.file("spot.ply");
    REQUIRE(write_mesh(ply, s));
    return ply;
}

// Entries of dir whose name starts with qlod-scratch.
int scratch_dirs(const std::string& dir) {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        n += e.path().filename().string().rfind("qlod-scratch", 0) == 0;
    return n;
}

std::vector<std::string> ooc_args(const std::string& in, const std::string& out, const std::string& scratch) {
    // 16.1M: the process's own 16 MiB (memory_budget.h kProcessBytes) and 100K for the data.
    return {"build", in, "-o", out, "--memory", "16.1M", "--block-quads", "500", "--scratch", scratch, "--json"};
}

}  // namespace

TEST_CASE("qlod build --memory, file-backed: spot PLY through blocks, every level read back and valid", "[ooc]") {
    test::TempDir dir("ooc_cli");
    const std::string in = spot_ply(dir);
    if (in.empty()) return;
    const std::string scratch = dir.file("scratch"), out = dir.file("spot.glb");
    std::filesystem::create_directories(scratch);
    const std::string lods = dir.file("lods");
    std::vector<std::string> args = ooc_args(in, out, scratch);
    for (const char* a : {"--split", "--keep-quads", "--check"}) args.push_back(a);
    args.push_back("--obj-dir");
    args.push_back(lods);
    const test::CliResult r = test::run_qlod(args);
    INFO(r.err);
    REQUIRE(r.exited);
    REQUIRE(r.code == 0);
    CHECK(r.err.find("streaming the input into scratch files") != std::string::npos);
    CHECK(r.err.find("Hausdorff distances not measured") != std::string::npos);
    CHECK(r.err.find("levels not smoothed") != std::string::npos);
    CHECK(scratch_dirs(scratch) == 0);

    const nlohmann::json j = nlohmann::json::parse(r.out);
    CHECK(j["ok"] == true);
    CHECK(j["input_quads"] == 2928);
    // The input and 4 levels at ratio 1/4; the last may stop short (stuck) on this small model.
    const size_t n = j["levels"].size();
    REQUIRE(n >= 4);
    REQUIRE(n <= 5);
    CHECK(j["out_of_core"]["block_passes"].get<int>() >= 2);
    CHECK(j["out_of_core"]["block_levels"] == 1);
    // In memory only when the in-core working set (410K for the input, besides the process's 16M) and 1 KiB
    // per quad fit the 100K above the 16M: the input, 1/4 and 1/16 levels are streamed, the levels of 100
    // quads or fewer are soups.
    const uint32_t targets[5] = {2928, 732, 183, 46, 11};
    for (size_t k = 0; k < n; ++k) {
        const nlohmann::json& l = j["levels"][k];
        INFO("level " << k);
        CHECK(l["hausdorff"].is_null());
        CHECK(l["in_memory"] == (l["quads"].get<uint32_t>() <= 100));
        CHECK(l["target"] == targets[k]);
        if (k <= 2) CHECK(l["reached"] == true);
    }
    CHECK(j["levels"][2]["in_memory"] == false);

    // The chain: one mesh per level, MSFT_lod on the finest node, the error marked as an estimate.
    const nlohmann::json g = test::gltf_json(out);
    REQUIRE(g["meshes"].size() == n);
    REQUIRE(g["nodes"][0]["extensions"]["MSFT_lod"]["ids"].size() == n - 1);
    CHECK_FALSE(g["nodes"][0]["extras"]["qlod"].contains("error_source"));
    for (size_t k = 1; k < n; ++k) CHECK(g["nodes"][k]["extras"]["qlod"].contains("error_source"));
    // Every primitive is Draco; a streamed level is one per chunk of 1024 quads (streamed_chunk_quads at this
    // budget: its minimum), in storage order, so the input's 2928 quads are three.
    for (size_t k = 0; k < n; ++k) {
        INFO("level " << k);
        const nlohmann::json& prims = g["meshes"][k]["primitives"];
        for (const nlohmann::json& p : prims) CHECK(p["extensions"].contains("KHR_draco_mesh_compression"));
        const uint32_t quads = j["levels"][k]["quads"].get<uint32_t>();
        if (j["levels"][k]["in_memory"] == false) CHECK(prims.size() == (quads + 1023) / 1024);
    }
    CHECK(g["meshes"][0]["primitives"].size() == 3);

    // Every level read back: quads, the summary's counts, validate(), counts decreasing to the targets.
    PolygonSoup input;
    REQUIRE(read_mesh(in, input));
    uint32_t prev = 0;
    for (size_t k = 0; k < n; ++k) {
        INFO("level " << k);
        PolygonSoup s;
        REQUIRE(read_gltf(dir.file("spot_lod" + std::to_string(k) + ".glb"), s));
        for (size_t f = 0; f < s.num_faces(); ++f) REQUIRE(s.face_size(f) == 4);
        CHECK(s.num_faces() == j["levels"][k]["quads"].get<size_t>());
        if (j["levels"][k]["reached"] == true) CHECK(s.num_faces() <= targets[k]);
        if (k == 0) {
            CHECK(s.num_faces() == input.num_faces());
            CHECK(s.num_vertices() == input.num_vertices());
        } else {
            CHECK(s.num_faces() < prev);
        }
        prev = uint32_t(s.num_faces());
        QuadStore st;
        BuildReport br;
        REQUIRE(build_store(s, st, br));
        CHECK(st.live_faces == s.num_faces());
        CHECK(br.nonmanifold_edges == 0);
        const Status v = validate(st);
        INFO(v.message());
        CHECK(v);
        // --obj-dir: the same level written from the store (streamed levels too): its quads are the glTF
        // level's, corner for corner up to the glTF's position quantisation and vertex order.
        PolygonSoup o;
        REQUIRE(read_mesh(lods + "/lod" + std::to_string(k) + ".obj", o));
        CHECK(o.num_faces() == s.num_faces());
        CHECK(o.num_vertices() == s.num_vertices());
        for (size_t f = 0; f < o.num_faces(); ++f) REQUIRE(o.face_size(f) == 4);
        QuadStore so;
        REQUIRE(build_store(o, so, br));
        CHECK(so.live_faces == o.num_faces());
        CHECK(validate(so));
        if (k == 0) CHECK(o.num_faces() == input.num_faces());
    }
    CHECK(!std::filesystem::exists(lods + "/lod" + std::to_string(n) + ".obj"));
    std::string output;
    const int vr = test::run_gltf_validator({out}, output);
    INFO(output);
    if (vr >= 0) CHECK(vr == 0);
}

TEST_CASE("qlod build --memory, file-backed: --threads 1 and 2 give the same bytes; fitting inputs unchanged", "[ooc]") {
    test::TempDir dir("ooc_threads");
    const std::string in = spot_ply(dir);
    if (in.empty()) return;
    const std::string scratch = dir.file("scratch");
    std::filesystem::create_directories(scratch);
    std::vector<std::string> bytes;
    for (const char* t : {"1", "2"}) {
        const std::string out = dir.file(std::string("t") + t + ".glb");
        std::vector<std::string> args = ooc_args(in, out, scratch);
        args.push_back("--threads");
        args.push_back(t);
        const test::CliResult r = test::run_qlod(args);
        INFO(r.err);
        REQUIRE(r.code == 0);
        bytes.push_back(test::slurp_file(out));
    }
    REQUIRE(!bytes[0].empty());
    CHECK(bytes[0] == bytes[1]);

    // A budget the input fits: the in-core path, the same file as without --memory.
    const std::string a = dir.file("a.glb"), b = dir.file("b.glb");
    REQUIRE(test::run_qlod({"build", in, "-o", a, "--hausdorff-samples", "20000"}).code == 0);
    const test::CliResult r = test::run_qlod({"build", in, "-o", b, "--memory", "1G", "--hausdorff-samples", "20000"});
    REQUIRE(r.code == 0);
    CHECK(r.err.find("scratch") == std::string::npos);
    CHECK(test::slurp_file(a) == test::slurp_file(b));
}

TEST_CASE("qlod build --memory, file-backed: errors remove the scratch directory and write nothing", "[ooc]") {
    test::TempDir dir("ooc_errors");
    const std::string in = spot_ply(dir);
    if (in.empty()) return;
    const std::string scratch = dir.file("scratch"), out = dir.file("spot.glb");
    std::filesystem::create_directories(scratch);

    // A target that cannot be reached with --strict: the chain is built, then refused (exit 7).
    std::vector<std::string> args = ooc_args(in, out, scratch);
    for (const char* a : {"--quads", "700,1", "--strict"}) args.push_back(a);
    // --quads excludes --ratio/--levels only; ooc_args gives neither.
    test::CliResult r = test::run_qlod(args);
    INFO(r.err);
    CHECK(r.code == 7);
    CHECK(r.err.find("nothing written (--strict)") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(out));
    CHECK(scratch_dirs(scratch) == 0);

    // A malformed body after a valid header: the ingest fails inside the scratch directory.
    const std::string bad = dir.file("bad.ply");
    {
        std::string t = test::slurp_file(in);
        t.resize(t.size() / 2);
        std::ofstream(bad, std::ios::binary) << t;
    }
    r = test::run_qlod(ooc_args(bad, out, scratch));
    CHECK(r.code != 0);
    CHECK(r.err.find("bad.ply") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(out));
    CHECK(scratch_dirs(scratch) == 0);

    // A triangle OBJ above the budget is streamed too, and refused at its first face that is not a quad.
    const std::string tri = dir.file("tris.obj");
    {
        std::ofstream t(tri);
        for (int i = 0; i < 2000; ++i) t << "v " << i << " " << (i % 7) << " 0\n";
        for (int i = 1; i + 2 <= 2000; ++i) t << "f " << i << " " << i + 1 << " " << i + 2 << "\n";
    }
    r = test::run_qlod(ooc_args(tri, out, scratch));
    CHECK(r.code == 3);
    CHECK(r.err.find(tri + ": face 0 has 3 vertices; the out-of-core path needs quads") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(out));
    CHECK(scratch_dirs(scratch) == 0);

    // An --obj-dir level that cannot be written (lod1.obj is a directory that holds a file): an I/O error
    // naming it, during the block passes; lod0.obj, written before, stays whole; no .glb, no scratch.
    const std::string lods = dir.file("lods");
    std::filesystem::create_directories(lods + "/lod1.obj");
    std::ofstream(lods + "/lod1.obj/keep") << "x";
    args = ooc_args(in, out, scratch);
    args.push_back("--obj-dir");
    args.push_back(lods);
    r = test::run_qlod(args);
    CHECK(r.code == 4);
    CHECK(r.err.find(lods + "/lod1.obj") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(out));
    CHECK(scratch_dirs(scratch) == 0);
    PolygonSoup lod0;
    CHECK(read_mesh(lods + "/lod0.obj", lod0));
    CHECK(lod0.num_faces() == 2928);
    const auto entries = std::distance(std::filesystem::directory_iterator(lods), std::filesystem::directory_iterator());
    CHECK(entries == 2);  // lod0.obj and the directory: no temporary left

    // --html is refused out of core before any work.
    args = ooc_args(in, out, scratch);
    args.push_back("--html");
    args.push_back(dir.file("r.html"));
    r = test::run_qlod(args);
    CHECK(r.code == 2);
    CHECK_FALSE(std::filesystem::exists(out));
    CHECK(scratch_dirs(scratch) == 0);
}

TEST_CASE("qlod build --memory, file-backed: spot as OBJ and as OFF streams into the same chain as the PLY", "[ooc]") {
    test::TempDir dir("ooc_text");
    const std::string ply = spot_ply(dir);
    if (ply.empty()) return;
    PolygonSoup s;
    REQUIRE(read_mesh(ply, s));
    const std::string obj = dir.file("spot.obj"), off = dir.file("spot.off"), scratch = dir.file("scratch");
    REQUIRE(write_mesh(obj, s));
    {
        std::ofstream o(off);
        o << "OFF\n" << s.num_vertices() << " " << s.num_faces() << " 0\n";
        o.precision(9);
        for (const Vec3f& p : s.positions) o << p.x << " " << p.y << " " << p.z << "\n";
        for (size_t f = 0; f < s.num_faces(); ++f) {
            o << "4";
            for (uint32_t c = s.face_start[f]; c < s.face_start[f + 1]; ++c) o << " " << s.corner_vert[c];
            o << "\n";
        }
    }
    std::filesystem::create_directories(scratch);
    std::vector<std::string> chains;
    for (const std::string& in : {ply, obj, off}) {
        INFO(in);
        const std::string out = dir.file(std::filesystem::path(in).extension().string().substr(1) + ".glb");
        const test::CliResult r = test::run_qlod(ooc_args(in, out, scratch));
        INFO(r.err);
        REQUIRE(r.code == 0);
        CHECK(r.err.find("streaming the input into scratch files") != std::string::npos);
        CHECK(r.err.find("read in core") == std::string::npos);
        CHECK(scratch_dirs(scratch) == 0);
        const nlohmann::json j = nlohmann::json::parse(r.out);
        CHECK(j["input_quads"] == 2928);
        CHECK(j["out_of_core"]["block_passes"].get<int>() >= 2);
        std::string levels;
        for (const nlohmann::json& l : j["levels"]) levels += std::to_string(l["quads"].get<uint32_t>()) + " ";
        chains.push_back(levels);
        // The glTF buffers (the JSON names the input): the same bytes whatever the input format.
        chains.push_back(std::to_string(test::gltf_json(out)["buffers"][0]["byteLength"].get<uint64_t>()));
    }
    CHECK(chains[0] == chains[2]);
    CHECK(chains[0] == chains[4]);
    CHECK(chains[1] == chains[3]);
    CHECK(chains[1] == chains[5]);
}
