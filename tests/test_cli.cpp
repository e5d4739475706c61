// SPDX-License-Identifier: MIT
// The command line as a bake system drives it: --json summaries on stdout (build, remesh, view, demo),
// --log-format json on stderr, --strict, ratios and fractions as percentages, progress lines (and the
// bar on a terminal: a pseudo-terminal here), -v and --quiet, option names shared across commands,
// --help examples (each one run as written, on the shared models) and --version.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "build_store.h"
#include "fixtures.h"
#include "gltf_test_util.h"
#include "mesh_io.h"
#include "run_cli.h"

using namespace qlod;
using qlod::test::run_qlod;

namespace {

// The store written as dir/name (its format from the extension); the path.
std::string write_store(const qlod::test::TempDir& dir, const QuadStore& s, const std::string& name) {
    PolygonSoup soup;
    store_to_soup(s, soup);
    const std::string path = dir.file(name);
    REQUIRE(write_mesh(path, soup));
    return path;
}

// A 48 x 24 torus (1152 quads, all valence 4) written as OBJ.
std::string write_torus(const qlod::test::TempDir& dir) {
    QuadStore s;
    make_torus(s, 48, 24);
    return write_store(dir, s, "torus.obj");
}

}  // namespace

TEST_CASE("build --json prints one summary object whose levels match the files", "[cli]") {
    qlod::test::TempDir dir("cli-json");
    const std::string in = write_torus(dir);
    auto r = run_qlod({"build", in, "-o", dir.file("t.glb"), "--levels", "3", "--obj-dir", dir.file("lods"), "--json",
                      "--hausdorff-samples", "20000"});
    INFO(r.err);
    REQUIRE(r.code == 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);  // stdout holds the summary and nothing else
    CHECK(j["ok"] == true);
    CHECK(j["exit"] == 0);
    CHECK(j["input_quads"] == 1152);
    REQUIRE(j["levels"].size() == 4);
    uint64_t sum = 0;
    for (size_t i = 0; i < 4; ++i) {
        const nlohmann::json& l = j["levels"][i];
        CHECK(l["level"] == i);
        PolygonSoup lod;
        REQUIRE(read_mesh(dir.file("lods/lod" + std::to_string(i) + ".obj"), lod));
        CHECK(l["quads"] == lod.num_faces());
        CHECK(l["bytes"].get<uint64_t>() > 0);
        CHECK(l["hausdorff_rel"].get<double>() >= 0);
        if (i > 0) CHECK(l["hausdorff"].get<double>() > 0);
        sum += l["bytes"].get<uint64_t>();
    }
    CHECK(j["levels"][0]["hausdorff_rel"].get<double>() < 1e-9);  // the cleaned input against itself
    CHECK(j["file_bytes"].get<uint64_t>() == std::filesystem::file_size(dir.file("t.glb")));
    CHECK(sum < j["file_bytes"].get<uint64_t>());
    CHECK(j["final_quads"] == j["levels"][3]["quads"]);
}

TEST_CASE("build --no-hausdorff measures nothing: null distances, the estimate in the extras, same levels", "[cli]") {
    qlod::test::TempDir dir("cli-no-hausdorff");
    const std::string in = write_torus(dir);
    auto m = run_qlod({"build", in, "-o", dir.file("m.glb"), "--levels", "3", "--json", "--hausdorff-samples", "2000"});
    auto r = run_qlod({"build", in, "-o", dir.file("t.glb"), "--levels", "3", "--json", "--no-hausdorff", "--report",
                       dir.file("r.json")});
    INFO(r.err);
    REQUIRE(m.code == 0);
    REQUIRE(r.code == 0);
    CHECK(r.err.find("Hausdorff distances not measured (--no-hausdorff") != std::string::npos);
    const nlohmann::json measured = nlohmann::json::parse(m.out), j = nlohmann::json::parse(r.out);
    REQUIRE(j["levels"].size() == 4);
    std::ifstream rf(dir.file("r.json"));
    const nlohmann::json report = nlohmann::json::parse(rf);
    CHECK(report["hausdorff"] == "not measured: --no-hausdorff");
    const nlohmann::json g = qlod::test::gltf_json(dir.file("t.glb"));
    for (size_t i = 0; i < 4; ++i) {
        INFO("level " << i);
        const nlohmann::json& l = j["levels"][i];
        CHECK(l["hausdorff"].is_null());
        CHECK(l["hausdorff_rel"].is_null());
        CHECK(report["levels"][i]["hausdorff"].is_null());
        // The same simplification: the measure only reads the levels.
        CHECK(l["quads"] == measured["levels"][i]["quads"]);
        CHECK(l["bytes"] == measured["levels"][i]["bytes"]);
        const nlohmann::json& x = g["nodes"][i]["extras"]["qlod"];
        if (i == 0) {
            CHECK_FALSE(x.contains("error_source"));
            CHECK(x["error_rel"] == 0.0);
        } else {
            CHECK(x["error_source"].get<std::string>().find("--no-hausdorff") != std::string::npos);
            CHECK(x["error_rel"].get<double>() == l["error_estimate"].get<double>());
            CHECK(x["error_rel"].get<double>() >= 0);
            CHECK(x["error_abs"].get<double>() >= x["error_rel"].get<double>());  // the torus' diagonal is > 1
        }
    }
    // It excludes what needs the distances.
    for (const auto& [other, value] : {std::pair<std::string, std::string>{"--html", dir.file("u.html")},
                                       {"--hausdorff-samples", "1000"}}) {
        INFO(other);
        auto u = run_qlod({"build", in, "-o", dir.file("u.glb"), "--no-hausdorff", other, value});
        CHECK(u.code == 2);
        CHECK(u.err.find("excludes") != std::string::npos);
        CHECK_FALSE(std::filesystem::exists(dir.file("u.glb")));
    }
}

TEST_CASE("build --strict makes an unreachable level an error and writes nothing", "[cli]") {
    qlod::test::TempDir dir("cli-strict");
    const std::string in = write_torus(dir);
    // A torus cannot go below a handful of quads: 1 is out of reach.
    auto lax = run_qlod({"build", in, "-o", dir.file("lax.obj"), "--quads", "100,1"});
    CHECK(lax.code == 0);
    CHECK(lax.err.find("not reached") != std::string::npos);
    CHECK(std::filesystem::exists(dir.file("lax.obj")));

    auto strict = run_qlod({"build", in, "-o", dir.file("strict.obj"), "--quads", "100,1", "--strict", "--json"});
    CHECK(strict.code == 7);
    CHECK(!std::filesystem::exists(dir.file("strict.obj")));
    const nlohmann::json j = nlohmann::json::parse(strict.out);
    CHECK(j["ok"] == false);
    CHECK(j["exit"] == 7);
    CHECK(j["error"].get<std::string>().find("target 1 not reached") != std::string::npos);
    CHECK(strict.err.find("--strict") != std::string::npos);
}

TEST_CASE("log format json writes one JSON object per stderr line", "[cli]") {
    qlod::test::TempDir dir("cli-logjson");
    const std::string in = write_torus(dir);
    auto r = run_qlod({"--log-format", "json", "build", in, "-o", dir.file("t.obj"), "--quads", "100,1"});
    REQUIRE(r.code == 0);
    const auto lines = r.err_lines();
    REQUIRE(lines.size() >= 2);  // the summary line and the "not reached" warning at least
    bool warned = false;
    for (const std::string& line : lines) {
        INFO(line);
        const nlohmann::json j = nlohmann::json::parse(line);
        REQUIRE(j.contains("time"));
        REQUIRE(j.contains("level"));
        REQUIRE(j.contains("msg"));
        CHECK(j["time"].get<std::string>().size() == 24);  // 2026-12-15T05:00:00.000Z
        warned = warned || (j["level"] == "warning" && j["msg"].get<std::string>().find("not reached") != std::string::npos);
    }
    CHECK(warned);
    auto bad = run_qlod({"--log-format", "xml", "build", in, "-o", dir.file("u.obj")});
    CHECK(bad.code == 2);
    CHECK(bad.err.find("--log-format must be text or json") != std::string::npos);
    // Command-line errors too are JSON lines (CLI11's own messages included), and still exit 2.
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"--log-format", "json", "build", in, "-o", dir.file("v.obj"), "--bogus"},
          std::vector<std::string>{"build", "--log-format=json"},
          std::vector<std::string>{"--log-format", "json", "build", in, "-o", dir.file("v.obj"), "--ratio", "2"},
          std::vector<std::string>{"--log-format", "json", "frobnicate"}}) {
        auto u = run_qlod(args);
        INFO(u.err);
        CHECK(u.code == 2);
        const auto ulines = u.err_lines();
        REQUIRE(ulines.size() == 1);
        const nlohmann::json j = nlohmann::json::parse(ulines[0]);
        CHECK(j["level"] == "error");
        CHECK(!j["msg"].get<std::string>().empty());
    }
}

TEST_CASE("ratio takes a percentage and a ratio outside (0 1) is a usage error", "[cli]") {
    qlod::test::TempDir dir("cli-ratio");
    const std::string in = write_torus(dir);
    auto a = run_qlod({"build", in, "-o", dir.file("a.obj"), "--ratio", "25%", "--levels", "2"});
    auto b = run_qlod({"build", in, "-o", dir.file("b.obj"), "--ratio", "0.25", "--levels", "2"});
    REQUIRE(a.code == 0);
    REQUIRE(b.code == 0);
    CHECK(qlod::test::slurp_file(dir.file("a.obj")) == qlod::test::slurp_file(dir.file("b.obj")));
    for (const char* bad : {"125%", "0", "1", "-0.5", "abc", "25%%"}) {
        auto r = run_qlod({"build", in, "-o", dir.file("c.obj"), "--ratio", bad});
        INFO(bad);
        CHECK(r.code == 2);
        CHECK(r.err.find("--ratio") != std::string::npos);
        CHECK(!std::filesystem::exists(dir.file("c.obj")));
    }
}

TEST_CASE("progress lines when stderr is not a terminal and quiet silences everything but errors", "[cli]") {
    qlod::test::TempDir dir("cli-progress");
    const std::string in = write_torus(dir);
    ::setenv("QLOD_PROGRESS_SECONDS", "0", 1);
    auto r = run_qlod({"build", in, "-o", dir.file("t.glb"), "--levels", "2", "--hausdorff-samples", "1000"});
    ::unsetenv("QLOD_PROGRESS_SECONDS");
    REQUIRE(r.code == 0);
    INFO(r.err);
    for (const char* phase : {"read", "simplify", "smooth", "measure", "write"})
        CHECK(r.err.find(std::string("qlod: info: ") + phase + ": ") != std::string::npos);
    CHECK(r.err.find("% done") != std::string::npos);
    CHECK(r.err.find("quads/s, memory ") != std::string::npos);
    CHECK(r.err.find('\r') == std::string::npos);  // no bar drawn into a file

    ::setenv("QLOD_PROGRESS_SECONDS", "0", 1);
    auto q = run_qlod({"--quiet", "build", in, "-o", dir.file("q.obj"), "--quads", "100,1"});
    ::unsetenv("QLOD_PROGRESS_SECONDS");
    CHECK(q.code == 0);
    CHECK(q.err.empty());
    CHECK(q.out.empty());
}

TEST_CASE("every command's help shows an example and version names the version", "[cli]") {
    for (const char* cmd : {"build", "remesh", "stats", "demo", "view"}) {
        auto r = run_qlod({cmd, "--help"});
        INFO(cmd);
        CHECK(r.code == 0);
        CHECK(r.out.find("Example") != std::string::npos);
        CHECK(r.out.find(std::string("qlod ") + cmd + " ") != std::string::npos);
    }
    auto top = run_qlod({"--help"});
    CHECK(top.code == 0);
    CHECK(top.out.find("Exit codes: 0 ok, 2 usage, 3 bad input, 4 I/O") != std::string::npos);
    auto v = run_qlod({"--version"});
    CHECK(v.code == 0);
    CHECK(v.out.rfind("qlod ", 0) == 0);
}

TEST_CASE("build --html writes the visual report of the levels it built", "[cli]") {
    qlod::test::TempDir dir("cli-html");
    const std::string in = write_torus(dir);
    auto r = run_qlod({"build", in, "-o", dir.file("t.glb"), "--levels", "2", "--html", dir.file("r.html"), "--json",
                      "--hausdorff-samples", "20000"});
    INFO(r.err);
    REQUIRE(r.code == 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const std::string page = qlod::test::slurp_file(dir.file("r.html"));
    REQUIRE(!page.empty());
    size_t rows = 0;
    for (size_t at = page.find("<tr data-level="); at != std::string::npos; at = page.find("<tr data-level=", at + 1)) {
        const size_t q = page.find("data-quads=\"", at);
        REQUIRE(q != std::string::npos);
        const uint64_t quads = std::stoull(page.substr(q + 12));
        CHECK(quads == j["levels"][rows]["quads"].get<uint64_t>());
        ++rows;
    }
    CHECK(rows == 3);
    CHECK(page.find("data-measure=\"angle\"") != std::string::npos);
    CHECK(page.find("data-measure=\"sj\"") != std::string::npos);
    CHECK(page.find("id=\"viewer-left-out\"") == std::string::npos);
    // --viewer-max-quads: the levels above it leave the viewer, not the table.
    const std::string last = std::to_string(j["levels"][2]["quads"].get<uint64_t>());
    auto v = run_qlod({"-q", "build", in, "-o", dir.file("v.glb"), "--levels", "2", "--html", dir.file("v.html"),
                      "--hausdorff-samples", "2000", "--viewer-max-quads", last});
    REQUIRE(v.code == 0);
    const std::string small = qlod::test::slurp_file(dir.file("v.html"));
    const size_t note = small.find("<p class=\"note\" id=\"viewer-left-out\">");
    REQUIRE(note != std::string::npos);
    const std::string line = small.substr(note, small.find("</p>", note) - note);
    CHECK(line.find("above " + last + " quads (<code>--viewer-max-quads</code>): input (") != std::string::npos);
    CHECK(line.find("level 1 (") != std::string::npos);
    CHECK(line.find("level 2 (") == std::string::npos);
    // A report path that cannot be written fails the build cleanly.
    auto bad = run_qlod({"build", in, "-o", dir.file("u.glb"), "--html", dir.file("no/such/dir/r.html")});
    CHECK(bad.code == 4);
    CHECK(bad.err.find("no/such/dir/r.html: cannot write: " + dir.file("no/such/dir") + ": No such file or directory") != std::string::npos);
    CHECK(!std::filesystem::exists(dir.file("u.glb")));  // refused before anything was written
}

TEST_CASE("remesh --json and --strict", "[cli]") {
    qlod::test::TempDir dir("cli-remesh");
    // A 12 x 12 grid of triangle pairs: 288 triangles, 864 quads after the split.
    const std::string in = dir.file("tris.obj");
    {
        std::ofstream f(in);
        for (int j = 0; j <= 12; ++j)
            for (int i = 0; i <= 12; ++i) f << "v " << i << ' ' << j << ' ' << 0.05 * ((i * 7 + j * 3) % 5) << '\n';
        for (int j = 0; j < 12; ++j)
            for (int i = 0; i < 12; ++i) {
                const int a = j * 13 + i + 1;
                f << "f " << a << ' ' << a + 1 << ' ' << a + 14 << "\nf " << a << ' ' << a + 14 << ' ' << a + 13 << '\n';
            }
    }
    auto r = run_qlod({"remesh", in, "-o", dir.file("q.obj"), "--quads", "200", "--json"});
    INFO(r.err);
    REQUIRE(r.code == 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    CHECK(j["ok"] == true);
    CHECK(j["input_faces"] == 288);
    CHECK(j["split_quads"] == 864);
    PolygonSoup q;
    REQUIRE(read_mesh(dir.file("q.obj"), q));
    CHECK(j["quads"] == q.num_faces());
    CHECK(j["within_5pct"] == (std::abs(double(q.num_faces()) - 200) <= 10));
    CHECK(j["sj_min"].get<double>() > 0);

    // 2000 quads cannot come from an 864-quad split: a warning, or with --strict exit 7 and no file.
    auto lax = run_qlod({"remesh", in, "-o", dir.file("lax.obj"), "--quads", "2000"});
    CHECK(lax.code == 0);
    CHECK(lax.err.find("more than 5% from the 2000 requested") != std::string::npos);
    auto strict = run_qlod({"remesh", in, "-o", dir.file("strict.obj"), "--quads", "2000", "--strict", "--json"});
    CHECK(strict.code == 7);
    CHECK(!std::filesystem::exists(dir.file("strict.obj")));
    CHECK(nlohmann::json::parse(strict.out)["exit"] == 7);
}

namespace {

// The example lines ("  qlod ...") of `qlod CMD --help` (cmd "": of `qlod --help`).
std::vector<std::string> help_examples(const std::string& cmd) {
    const qlod::test::CliResult r = cmd.empty() ? run_qlod({"--help"}) : run_qlod({cmd, "--help"});
    REQUIRE(r.code == 0);
    std::vector<std::string> lines;
    std::istringstream in(r.out);
    for (std::string l; std::getline(in, l);)
        if (l.rfind("  qlod ", 0) == 0) lines.push_back(l.substr(2));
    return lines;
}

// Runs one shell line in `dir` with the built qlod first on PATH; its exit status (pipefail).
int run_shell(const std::string& dir, const std::string& line, std::string& output) {
    const std::string bin = std::filesystem::path(qlod::test::qlod_binary()).parent_path().string();
    const std::string log = dir + "/.example.log";
    const std::string cmd = "cd '" + dir + "' && PATH='" + bin + "':\"$PATH\" bash -o pipefail -c '" + line + "' > '" +
                            log + "' 2>&1";
    const int rc = std::system(cmd.c_str());
    output = qlod::test::slurp_file(log);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST_CASE("every example in every command's help runs as written on the shared models", "[cli][models]") {
    if (qlod::test::model("quad/spot_quadrangulated.obj").empty()) return;
    qlod::test::TempDir dir("cli-examples");
    // The examples name the shared models by their file names, as a user in a folder of them would.
    for (const auto& sub : std::filesystem::directory_iterator(qlod::test::models_dir()))
        if (sub.is_directory())
            for (const auto& f : std::filesystem::directory_iterator(sub.path()))
                if (!std::filesystem::exists(dir.path / f.path().filename()))  // the first of two same names
                    std::filesystem::create_symlink(f.path(), dir.path / f.path().filename());
    const bool have_jq = std::system("command -v jq > /dev/null 2>&1") == 0;
    size_t ran = 0;
    // build before stats (stats compares with build's lods/lod1.obj), view after build.
    for (const char* cmd : {"demo", "build", "stats", "remesh", "view", ""}) {
        const std::vector<std::string> examples = help_examples(cmd);
        INFO(cmd);
        CHECK(!examples.empty());
        for (const std::string& line : examples) {
            INFO(line);
            CHECK(line.find('\'') == std::string::npos);  // run_shell quotes the line with '
            if (line.find("| jq") != std::string::npos && !have_jq) {
                WARN("jq not installed: not run: " << line);
                continue;
            }
            std::string out;
            const int code = run_shell(dir.path.string(), line, out);
            INFO(out);
            CHECK(code == 0);
            ++ran;
        }
    }
    CHECK(ran >= 13);
    // What the examples say they write is there.
    for (const char* f : {"qlod-demo/bumpy_torus.obj", "spot.glb", "spot.json", "spot_lod.obj", "lods/lod1.obj",
                          "blub.glb", "blub.html", "bigguy_lod.ply", "rocker_quads.obj", "amo_quads.obj",
                          "sword_quads.obj", "spot.html", "spot_summary.json"}) {
        INFO(f);
        CHECK(std::filesystem::exists(dir.file(f)));
    }
    for (const char* f : {"blub.json", "spot_summary.json"}) {
        INFO(f);
        CHECK(nlohmann::json::parse(qlod::test::slurp_file(dir.file(f)))["ok"] == true);
    }
}

TEST_CASE("options of the same meaning have the same name on every command", "[cli]") {
    // name -> the commands that take it (each must list it in --help).
    const std::vector<std::pair<std::string, std::vector<std::string>>> shared = {
        {"-o,--output", {"build", "remesh", "view", "demo"}},
        {"--json", {"build", "remesh", "stats", "view", "demo"}},
        {"--strict", {"build", "remesh"}},
        {"--quads", {"build", "remesh"}},
        {"--max-error", {"build", "remesh"}},
        {"--no-smooth", {"build", "remesh"}},
        {"--hausdorff-samples", {"build", "stats"}},
        {"--viewer-max-quads", {"build", "view"}},
    };
    std::map<std::string, std::string> help;
    for (const char* cmd : {"build", "remesh", "stats", "view", "demo"}) {
        const qlod::test::CliResult r = run_qlod({cmd, "--help"});
        REQUIRE(r.code == 0);
        help[cmd] = r.out;
    }
    for (const auto& [name, cmds] : shared)
        for (const std::string& cmd : cmds) {
            INFO(cmd << " " << name);
            CHECK(std::regex_search(help[cmd], std::regex("\\n  " + name + "[ ,\\n]")));
        }
    // Old or other spellings of those are gone from the help (kept only as hidden or secondary aliases).
    for (const auto& [cmd, text] : help) {
        INFO(cmd);
        CHECK(!std::regex_search(text, std::regex("\\n  --(samples|out|output-file|max-err|hd-samples)[ ,\\n]")));
    }
    // stats still takes --samples as an alias of --hausdorff-samples.
    qlod::test::TempDir dir("cli-names");
    const std::string in = write_torus(dir);
    for (const char* opt : {"--hausdorff-samples", "--samples"}) {
        INFO(opt);
        auto r = run_qlod({"stats", in, "--hausdorff", in, opt, "1000", "--json"});
        REQUIRE(r.code == 0);
        CHECK(nlohmann::json::parse(r.out)["hausdorff"]["a_samples"] == 1152 + 1000);
    }
}

TEST_CASE("fractions take a percentage: --max-error and --error-gate on build, --max-error on remesh", "[cli]") {
    qlod::test::TempDir dir("cli-fraction");
    const std::string in = write_torus(dir);
    const std::vector<std::string> base{"-q", "build", in, "--quads", "100", "--no-smooth"};
    auto build = [&](const std::string& out, std::vector<std::string> extra) {
        std::vector<std::string> a = base;
        a.push_back("-o");
        a.push_back(dir.file(out));
        a.insert(a.end(), extra.begin(), extra.end());
        auto r = run_qlod(a);
        INFO(r.err);
        REQUIRE(r.code == 0);
        return qlod::test::slurp_file(dir.file(out));
    };
    // A bound that stops the torus early, given both ways; without it the chain goes further.
    const std::string pct = build("pct.obj", {"--max-error", "0.05%"});
    const std::string dec = build("dec.obj", {"--max-error", "0.0005"});
    const std::string none = build("none.obj", {});
    CHECK(pct == dec);
    CHECK(pct != none);
    CHECK(build("gate.obj", {"--error-gate", "30%"}) == build("gate_dec.obj", {"--error-gate", "0.3"}));
    for (const char* bad : {"abc", "-1", "-5%", "1%%", "nan"}) {
        INFO(bad);
        auto r = run_qlod({"build", in, "-o", dir.file("bad.obj"), "--max-error", bad});
        CHECK(r.code == 2);
        CHECK(r.err.find("--max-error") != std::string::npos);
        CHECK(!std::filesystem::exists(dir.file("bad.obj")));
    }
    // remesh: the same forms (a split torus of triangles would do; the quad torus is split to 4608 quads).
    auto a = run_qlod({"-q", "remesh", in, "-o", dir.file("ra.obj"), "--max-error", "0.05%", "--no-smooth"});
    auto b = run_qlod({"-q", "remesh", in, "-o", dir.file("rb.obj"), "--max-error", "0.0005", "--no-smooth"});
    REQUIRE(a.code == 0);
    REQUIRE(b.code == 0);
    CHECK(qlod::test::slurp_file(dir.file("ra.obj")) == qlod::test::slurp_file(dir.file("rb.obj")));
    CHECK(run_qlod({"remesh", in, "-o", dir.file("rc.obj"), "--max-error", "x%"}).code == 2);
}

TEST_CASE("demo --json and view --json print one summary object on stdout", "[cli]") {
    qlod::test::TempDir dir("cli-json-more");
    auto d = run_qlod({"demo", "-o", dir.file("demo"), "--json"});
    INFO(d.err);
    REQUIRE(d.code == 0);
    const nlohmann::json dj = nlohmann::json::parse(d.out);
    CHECK(dj["ok"] == true);
    CHECK(dj["quads"] == 86400);
    CHECK(dj["triangles"] == 28800);
    CHECK(dj["stats"]["quads"] == 86400);
    CHECK(dj["output"] == dir.file("demo") + "/bumpy_torus.obj");
    CHECK(std::filesystem::exists(dir.file("demo/bumpy_torus.obj")));
    auto text = run_qlod({"-q", "demo", "-o", dir.file("demo")});
    CHECK(text.out.find("worst valence") != std::string::npos);  // without --json: the table

    const std::string in = write_torus(dir);
    auto b = run_qlod({"build", in, "-o", dir.file("t.glb"), "--levels", "2", "--json", "--hausdorff-samples", "2000"});
    REQUIRE(b.code == 0);
    const nlohmann::json bj = nlohmann::json::parse(b.out);
    auto v = run_qlod({"view", dir.file("t.glb"), "-o", dir.file("t.html"), "--json", "--viewer-max-quads", "1000"});
    INFO(v.err);
    REQUIRE(v.code == 0);
    const nlohmann::json vj = nlohmann::json::parse(v.out);
    CHECK(vj["ok"] == true);
    CHECK(vj["exit"] == 0);
    CHECK(vj["page_bytes"] == std::filesystem::file_size(dir.file("t.html")));
    REQUIRE(vj["levels"].size() == 3);
    for (size_t l = 0; l < 3; ++l) {
        INFO("level " << l);
        CHECK(vj["levels"][l]["quads"] == bj["levels"][l]["quads"]);
        CHECK(vj["levels"][l]["bytes"] == bj["levels"][l]["bytes"]);
        CHECK(vj["levels"][l]["figures"] == "recorded");
        CHECK(vj["levels"][l]["in_viewer"] == (vj["viewer"].get<bool>() && l > 0));  // 1152 quads > 1000
    }
    auto bad = run_qlod({"view", dir.file("missing.glb"), "-o", dir.file("m.html"), "--json"});
    CHECK(bad.code == 4);
    const nlohmann::json fj = nlohmann::json::parse(bad.out);
    CHECK(fj["ok"] == false);
    CHECK(fj["exit"] == 4);
    CHECK(fj["error"].get<std::string>().find("missing.glb") != std::string::npos);
}

TEST_CASE("verbose: -v adds debug lines, before or after the command", "[cli]") {
    qlod::test::TempDir dir("cli-verbose");
    const std::string in = write_torus(dir);
    auto plain = run_qlod({"build", in, "-o", dir.file("a.obj"), "--levels", "2"});
    auto before = run_qlod({"-v", "build", in, "-o", dir.file("b.obj"), "--levels", "2"});
    auto after = run_qlod({"build", in, "-o", dir.file("c.obj"), "--levels", "2", "--verbose"});
    REQUIRE(plain.code == 0);
    REQUIRE(before.code == 0);
    REQUIRE(after.code == 0);
    CHECK(plain.err.find("qlod: debug: ") == std::string::npos);
    CHECK(before.err.find("qlod: debug: level 1: smoothing") != std::string::npos);
    CHECK(after.err.find("qlod: debug: level 1: smoothing") != std::string::npos);
}

namespace {

// Runs `qlod args...` with stderr on a pseudo-terminal (raw mode: what the program writes is what
// arrives), stdout to /dev/null; returns everything written to the terminal and the exit code.
std::string run_on_pty(const std::vector<std::string>& args, int& code) {
    int master = -1, slave = -1;
    REQUIRE(::openpty(&master, &slave, nullptr, nullptr, nullptr) == 0);
    struct termios t {};
    REQUIRE(::tcgetattr(slave, &t) == 0);
    ::cfmakeraw(&t);
    REQUIRE(::tcsetattr(slave, TCSANOW, &t) == 0);
    std::vector<std::string> argv_s{qlod::test::qlod_binary()};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::close(master);
        const int null = ::open("/dev/null", O_RDWR);
        ::dup2(null, 0), ::dup2(null, 1), ::dup2(slave, 2);
        ::setenv("QLOD_PROGRESS_SECONDS", "0", 1);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    REQUIRE(pid > 0);
    ::close(slave);
    std::string got;
    char buf[4096];
    for (;;) {  // read until the child has closed its end (EIO), so it never blocks on a full terminal
        struct pollfd p {master, POLLIN, 0};
        if (::poll(&p, 1, 120000) <= 0) break;
        const ssize_t n = ::read(master, buf, sizeof buf);
        if (n <= 0) break;
        got.append(buf, size_t(n));
    }
    ::close(master);
    int status = 0;
    ::waitpid(pid, &status, 0);
    code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return got;
}

}  // namespace

TEST_CASE("progress on a terminal is one bar redrawn in place, no plain lines", "[cli][pty]") {
    qlod::test::TempDir dir("cli-pty");
    const std::string in = write_torus(dir);
    int code = -1;
    const std::string tty = run_on_pty({"build", in, "-o", dir.file("t.glb"), "--levels", "2", "--hausdorff-samples", "1000"}, code);
    INFO(tty);
    REQUIRE(code == 0);
    // "\rqlod: simplify [####......] 40 %  12.3k quads/s  20M\033[K", redrawn, then cleared.
    const std::regex bar("\\rqlod: (read|simplify|smooth|measure|write) \\[[#.]{30}\\] +[0-9]+ %  [0-9.]+[kM]? [a-zA-Z]+/s  [0-9.]+[BKMGT]\\x1b\\[K");
    const auto bars = std::distance(std::sregex_iterator(tty.begin(), tty.end(), bar), std::sregex_iterator());
    CHECK(bars >= 2);
    CHECK(tty.find("\rqlod: simplify [") != std::string::npos);
    CHECK(tty.find("\r\x1b[K") != std::string::npos);  // cleared before the next log line
    CHECK(tty.find("% done") == std::string::npos);    // the plain lines are for pipes and files
    CHECK(tty.find("1152 -> ") != std::string::npos);  // the summary log line still comes

    // JSON logs on a terminal: no bar, the progress as JSON lines.
    const std::string json_tty = run_on_pty({"--log-format", "json", "build", in, "-o", dir.file("u.obj"), "--levels", "2"}, code);
    REQUIRE(code == 0);
    CHECK(json_tty.find('\r') == std::string::npos);
    size_t progress_lines = 0;
    std::istringstream lines(json_tty);
    for (std::string line; std::getline(lines, line);) {
        INFO(line);
        const nlohmann::json j = nlohmann::json::parse(line);
        progress_lines += j["msg"].get<std::string>().find("% done") != std::string::npos;
    }
    CHECK(progress_lines >= 1);

    // --quiet on a terminal: nothing.
    const std::string quiet = run_on_pty({"--quiet", "build", in, "-o", dir.file("v.obj"), "--levels", "2"}, code);
    CHECK(code == 0);
    CHECK(quiet.empty());
}

// Failures the command cannot report itself: a usage error that CLI11 finds, and memory that runs out (a
// std::bad_alloc under RLIMIT_AS). Each is one "qlod: error:" line on stderr, its exit code class, the
// --json failure summary on stdout, and no output file; never a signal.
TEST_CASE("usage errors and exhausted memory: one error line, the exit class, the --json summary, no output", "[cli]") {
    qlod::test::TempDir dir("cli-fail");
    const std::string in = write_torus(dir);
    auto check_failure = [&](const qlod::test::CliResult& r, int code, bool json, const std::string& out) {
        INFO(r.err);
        CHECK(r.exited);
        CHECK(r.code == code);
        const auto lines = r.err_lines();
        REQUIRE(!lines.empty());
        CHECK(lines.back().rfind("qlod: error: ", 0) == 0);
        size_t errors = 0;
        for (const std::string& l : lines) errors += l.rfind("qlod: error: ", 0) == 0;
        CHECK(errors == 1);
        if (json) {
            INFO(r.out);
            const nlohmann::json j = nlohmann::json::parse(r.out);
            CHECK(j["ok"] == false);
            CHECK(j["exit"] == code);
            CHECK(!j["error"].get<std::string>().empty());
        } else {
            CHECK(r.out.empty());
        }
        CHECK(!std::filesystem::exists(out));
    };
    const std::string out = dir.file("o.glb");
    for (bool json : {false, true}) {
        INFO("--json " << json);
        std::vector<std::vector<std::string>> usage = {{"build", in, "-o", out, "--bogus"},
                                                       {"build", "-o", out},
                                                       {"build", in, "-o", out, "--hausdorff-samples", "10k"},
                                                       {"frobnicate"}};
        for (std::vector<std::string> args : usage) {
            if (json) args.push_back("--json");
            check_failure(run_qlod(args), 2, json, out);
        }
    }
    // Memory: a 600 x 600 grid (360,000 quads) under an address space of 80 MB (the torus above builds in
    // under 40). Not under AddressSanitizer, which reserves terabytes of address space at start.
    if (qlod::test::under_asan()) {
        std::printf("usage errors and exhausted memory: the RLIMIT_AS part skipped under AddressSanitizer\n");
        return;
    }
    QuadStore g;
    make_grid(g, 600, 600);
    const std::string big = write_store(dir, g, "grid.obj");
    qlod::test::CliOptions lim;
    lim.address_space = 80ull << 20;
    check_failure(run_qlod({"build", big, "-o", out}, lim), 5, false, out);
    const qlod::test::CliResult r = run_qlod({"build", big, "-o", out, "--json"}, lim);
    check_failure(r, 5, true, out);
    CHECK(r.err.find("out of memory") != std::string::npos);
    // The same build without the limit succeeds (the failure was the limit's).
    lim.address_space = 0;
    CHECK(run_qlod({"-q", "build", in, "-o", out}, lim).code == 0);
}

TEST_CASE("build --quads out of order is taken finest first, with a warning", "[cli]") {
    qlod::test::TempDir dir("cli-quads");
    const std::string in = write_torus(dir);
    auto a = run_qlod({"build", in, "-o", dir.file("a.obj"), "--quads", "100,400,100"});
    auto b = run_qlod({"build", in, "-o", dir.file("b.obj"), "--quads", "400,100"});
    INFO(a.err);
    REQUIRE(a.code == 0);
    REQUIRE(b.code == 0);
    CHECK(a.err.find("qlod: warning: build: --quads taken as 400,100 (finest first, repeats dropped)") != std::string::npos);
    CHECK(b.err.find("--quads taken as") == std::string::npos);
    CHECK(qlod::test::slurp_file(dir.file("a.obj")) == qlod::test::slurp_file(dir.file("b.obj")));
}
