// SPDX-License-Identifier: MIT
// qlod remesh (remesh.h, tools/cmd_remesh.cpp) through the binary: tri/rocker-arm.obj to 5000 quads,
// both variants: quad-only output within 5 % of the count, no inverted quad, close to the input
// (Hausdorff); --max-error; bad arguments give the usage exit code and write nothing; qlod build smooths
// its levels unless --no-smooth.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "closest_point.h"
#include "hausdorff.h"
#include "mesh_io.h"
#include "metrics.h"
#include "remesh.h"
#include "run_cli.h"
#include "support.h"

using namespace qlod;

namespace {

size_t negative_quads(const PolygonSoup& m) {
    size_t n = 0;
    for (size_t f = 0; f < m.num_faces(); ++f) {
        const uint32_t* q = m.face(f);
        if (m.face_size(f) == 4)
            n += quad_scaled_jacobian(to_d(m.positions[q[0]]), to_d(m.positions[q[1]]), to_d(m.positions[q[2]]),
                                      to_d(m.positions[q[3]])) < 0;
    }
    return n;
}

}  // namespace

TEST_CASE("remesh CLI: rocker-arm to 5000 quads, direct and quarter", "[remesh][models]") {
    const std::string path = test::model("tri/rocker-arm.obj");
    if (path.empty()) return;
    test::TempDir dir("remesh");
    PolygonSoup in;
    REQUIRE(read_mesh(path, in));
    for (const char* variant : {"direct", "quarter"}) {
        const std::string out = dir.file(std::string("rocker_") + variant + ".obj");
        const test::CliResult r = test::run_qlod({"remesh", path, "-o", out, "--quads", "5000", "--variant", variant});
        INFO(variant << ": " << r.err);
        REQUIRE(r.exited);
        REQUIRE(r.code == 0);
        PolygonSoup m;
        REQUIRE(read_mesh(out, m));
        const MeshStats st = compute_stats(m);
        CHECK(st.quads == st.faces);
        CHECK(std::abs(double(st.quads) - 5000) <= 250);
        // No inverted quad in either variant (the quarter variant's second split made 5 of folded coarse
        // quads; the untangling step repairs them, smooth.h).
        CHECK(st.sj_min >= 0);
        CHECK(negative_quads(m) == 0);
        CHECK(st.nonmanifold_edges == 0);
        CHECK(st.genus == compute_stats(in).genus);
        HausdorffSettings hs;
        hs.face_samples = 50000;
        const HausdorffResult hd = hausdorff(in, m, hs);
        // QuadriFlow: 0.90 % at this count (issue 5); direct measured 0.77 %, quarter 0.74 %.
        CHECK(hd.max_rel < (std::string(variant) == "direct" ? 0.01 : 0.03));
        // The quarter variant puts every vertex of the second split on the input, crease and corner
        // vertices too (they used to keep the split's smoothed position: worst vertex 0.84 % of the
        // diagonal off the surface, now 0.51 %; direct 0.34 %).
        SurfaceProjector surface;
        surface.build(in);
        double worst = 0;
        for (size_t v = 0; v < m.num_vertices(); ++v) {
            const Vec3d p = to_d(m.positions[v]);
            worst = std::max(worst, norm(surface.closest(p) - p));
        }
        // Session 17 (the exact quadrics, quadric.h): the quarter variant's QMS level differs and its worst
        // vertex is 0.86 % off (a vertex whose projection would fold a quad stays where the split put it);
        // over six storage orders its Hausdorff median is 1.37 % against 0.97 % with the float quadrics
        // (README Remeshing).
        CHECK(worst < (std::string(variant) == "direct" ? 0.0065 : 0.0095) * hd.diagonal);
    }
}

TEST_CASE("remesh CLI: --max-error stops QMS at the error bound", "[remesh][models]") {
    const std::string path = test::model("tri/rocker-arm.obj");
    if (path.empty()) return;
    test::TempDir dir("remesh-err");
    const std::string loose = dir.file("loose.obj"), tight = dir.file("tight.obj");
    REQUIRE(test::run_qlod({"remesh", path, "-o", loose, "--max-error", "0.004"}).code == 0);
    REQUIRE(test::run_qlod({"remesh", path, "-o", tight, "--max-error", "0.001"}).code == 0);
    PolygonSoup a, b;
    REQUIRE(read_mesh(loose, a));
    REQUIRE(read_mesh(tight, b));
    CHECK(a.num_faces() > 0);
    CHECK(a.num_faces() < b.num_faces());  // a looser bound lets QMS go further
}

TEST_CASE("remesh CLI: bad arguments", "[remesh]") {
    test::TempDir dir("remesh-bad");
    const std::string out = dir.file("out.obj");
    const std::string in = dir.file("in.obj");
    {
        std::ofstream f(in);
        f << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    }
    // Neither --quads nor --max-error.
    test::CliResult r = test::run_qlod({"remesh", in, "-o", out});
    CHECK(r.code == int(ErrorKind::usage));
    CHECK(r.err.find("--quads") != std::string::npos);
    // An unknown variant, a bad output extension, a missing option value.
    CHECK(test::run_qlod({"remesh", in, "-o", out, "--quads", "10", "--variant", "half"}).code == int(ErrorKind::usage));
    CHECK(test::run_qlod({"remesh", in, "-o", dir.file("out.stl"), "--quads", "10"}).code == int(ErrorKind::usage));
    CHECK(test::run_qlod({"remesh", in, "-o", out, "--quads"}).code == int(ErrorKind::usage));
    CHECK(!std::filesystem::exists(out));
    // A missing input is an I/O error.
    r = test::run_qlod({"remesh", dir.file("none.obj"), "-o", out, "--quads", "10"});
    CHECK(r.code == int(ErrorKind::io));
    CHECK(!std::filesystem::exists(out));
    // A tiny input remeshes (one quad split into four, nothing to simplify to 10).
    r = test::run_qlod({"remesh", in, "-o", out, "--quads", "10"});
    CHECK(r.code == 0);
    PolygonSoup m;
    REQUIRE(read_mesh(out, m));
    CHECK(m.num_faces() == 4);
}

TEST_CASE("build CLI: levels are smoothed unless --no-smooth", "[remesh][models]") {
    const std::string path = test::model("quad/spot_quadrangulated.obj");
    if (path.empty()) return;
    test::TempDir dir("build-smooth");
    const std::string smooth = dir.file("smooth.obj"), raw = dir.file("raw.obj");
    REQUIRE(test::run_qlod({"build", path, "-o", smooth, "--quads", "732"}).code == 0);
    REQUIRE(test::run_qlod({"build", path, "-o", raw, "--quads", "732", "--no-smooth"}).code == 0);
    PolygonSoup a, b;
    REQUIRE(read_mesh(smooth, a));
    REQUIRE(read_mesh(raw, b));
    // Same connectivity, other positions, better quads.
    REQUIRE(a.num_faces() == b.num_faces());
    REQUIRE(a.num_vertices() == b.num_vertices());
    bool same_faces = true;
    size_t moved = 0;
    for (size_t c = 0; c < a.num_corners(); ++c) same_faces = same_faces && a.corner_vert[c] == b.corner_vert[c];
    for (size_t v = 0; v < a.num_vertices(); ++v)
        moved += a.positions[v].x != b.positions[v].x || a.positions[v].y != b.positions[v].y ||
                 a.positions[v].z != b.positions[v].z;
    CHECK(same_faces);
    CHECK(moved > 0);
    CHECK(compute_stats(a).sj_mean > compute_stats(b).sj_mean);
}

// The quarter variant on the other models of issue 5: the second split of a nearly folded coarse quad
// (its triangle pairs' normals 100 to 160 degrees apart, scaled Jacobian 0.00 to 0.04) has inverted
// children: measured 5 on rocker-arm at 5000, 3 on amo at 2000, 2 on sword at 5000 before the
// untangling step. None now; amo's input has none, sword's has 3 (its split 2), the output none.
// (amo: 180k triangles, the slowest remesh test, ~10 s.)
TEST_CASE("remesh: the quarter variant leaves no inverted quad (amo, sword)", "[remesh][models]") {
    struct Case {
        const char* rel;
        uint32_t quads;
    };
    for (const Case& c : {Case{"tri/amo_ascii.off", 2000}, Case{"quad_dominant/sword-quad-dominant.obj", 5000}}) {
        const std::string path = test::model(c.rel);
        if (path.empty()) continue;
        PolygonSoup in, out;
        REQUIRE(read_mesh(path, in));
        RemeshSettings rs;
        rs.quads = c.quads;
        rs.variant = RemeshSettings::Variant::quarter;
        RemeshResult rr;
        REQUIRE(remesh(in, out, rs, &rr));
        INFO(c.rel << ": " << rr.smooth.untangled << " untangling moves");
        CHECK(std::abs(double(out.num_faces()) - c.quads) <= 0.05 * c.quads);
        CHECK(negative_quads(out) == 0);
        CHECK(rr.smooth.inverted_after == 0);
        // There was something to repair on the sword (8 moves); on amo the projection of the crease
        // vertices onto the input (smooth.h project_first) already unfolds the quads the untangling used
        // to move (4). (With the crease planes, off in remesh.h, it was the other way round.)
        if (c.quads == 5000) CHECK(rr.smooth.untangled > 0);
        // amo (triangles only) is decimated to 8 x 500 quads' worth, 1334 triangles (two per collapse:
        // it lands on the target); the sword (quads and some triangles) is split as it is.
        CHECK(rr.decimated_faces == (c.quads == 2000 ? 1334u : uint32_t(in.num_faces())));
        if (c.quads == 2000) CHECK(rr.split_quads == 3u * 1334u);
    }
}

// The rotations after the smoothing (RemeshSettings::improve_after_smooth, on by default): on rocker-arm
// to 5000, direct, they apply and raise the share of ideal vertices (measured 76.8 % without, 77.8 %
// with), the count and the quads' orientation kept.
TEST_CASE("remesh: rotations after the smoothing raise % ideal (rocker-arm direct)", "[remesh][models]") {
    const std::string path = test::model("tri/rocker-arm.obj");
    if (path.empty()) return;
    PolygonSoup in;
    REQUIRE(read_mesh(path, in));
    double ideal[2] = {0, 0};
    for (const bool late : {false, true}) {
        RemeshSettings rs;
        rs.quads = 5000;
        rs.improve_after_smooth = late;
        PolygonSoup out;
        RemeshResult rr;
        REQUIRE(remesh(in, out, rs, &rr));
        CHECK(out.num_faces() == 5000);
        CHECK(negative_quads(out) == 0);
        CHECK((rr.late_rotations > 0) == late);
        ideal[late] = compute_stats(out).ideal_pct;
    }
    CHECK(ideal[1] >= ideal[0] + 0.5);
    CHECK(ideal[1] >= 77.5);
}
