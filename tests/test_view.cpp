// SPDX-License-Identifier: MIT
// The HTML report (formats/html_report.h) and `qlod view` (tools/cmd_view.cpp): the page's table and
// SVG histograms on hand-made levels (exact counts), read_gltf_lods() on chains `qlod build` wrote
// (.glb and .gltf, one soup per MSFT_lod node, bytes = extras.qlod.bytes), pair_triangles() on a
// triangulated grid, `qlod view` on the spot chain (one row per level with the file's quads,
// histogram totals = corners and quads), and bad input (one error line, no output file). The page in
// a real browser: tests/clients/view.mjs, run by the last test here.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "client_runner.h"
#include "gltf_lods.h"
#include "gltf_test_util.h"
#include "html_report.h"
#include "metrics.h"
#include "pair_triangles.h"
#include "run_cli.h"
#include "support.h"
#include "viewer_bundle.h"

using nlohmann::json;
using qlod::PolygonSoup;
namespace fs = std::filesystem;

namespace {

// A w x h grid of unit squares in the z = 0 plane, counter-clockwise seen from +z.
PolygonSoup grid(uint32_t w, uint32_t h) {
    PolygonSoup s;
    for (uint32_t y = 0; y <= h; ++y)
        for (uint32_t x = 0; x <= w; ++x) s.positions.push_back({float(x), float(y), 0});
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const uint32_t a = y * (w + 1) + x;
            const uint32_t q[4] = {a, a + 1, a + w + 2, a + w + 1};
            s.add_face(q, 4);
        }
    return s;
}

// The attribute values of every match of `attr="..."` inside the elements matched by `element_re`.
struct Svg {
    std::string measure;
    size_t level = 0;
    uint64_t total = 0;
    std::vector<uint64_t> counts;  // per rect.bar
};

std::vector<Svg> histograms(const std::string& page) {
    std::vector<Svg> out;
    const std::regex svg_re("<svg class=\"hist\" data-measure=\"(\\w+)\" data-level=\"(\\d+)\" data-total=\"(\\d+)\"");
    const std::regex bar_re("<rect class=\"bar\" data-count=\"(\\d+)\"");
    for (auto it = std::sregex_iterator(page.begin(), page.end(), svg_re); it != std::sregex_iterator(); ++it) {
        Svg s;
        s.measure = (*it)[1];
        s.level = std::stoul((*it)[2]);
        s.total = std::stoull((*it)[3]);
        const size_t begin = size_t(it->position()), end = page.find("</svg>", begin);
        const std::string body = page.substr(begin, end - begin);
        for (auto b = std::sregex_iterator(body.begin(), body.end(), bar_re); b != std::sregex_iterator(); ++b)
            s.counts.push_back(std::stoull((*b)[1]));
        out.push_back(s);
    }
    return out;
}

// data-quads of the table rows, in order.
std::vector<uint64_t> table_quads(const std::string& page) {
    std::vector<uint64_t> q;
    const std::regex row_re("<tr data-level=\"(\\d+)\" data-quads=\"(\\d+)\"");
    for (auto it = std::sregex_iterator(page.begin(), page.end(), row_re); it != std::sregex_iterator(); ++it) {
        CHECK(std::stoul((*it)[1]) == q.size());
        q.push_back(std::stoull((*it)[2]));
    }
    return q;
}

// The glTF node of every level, finest first (the scene's root, then its MSFT_lod ids).
std::vector<size_t> level_nodes(const json& doc) {
    std::vector<size_t> nodes{doc["scenes"][0]["nodes"][0].get<size_t>()};
    for (const json& id : doc["nodes"][nodes[0]]["extensions"]["MSFT_lod"]["ids"]) nodes.push_back(id.get<size_t>());
    return nodes;
}

std::vector<uint64_t> extras_quads(const json& doc) {
    std::vector<uint64_t> q;
    for (size_t n : level_nodes(doc)) q.push_back(doc["nodes"][n]["extras"]["qlod"]["quads"].get<uint64_t>());
    return q;
}

void build(std::vector<std::string> args) {
    args.insert(args.begin(), {"-q", "build"});
    const qlod::test::CliResult r = qlod::test::run_qlod(args);
    INFO(r.err);
    REQUIRE(r.code == 0);
}

std::string slurp(const std::string& p) { return qlod::test::slurp_file(p); }

uint64_t sum(const std::vector<uint64_t>& v) {
    uint64_t s = 0;
    for (uint64_t x : v) s += x;
    return s;
}

}  // namespace

TEST_CASE("html report: table rows, histogram bars and totals of hand-made levels", "[view]") {
    const PolygonSoup a = grid(3, 2), b = grid(1, 1);
    qlod::HtmlReportInput in;
    in.title = "grid <chain>";
    in.levels.resize(2);
    in.levels[0].soup = &a;
    in.levels[1].soup = &b;
    in.levels[1].error_abs = 0.5;
    in.levels[1].error_rel = 0.125;
    in.levels[1].bytes = 1234;
    std::string page;
    REQUIRE(qlod::html_report(in, page));
    CHECK(page.find("<title>grid &lt;chain&gt;</title>") != std::string::npos);
    CHECK(table_quads(page) == std::vector<uint64_t>{6, 1});
    // The columns issue 8 asks for, and level 0's row holding its figures in that order.
    for (const char* th : {"Quads", "% ideal", "Worst valence", "Mean SJ", "Min SJ", "Hausdorff", "Hausdorff / diag", "Bytes"}) {
        INFO(th);
        CHECK(page.find(std::string("<th>") + th + "</th>") != std::string::npos);
    }
    {
        const qlod::MeshStats st = qlod::compute_stats(a);
        char ideal[32];
        std::snprintf(ideal, sizeof ideal, "%.1f", st.ideal_pct);
        CHECK(st.ideal_pct > 0);
        CHECK(st.ideal_pct < 100);  // the grid's corners have valence 2
        const std::string row = "<tr data-level=\"0\" data-quads=\"6\"><td>input</td><td>6</td><td>0</td><td>12</td><td>" +
                                std::string(ideal) + "</td><td>" + std::to_string(st.worst_valence) +
                                "</td><td>1.000</td><td>1.000</td>";
        INFO(row);
        CHECK(page.find(row) != std::string::npos);
    }
    CHECK(page.find("<td>1234</td>") != std::string::npos);
    CHECK(page.find("<td>12.500 %</td>") != std::string::npos);  // error_rel as a percentage of the diagonal
    const std::vector<Svg> h = histograms(page);
    REQUIRE(h.size() == 4);  // angle x 2 levels, then sj x 2 levels
    for (size_t i = 0; i < 4; ++i) {
        INFO("chart " << i);
        CHECK(h[i].measure == (i < 2 ? "angle" : "sj"));
        CHECK(h[i].level == i % 2);
        CHECK(h[i].counts.size() == (i < 2 ? 18u : 20u));  // StatsSettings' default bins
        CHECK(sum(h[i].counts) == h[i].total);
    }
    // Every corner of a square is 90 degrees: bin [90, 100); every scaled Jacobian is 1: the last bin.
    CHECK(h[0].total == 24);
    CHECK(h[0].counts[9] == 24);
    CHECK(h[1].total == 4);
    CHECK(h[2].total == 6);
    CHECK(h[2].counts[19] == 6);
    CHECK(h[3].total == 1);
    // The input's outline over level 1's two charts (Fig. 7 compares the two distributions), not over its own.
    size_t outlines = 0;
    for (size_t at = page.find("<path class=\"ref\""); at != std::string::npos; at = page.find("<path class=\"ref\"", at + 1))
        ++outlines;
    CHECK(outlines == 2);
    // The viewer data: one entry per level with its triangles (2 per quad) and quad edges (no diagonal).
    if (qlod::html_viewer_available()) {
        const size_t at = page.find("<script type=\"application/json\" id=\"qlod-levels\">");
        REQUIRE(at != std::string::npos);
        const size_t from = page.find('>', at) + 1;
        const json meta = json::parse(page.substr(from, page.find("</script>", from) - from));
        REQUIRE(meta.size() == 2);
        CHECK(meta[0]["triangles"] == 12);
        CHECK(meta[0]["edges"] == 17);  // 3x2 grid: 4*2 horizontal + 3*3 vertical... = 3*3 + 4*2
        CHECK(meta[0]["vertices"] == 12);
        CHECK(meta[1]["edges"] == 4);
        CHECK(meta[1]["data"].get<std::string>().size() == (4 * 12 + 2 * 12 + 4 * 8 + 2) / 3 * 4);
        CHECK(page.find("id=\"viewer-left-out\"") == std::string::npos);
        // Above viewer_max_quads a level is left out of the viewer only: its row and charts stay.
        in.viewer_max_quads = 5;
        REQUIRE(qlod::html_report(in, page));
        CHECK(table_quads(page) == std::vector<uint64_t>{6, 1});
        CHECK(histograms(page).size() == 4);
        const size_t at2 = page.find("<script type=\"application/json\" id=\"qlod-levels\">");
        REQUIRE(at2 != std::string::npos);
        const size_t from2 = page.find('>', at2) + 1;
        const json kept = json::parse(page.substr(from2, page.find("</script>", from2) - from2));
        REQUIRE(kept.size() == 1);
        CHECK(kept[0]["quads"] == 1);
        CHECK(page.find("id=\"level\" min=\"0\" max=\"0\"") != std::string::npos);
        CHECK(page.find("above 5 quads (<code>--viewer-max-quads</code>): input (6 quads).") != std::string::npos);
        in.viewer_max_quads = 0;  // no limit
        REQUIRE(qlod::html_report(in, page));
        CHECK(page.find("id=\"viewer-left-out\"") == std::string::npos);
    } else {
        CHECK(page.find("Viewer unavailable") != std::string::npos);
    }
}

TEST_CASE("html report: a level without a mesh is a usage error, nothing written", "[view]") {
    qlod::test::TempDir dir("view");
    qlod::HtmlReportInput in;
    in.levels.resize(1);
    const qlod::Status s = qlod::write_html_report(in, dir.file("r.html"));
    CHECK(s.kind() == qlod::ErrorKind::usage);
    CHECK_FALSE(fs::exists(dir.file("r.html")));
}

TEST_CASE("viewer bundle: the compiled-in string is the esbuild bundle", "[view]") {
    const fs::path bundle = fs::path(qlod::test::qlod_binary()).parent_path() / "view/viewer_bundle.js";
    if (!qlod::html_viewer_available()) {
        WARN("skipped: no viewer bundle in this build (QLOD_VIEWER off, or esbuild/three absent at configure time)");
        return;
    }
    REQUIRE(fs::exists(bundle));
    CHECK(std::string(qlod::viewer_bundle_js()) == slurp(bundle.string()));
}

TEST_CASE("pair_triangles: a triangulated grid gives its quads back", "[view]") {
    // 4x3 grid, each square cut along a diagonal, the direction alternating (the shorter one is a tie).
    const PolygonSoup q = grid(4, 3);
    PolygonSoup t;
    for (size_t i = 0; i < q.num_vertices(); ++i) t.positions.push_back(q.positions[i]);
    for (size_t f = 0; f < q.num_faces(); ++f) {
        const uint32_t* v = q.face(f);
        const uint32_t a[3] = {v[0], v[1], v[2]}, b[3] = {v[0], v[2], v[3]};
        const uint32_t c[3] = {v[1], v[2], v[3]}, d[3] = {v[1], v[3], v[0]};
        if (f % 2) t.add_face(c, 3), t.add_face(d, 3);
        else t.add_face(a, 3), t.add_face(b, 3);
    }
    PolygonSoup out;
    const qlod::PairTrianglesResult r = qlod::pair_triangles(t, out);
    CHECK(r.quads == 12);
    CHECK(r.triangles_left == 0);
    REQUIRE(out.num_faces() == 12);
    // Same quads as cyclic vertex sequences.
    auto canon = [](const PolygonSoup& s) {
        std::vector<std::vector<uint32_t>> fs;
        for (size_t f = 0; f < s.num_faces(); ++f) {
            std::vector<uint32_t> v(s.face(f), s.face(f) + s.face_size(f));
            std::rotate(v.begin(), std::min_element(v.begin(), v.end()), v.end());
            fs.push_back(v);
        }
        std::sort(fs.begin(), fs.end());
        return fs;
    };
    CHECK(canon(out) == canon(q));
}

TEST_CASE("read_gltf_lods: every MSFT_lod level of a .glb and a .gltf chain", "[view]") {
    const std::string in = qlod::test::model("quad/spot_quadrangulated.obj");
    if (in.empty()) return;
    qlod::test::TempDir dir("view");
    for (const char* name : {"spot.glb", "spot.gltf"}) {
        INFO(name);
        const std::string out = dir.file(name);
        build({in, "-o", out, "--keep-quads", "--hausdorff-samples", "2000"});
        const json doc = qlod::test::gltf_json(out);
        const std::vector<uint64_t> quads = extras_quads(doc);
        std::vector<qlod::GltfLod> levels;
        const qlod::Status s = qlod::read_gltf_lods(out, levels);
        INFO(s.message());
        REQUIRE(s);
        REQUIRE(levels.size() == doc["nodes"].size());
        REQUIRE(levels.size() >= 3);
        for (size_t l = 0; l < levels.size(); ++l) {
            INFO("level " << l);
            uint64_t q = 0;
            for (size_t f = 0; f < levels[l].soup.num_faces(); ++f) q += levels[l].soup.face_size(f) == 4;
            CHECK(q == quads[l]);
            CHECK(levels[l].soup.num_faces() == quads[l]);
            CHECK(levels[l].extras["quads"] == quads[l]);
            CHECK(levels[l].bytes == levels[l].extras["bytes"].get<uint64_t>());
            if (l > 0) CHECK(quads[l] < quads[l - 1]);
        }
        CHECK(levels[0].soup.num_faces() == 2928);  // the spot model's quads, level 0 being the input

        // The same chain in a directory whose name needs percent-encoding in a URI: the levels' buffers
        // are still found (.gltf: its .bin files move along).
        const fs::path odd = dir.path / "a b%20c";
        fs::create_directories(odd);
        for (const fs::directory_entry& e : fs::directory_iterator(dir.path))
            if (e.is_regular_file() && e.path().stem() == "spot")
                fs::copy_file(e.path(), odd / e.path().filename(), fs::copy_options::overwrite_existing);
        for (const fs::directory_entry& e : fs::directory_iterator(dir.path))
            if (e.is_regular_file() && e.path().extension() == ".bin")
                fs::copy_file(e.path(), odd / e.path().filename(), fs::copy_options::overwrite_existing);
        std::vector<qlod::GltfLod> moved;
        const qlod::Status m = qlod::read_gltf_lods((odd / name).string(), moved);
        INFO(m.message());
        REQUIRE(m);
        REQUIRE(moved.size() == levels.size());
        for (size_t l = 0; l < levels.size(); ++l) CHECK(moved[l].soup.num_faces() == quads[l]);
    }
}

TEST_CASE("qlod view: the spot chain's page has one row per level with the file's quads", "[view]") {
    const std::string in = qlod::test::model("quad/spot_quadrangulated.obj");
    if (in.empty()) return;
    qlod::test::TempDir dir("view");
    for (const bool keep : {true, false}) {
        const std::string glb = dir.file(keep ? "q.glb" : "t.glb");
        std::vector<std::string> args{in, "-o", glb, "--hausdorff-samples", "2000"};
        if (keep) args.push_back("--keep-quads");
        build(args);
        const json doc = qlod::test::gltf_json(glb);
        const std::vector<uint64_t> quads = extras_quads(doc);
        // Recorded figures (extras.qlod.stats), then the file's geometry measured (quads rebuilt from the
        // triangle pairs when the file has no FB_ngon_encoding: the same counts on every spot level).
        for (const bool remeasure : {false, true}) {
            INFO((keep ? "--keep-quads" : "triangles") << (remeasure ? ", --remeasure" : ""));
            const std::string html = dir.file("r.html");
            std::vector<std::string> v{"view", glb, "-o", html};
            if (remeasure) v.push_back("--remeasure");
            const qlod::test::CliResult r = qlod::test::run_qlod(v);
            INFO(r.err);
            REQUIRE(r.code == 0);
            CHECK(r.err.find("rebuilt from its triangles") == std::string::npos);  // no quad count mismatch
            const std::string page = slurp(html);
            CHECK(table_quads(page) == quads);
            CHECK(page.find(remeasure ? "measured on the file's geometry" : "as qlod build recorded") != std::string::npos);
            const std::vector<Svg> h = histograms(page);
            REQUIRE(h.size() == 2 * quads.size());
            for (const Svg& s : h) {
                INFO(s.measure << " level " << s.level);
                CHECK(sum(s.counts) == s.total);
                CHECK(s.total == (s.measure == "angle" ? 4 : 1) * quads[s.level]);  // no degenerate quad in spot
                if (!remeasure) {
                    const json& rec = doc["nodes"][level_nodes(doc)[s.level]]["extras"]["qlod"]["stats"][s.measure + "_hist"]["counts"];
                    CHECK(s.counts == rec.get<std::vector<uint64_t>>());
                }
            }
        }
    }
}

TEST_CASE("qlod view: bad input gives one error line and no page", "[view]") {
    qlod::test::TempDir dir("view");
    const std::string html = dir.file("r.html");
    auto one_error = [&](const std::vector<std::string>& args, int code, const std::string& what) {
        const qlod::test::CliResult r = qlod::test::run_qlod(args);
        INFO(r.err);
        CHECK(r.code == code);
        CHECK(r.err_lines().size() == 1);
        CHECK(r.err.find(what) != std::string::npos);
        CHECK_FALSE(fs::exists(html));
    };
    one_error({"view", dir.file("missing.glb"), "-o", html}, 4, "missing.glb");
    {
        std::ofstream(dir.file("junk.glb")) << "this is not glTF";
    }
    one_error({"view", dir.file("junk.glb"), "-o", html}, 3, "junk.glb");
    // An MSFT_lod id that is no node.
    const std::string quad_bin = dir.file("q.bin");
    {
        const float pos[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
        const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
        std::ofstream f(quad_bin, std::ios::binary);
        f.write(reinterpret_cast<const char*>(pos), sizeof pos);
        f.write(reinterpret_cast<const char*>(idx), sizeof idx);
    }
    json doc = {
        {"asset", {{"version", "2.0"}}},
        {"buffers", {{{"uri", "q.bin"}, {"byteLength", 72}}}},
        {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}}, {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 24}}}},
        {"accessors",
         {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
          {{"bufferView", 1}, {"componentType", 5125}, {"count", 6}, {"type", "SCALAR"}}}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
        {"nodes", {{{"mesh", 0}, {"extensions", {{"MSFT_lod", {{"ids", {7}}}}}}}}},
        {"scenes", {{{"nodes", {0}}}}},
        {"scene", 0}};
    {
        std::ofstream(dir.file("badlod.gltf")) << doc.dump();
    }
    one_error({"view", dir.file("badlod.gltf"), "-o", html}, 3, "MSFT_lod.ids[0]");
    one_error({"view", dir.file("badlod.gltf"), "-o", dir.file("r.txt")}, 2, "html");

    // Any other mesh format: one level.
    {
        std::ofstream(dir.file("sq.obj")) << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    }
    const qlod::test::CliResult o = qlod::test::run_qlod({"-q", "view", dir.file("sq.obj"), "-o", html});
    INFO(o.err);
    REQUIRE(o.code == 0);
    CHECK(table_quads(slurp(html)) == std::vector<uint64_t>{1});
    fs::remove(html);

    // Without MSFT_lod: one level, its two triangles paired into the quad.
    doc["nodes"][0].erase("extensions");
    {
        std::ofstream(dir.file("one.gltf")) << doc.dump();
    }
    const qlod::test::CliResult r = qlod::test::run_qlod({"-q", "view", dir.file("one.gltf"), "-o", html});
    INFO(r.err);
    REQUIRE(r.code == 0);
    const std::string page = slurp(html);
    CHECK(table_quads(page) == std::vector<uint64_t>{1});
    CHECK(histograms(page).size() == 2);
}

TEST_CASE("qlod view: the page in headless Chromium (tests/clients/view.mjs)", "[view][clients]") {
    const std::string in = qlod::test::model("quad/spot_quadrangulated.obj");
    if (in.empty()) return;
    if (!qlod::html_viewer_available()) {
        WARN("skipped: this build has no viewer bundle");
        return;
    }
    qlod::test::TempDir dir("view");
    const std::string glb = dir.file("spot.glb"), html = dir.file("spot.html");
    build({in, "-o", glb, "--hausdorff-samples", "2000"});
    const qlod::test::CliResult v = qlod::test::run_qlod({"-q", "view", glb, "-o", html});
    INFO(v.err);
    REQUIRE(v.code == 0);
    json res;
    if (!qlod::test::run_client("view.mjs", html, qlod::test::client_shots_dir(), res)) return;
    const std::vector<uint64_t> quads = extras_quads(qlod::test::gltf_json(glb));
    REQUIRE(res["levels"].size() == quads.size());
    for (size_t l = 0; l < quads.size(); ++l) {
        INFO("level " << l);
        CHECK(res["levels"][l]["quads"] == quads[l]);
        CHECK(res["levels"][l]["lit"].get<int>() > 720 * 480 / 100);
    }
}

// A chain built without measuring Hausdorff (--no-hausdorff; out of core likewise) records the simplifier's
// estimate marked by error_source: `qlod view` shows it marked as an estimate ("≈" and a note), and its
// --json gives it as error_estimate_rel, not hausdorff_rel; a measured chain's page (view's, and
// `qlod build --html`'s, which needs the measure) has no such mark.
TEST_CASE("qlod view: an estimated error is marked as one, not shown as Hausdorff", "[view]") {
    const std::string in = qlod::test::model("quad/spot_quadrangulated.obj");
    if (in.empty()) return;
    qlod::test::TempDir dir("view");
    for (const bool measured : {false, true}) {
        INFO((measured ? "measured" : "--no-hausdorff"));
        const std::string glb = dir.file(measured ? "m.glb" : "e.glb"), built_html = dir.file("b.html");
        std::vector<std::string> args{in, "-o", glb};
        if (measured) args.insert(args.end(), {"--hausdorff-samples", "2000", "--html", built_html});
        else args.push_back("--no-hausdorff");
        build(args);
        const std::string html = dir.file("v.html");
        const qlod::test::CliResult r = qlod::test::run_qlod({"view", glb, "-o", html, "--json"});
        INFO(r.err);
        REQUIRE(r.code == 0);
        const json j = json::parse(r.out);
        REQUIRE(j["levels"].size() >= 3);
        for (size_t l = 1; l < j["levels"].size(); ++l) {
            INFO("level " << l);
            const json& row = j["levels"][l];
            CHECK(row.contains("hausdorff_rel") == measured);
            CHECK(row.contains("error_estimate_rel") == !measured);
        }
        std::vector<std::string> pages{slurp(html)};
        if (measured) pages.push_back(slurp(built_html));
        for (const std::string& page : pages) {
            CHECK((page.find("id=\"estimate-note\"") != std::string::npos) == !measured);
            CHECK((page.find("<td class=\"estimate\"") != std::string::npos) == !measured);
        }
    }
}
