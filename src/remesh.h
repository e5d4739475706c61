// SPDX-License-Identifier: MIT
// remesh(): quad remeshing of any polygon mesh as in Daniels et al. 2008, Sec. 4.1: one Catmull-Clark
// split makes every face a quad (catmull_clark.h), QMS simplifies to the requested quad count or error
// (simplify.h), and the a-posteriori smoothing (smooth.h) improves the quads on the input surface.
// Not in the paper: a dense triangle input is first decimated (tri_decimate.h) to predecimate times the
// quads QMS is asked for, so QMS removes 7/8 of the split rather than 98 % of it (amo, 180k triangles to
// 8000 quads: 540k split quads before, 64k now; CPU 11 s -> 1.4 s, Hausdorff 0.67 -> 0.29 % of the
// diagonal, 78.8 -> 75.1 % ideal; rocker-arm to 5000 74.8 -> 76.8 % ideal).
//
// The paper's variant (Variant::quarter, "simplify to a quarter of the desired element count then
// subdivide the results via Catmull-Clark ... may necessitate a projection of the final vertices to the
// original surface mesh"): simplify to N/4, split once more with the smooth Catmull-Clark rules, put
// every vertex on the closest point of the input, then smooth. The split regularises the new vertices
// (edge and face points are valence 4), which raises the share of ideal vertices. After the smoothing,
// one more pass of the rotations (valence_improve.h) over the output, which the smoothed quads let more
// of pass, and the smoothing again (improve_after_smooth, off by default: it costs distance).
#pragma once

#include <cstdint>
#include <limits>

#include "simplify.h"
#include "smooth.h"
#include "soup.h"
#include "status.h"

namespace qlod {

struct RemeshSettings {
    uint32_t quads = 0;   // quads wanted; 0: as few as max_error allows
    double max_error = std::numeric_limits<double>::infinity();  // QMS error bound (simplify.h max_error)
    enum class Variant : uint8_t {
        direct,   // split, simplify to `quads`
        quarter,  // split, simplify to quads / 4, split again, project onto the input
    } variant = Variant::direct;
    // Dense triangle inputs are first decimated (tri_decimate.h) to about predecimate times the quads QMS
    // is asked for (counted as quads after the split, three per triangle); 0: off. Only inputs of
    // triangles alone without UVs, materials or feature edges (normals are dropped); QMS then removes
    // (predecimate - 1) / predecimate of the split instead of nearly all of it. Measured (bench_remesh --qms
    // predecimate=R, amo direct 8000 / direct 2000 / quarter 2000: % ideal, Hausdorff % of the diagonal):
    // 6: 73.4 / 73.4 / 91.5, 0.23 / 1.03 / 5.14; 8: 75.1 / 75.0 / 91.9, 0.29 / 1.31 / 2.38; 12: 78.1 / 76.6 /
    // 91.5, 0.50 / 0.90 / 1.93 at 1.5x the QMS time of 8; off: 78.8 / 70.6 / 88.9, 0.67 / 2.36 / 3.06.
    double predecimate = 8.0;
    // Weights and thresholds; its targets and max_error are set from the above. The crease planes
    // (quadric.h crease_weight) are off here: measured with bench_remesh (session 7, Hausdorff % of the
    // diagonal, direct / quarter) with them: rocker-arm 0.66 / 1.42, amo 8000 0.64 / 0.60, amo 2000 1.14 /
    // 3.06, sword 0.20 / 0.37; without: 0.79 / 0.77, 0.28 / 0.50, 1.37 / 2.34, 0.29 / 0.51. With them the
    // quarter variant misses QuadriFlow's 0.90 and 2.4 % on rocker-arm and amo 2000. The valence cap
    // (simplify.h max_valence, 6 for qlod build since session 7) is off here too: with it (and no crease
    // planes) rocker-arm quarter 0.91 % (QuadriFlow 0.90), sword quarter 0.51 -> 0.71 %, amo 2000 direct
    // 1.37 -> 1.18 %, worst valence 6 on every run, % ideal within 0.8 points (bench_remesh --qms max_valence=6).
    // The pair moves of valence_improve.h are off here (session 8, bench_remesh --remesh-only --runs 1, with
    // them: % ideal +0.1 to +1.5 points, but amo 8000 quarter 0.50 -> 1.89 % and amo 2000 direct 1.37 ->
    // 2.14 % Hausdorff: the moved pairs' quads, split and projected, land across thin parts).
    // The rotations' geometric check (valence_improve.h max_deviation, rotation_deviation.h) is on here at
    // 0.2 on every level (session 18; qlod build has it only on fine levels, simplify.h
    // rotation_check_below_edge, as it costs coarse levels valence quality): over six storage
    // orders (bench_remesh --remesh-only --runs 1 --permute S, S = 0 to 5, medians) the quarter variant's
    // Hausdorff falls from 1.37 to 1.02 % on rocker-arm, 2.05 to 1.88 on amo 2000 and 0.70 to 0.43 on sword,
    // the direct variant's medians move by at most 0.01, % ideal by at most 0.2 points.
    SimplifySettings simplify = [] {
        SimplifySettings s;
        s.quadric.crease_weight = 0;
        s.max_valence = 0;
        s.improve.pair_moves = false;
        s.improve.max_deviation = 0.2;
        s.rotation_check_below_edge = std::numeric_limits<double>::infinity();  // every level
        return s;
    }();
    bool smooth = true;         // smoothing at the end, reprojected onto the input
    bool improve_after_smooth = true;   // with smooth: one more pass of edge and vertex rotations over the
                                        // smoothed output (better shaped quads let more rotations pass their
                                        // scaled Jacobian floor), then the smoothing once more. Without the
                                        // pre-decimation it cost amo's Hausdorff at 8000 0.67 -> 1.02 %; with it
                                        // and 3 + 3 smoothing rounds instead of 5 (bench_remesh, session 7):
                                        // direct % ideal rocker-arm 76.8 -> 77.8, amo 8000 75.1 -> 76.2, amo
                                        // 2000 75.4 -> 76.5, sword 80.6 -> 81.3; Hausdorff 0.77 -> 0.79, 0.29 ->
                                        // 0.28, 1.37, 0.29 (the same); quarter: no rotation pays, Hausdorff
                                        // 0.74 / 0.55 / 2.34 / 0.51 -> 0.77 / 0.50 / 2.34 / 0.51; about the
                                        // same CPU time. What limits the rotations: after QMS on amo 8000 only
                                        // 156 of ~2000 irregular vertices sit where a rotation lowers the
                                        // energy, and the SJ floor refuses all 156 (0.0: 55 pass, +1.3 points);
                                        // after the smoothing 47 pass, 162 refused. The rest are isolated 3s
                                        // and 5s that no rotation improves.
                                        // The quarter variant (session 8): the pass also runs on the smoothed
                                        // coarse quads before their split (smoothed again after), and the
                                        // output's second smoothing runs when either pass rotated: % ideal /
                                        // SJ mean / Hausdorff % rocker-arm 93.4 -> 93.5 / 0.833 -> 0.860 / 0.77
                                        // -> 0.82, amo 8000 93.9 -> 94.1 / 0.829 -> 0.855 / 0.50 -> 0.49, amo
                                        // 2000 91.9 -> 92.7 / 0.795 -> 0.833 / 2.34, sword 89.7 -> 90.0 / 0.597
                                        // -> 0.613 / 0.51 -> 0.50 (without the second smoothing rocker-arm's
                                        // Hausdorff was 1.04, past QuadriFlow's 0.90).
    SmoothSettings smoothing = [] {
        SmoothSettings s;
        s.reproject = SmoothSettings::Reproject::surface;
        s.iterations = 3;         // per smoothing: 3 before and 3 after improve_after_smooth's rotations
        s.keep_distance = false;  // the vertices start on the input: the guard would refuse nearly every move
        s.crease_angle_deg = 60;  // measured: on rocker-arm at 5000 mean SJ 0.77 at 40 degrees, 0.82 at 60
        s.untangle = true;        // the quarter variant's split leaves inverted children of folded quads
        return s;
    }();
};

struct RemeshResult {
    uint64_t input_faces = 0;
    uint32_t decimated_faces = 0;   // triangles after the pre-decimation (input_faces when it did not run)
    uint32_t split_quads = 0;       // after the first split
    uint32_t simplified_quads = 0;  // after QMS (the quarter variant: before its second split)
    uint32_t quads = 0;             // in the output
    StopReason reason = StopReason::reached;  // why QMS stopped
    uint64_t late_rotations = 0;    // rotations of the pass after the smoothing (improve_after_smooth)
    double error = 0;               // QMS's largest E_q (simplify.h LevelInfo::error)
    // Stage times in process CPU seconds (all threads; a loaded machine does not inflate them).
    double decimate_seconds = 0;    // part of split_seconds
    double split_seconds = 0, simplify_seconds = 0, finish_seconds = 0;  // finish: second split, projection, smoothing
    double cpu_seconds = 0;         // the whole remesh, process CPU
    double seconds = 0;             // the whole remesh, wall clock
    SmoothResult smooth;
};

// Remeshes `in` (any faces; triangles, quad-dominant, polygons) into the quad-only `out`. Errors: usage
// when neither a quad count nor a finite max_error is given; bad_input from the split or the store.
// Not reaching the count (the split has fewer quads, or QMS is stuck or at max_error) is a result.
Status remesh(const PolygonSoup& in, PolygonSoup& out, const RemeshSettings& settings, RemeshResult* result = nullptr);

}  // namespace qlod
