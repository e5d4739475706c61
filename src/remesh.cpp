// SPDX-License-Identifier: MIT
// remesh() (remesh.h): split, QMS, (split again and project), smooth.
#include "remesh.h"

#include <chrono>
#include <cmath>
#include <ctime>

#include <spdlog/spdlog.h>

#include "build_store.h"
#include "catmull_clark.h"
#include "closest_point.h"
#include "tri_decimate.h"
#include "valence_improve.h"

namespace qlod {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
// Process CPU seconds (all threads): the stage times, which a loaded machine does not inflate.
double cpu_now() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// Triangles only, nothing the decimation would drop but normals (the remesh makes new faces), and more of
// them than it would keep.
bool worth_decimating(const PolygonSoup& in, uint32_t want, double ratio) {
    if (!in.corner_uv.empty() || !in.face_material.empty() || !in.feature_edges.empty())
        return false;
    for (size_t f = 0; f < in.num_faces(); ++f)
        if (in.face_size(f) != 3) return false;
    return 3.0 * double(in.num_faces()) > 1.5 * ratio * double(want);
}

// Edge and vertex rotations (valence_improve.h) over a quad soup, through a store built from it; the soup is
// written back from the store when they applied any, or always with `write_back`. Adds them to `rotations`.
Status rotate_soup(PolygonSoup& soup, const ValenceImproveSettings& cfg, bool write_back, uint64_t& rotations) {
    QuadStore store;
    BuildReport br;
    if (Status s = store.init(); !s) return s;
    if (Status s = build_store(soup, store, br); !s) return s;
    OpScratch scratch;
    Touched touched;
    ValenceImproveStats stats;
    const uint64_t n = improve_valences_all(store, cfg, scratch, touched, &stats);
    rotations += n;
    if (n > 0 || write_back) store_to_soup(store, soup);
    return Status::ok();
}

}  // namespace

Status remesh(const PolygonSoup& in, PolygonSoup& out, const RemeshSettings& rs, RemeshResult* result) {
    RemeshResult local;
    RemeshResult& r = result ? *result : local;
    r = RemeshResult{};
    out = PolygonSoup();
    if (rs.quads == 0 && !std::isfinite(rs.max_error))
        return Status::error(ErrorKind::usage, "remesh: give a quad count or a finite max error");
    const bool quarter = rs.variant == RemeshSettings::Variant::quarter;
    const Clock::time_point t0 = Clock::now();
    const double c0 = cpu_now();
    r.input_faces = in.num_faces();

    // 0. Dense triangle inputs: decimated to a few times what QMS is asked for.
    const uint32_t want = rs.quads == 0 ? 1 : std::max(1u, quarter ? (rs.quads + 2) / 4 : rs.quads);
    PolygonSoup decimated;
    const PolygonSoup* first = &in;
    r.decimated_faces = uint32_t(in.num_faces());
    if (rs.quads > 0 && rs.predecimate > 0 && worth_decimating(in, want, rs.predecimate)) {
        TriDecimateSettings ds;
        ds.target_triangles = uint32_t(std::ceil(rs.predecimate * double(want) / 3.0));
        TriDecimateResult dr;
        if (Status s = decimate_triangles(in, decimated, ds, &dr); !s) return s;
        r.decimated_faces = dr.triangles;
        first = &decimated;
        spdlog::debug("remesh: decimated {} -> {} triangles in {} passes", in.num_faces(), dr.triangles, dr.passes);
    }
    r.decimate_seconds = cpu_now() - c0;

    // 1. One Catmull-Clark split (points on the input surface): quads only.
    PolygonSoup split;
    if (Status s = catmull_clark_split(*first, split); !s) return s;
    decimated = PolygonSoup();
    QuadStore store;
    if (Status s = store.init(); !s) return s;
    BuildReport br;
    if (Status s = build_store(split, store, br); !s) return s;
    split = PolygonSoup();
    r.split_quads = store.live_faces;
    r.split_seconds = cpu_now() - c0;

    // 2. QMS to the count (a quarter of it for the variant) or until max_error stops it.
    const double c1 = cpu_now();
    SimplifySettings ss = rs.simplify;
    ss.target_quads = {want};
    ss.max_error = rs.max_error;
    PolygonSoup simplified;
    bool got = false;
    SimplifyResult sr;
    if (store.live_faces > want) {
        auto sink = [&](const QuadStore& s, const LevelInfo& info) {
            store_to_soup(s, simplified);
            r.error = info.error;
            got = true;
        };
        if (Status s = simplify(store, ss, sink, sr); !s) return s;
        r.reason = sr.reason;
    }
    if (!got) store_to_soup(store, simplified);
    store = QuadStore();
    r.simplified_quads = uint32_t(simplified.num_faces());
    r.simplify_seconds = cpu_now() - c1;

    // 3. The variant: split again (smooth rules); step 4 puts the vertices on the input.
    const double c2 = cpu_now();
    SurfaceProjector input_surface;
    if (quarter || rs.smooth) input_surface.build(in);
    if (quarter) {
        SplitSettings sp;
        sp.points = SplitSettings::Points::on_surface;
        if (rs.smooth) {  // better coarse quads make better children
            if (Status s = smooth_quads(simplified, &input_surface, rs.smoothing); !s) return s;
            if (rs.improve_after_smooth) {  // rotations on the smoothed coarse quads, then smoothing again
                const uint64_t before = r.late_rotations;
                if (Status s = rotate_soup(simplified, rs.simplify.improve, false, r.late_rotations); !s) return s;
                if (r.late_rotations > before)
                    if (Status s = smooth_quads(simplified, &input_surface, rs.smoothing); !s) return s;
            }
        }
        if (Status s = catmull_clark_split(simplified, out, sp); !s) return s;
    } else {
        out = std::move(simplified);
    }

    // 4. Smoothing on the input surface (the variant first projects every vertex onto it; a vertex whose
    // projection would invert a quad or take it below min_sj stays where the split put it).
    if (rs.smooth || quarter) {
        SmoothSettings sm = rs.smoothing;
        sm.project_first = quarter;
        if (!rs.smooth) sm.iterations = 0;
        if (Status s = smooth_quads(out, &input_surface, sm, &r.smooth); !s) return s;
        if (rs.smooth && rs.improve_after_smooth) {
            // Written back (and smoothed again) when this pass or the variant's coarse one (step 3) rotated.
            if (Status s = rotate_soup(out, rs.simplify.improve, r.late_rotations > 0, r.late_rotations); !s) return s;
            if (r.late_rotations > 0) {
                sm.project_first = false;
                SmoothResult again;
                if (Status s = smooth_quads(out, &input_surface, sm, &again); !s) return s;
                r.smooth.sj_mean_after = again.sj_mean_after;
                r.smooth.sj_min_after = again.sj_min_after;
                r.smooth.inverted_after = again.inverted_after;
                r.smooth.untangled += again.untangled;
            }
        }
    }
    r.quads = uint32_t(out.num_faces());
    r.finish_seconds = cpu_now() - c2;
    r.cpu_seconds = cpu_now() - c0;
    r.seconds = since(t0);
    spdlog::debug("remesh: {} faces -> split {} -> QMS {} ({}) -> {} quads, {:.3f} s", r.input_faces, r.split_quads,
                  r.simplified_quads, stop_reason_name(r.reason), r.quads, r.seconds);
    return Status::ok();
}

}  // namespace qlod
