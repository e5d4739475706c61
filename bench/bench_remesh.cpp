// SPDX-License-Identifier: MIT
// bench_remesh: quad remeshing (remesh.h, Daniels et al. 2008 Sec. 4.1) on the shared models of issue 5,
// next to the QuadriFlow figures quoted there, and the effect of the a-posteriori smoothing (smooth.h)
// on QMS levels at 1/16. Prints two markdown tables; one thread is not forced (the split, the store and
// Hausdorff use TBB; QMS and smoothing are serial).
//   qlod_bench_remesh [--models DIR] [--remesh-only | --smooth-only] [--samples N] [--divisor D]
//                     [--set key=value ...]   keys: iterations, tangential, lambda, mu, min_sj, crease, corner, untangle,
//                                             reproject (none|surface|offset), target (mass|parallelogram)
//                     [--qms key=value ...]   QMS keys: improve_levels, improve_interleaved, improve_vertex, improve_min_sj,
//                                             improve_after_smooth (remesh: rotations after the smoothing),
//                                             predecimate (remesh: split quads per QMS target quad; 0: off),
//                                             deviation, move_gate, max_valence (simplify.h), crease_weight (quadric.h),
//                                             alpha_q, alpha_d, alpha_v (priority.h)
//                     [--only SUBSTR]         remesh runs whose model path contains SUBSTR
//                     [--quads N]             remesh runs with this requested count only
//                     [--runs N]              remesh each N times; the times are the fastest run's (CPU), the
//                                             machine's load inflates the others (the output is the same)
//                     [--permute SEED]        remesh runs on the input with its vertices and faces shuffled
//                                             (bench/permute.h: positions and faces only), for comparing
//                                             settings over several storage orders
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_util.h"
#include "permute.h"
#include "build_store.h"
#include "hausdorff.h"
#include "lod.h"
#include "mesh_io.h"
#include "metrics.h"
#include "remesh.h"
#include "smooth.h"

using namespace qlod;

namespace {

bool apply_set(SmoothSettings& s, const std::string& kv) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) return false;
    const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
    if (k == "iterations") s.iterations = uint32_t(std::atoi(v.c_str()));
    else if (k == "tangential") s.tangential = std::atof(v.c_str());
    else if (k == "lambda") s.normal_lambda = std::atof(v.c_str());
    else if (k == "mu") s.normal_mu = std::atof(v.c_str());
    else if (k == "min_sj") s.min_sj = std::atof(v.c_str());
    else if (k == "crease") s.crease_angle_deg = std::atof(v.c_str());
    else if (k == "corner") s.corner_angle_deg = std::atof(v.c_str());
    else if (k == "untangle") s.untangle = std::atoi(v.c_str()) != 0;
    else if (k == "reproject")
        s.reproject = v == "none" ? SmoothSettings::Reproject::none
                      : v == "surface" ? SmoothSettings::Reproject::surface : SmoothSettings::Reproject::offset;
    else if (k == "target")
        s.target = v == "parallelogram" ? SmoothSettings::Target::parallelogram : SmoothSettings::Target::mass_centre;
    else return false;
    return true;
}

uint64_t negative_quads(const PolygonSoup& m) {
    uint64_t n = 0;
    for (size_t f = 0; f < m.num_faces(); ++f) {
        if (m.face_size(f) != 4) continue;
        const uint32_t* q = m.face(f);
        Vec3d p[4];
        for (int k = 0; k < 4; ++k) p[k] = to_d(m.positions[q[k]]);
        n += quad_scaled_jacobian(p[0], p[1], p[2], p[3]) < 0;
    }
    return n;
}

}  // namespace

int main(int argc, char** argv) {
    std::string dir = "/work/shared/models";
    if (const char* m = std::getenv("QLOD_MODELS")) dir = m;
    bool remesh_table = true, smooth_table = true;
    uint64_t samples = 200000;
    uint32_t divisor = 16;                     // the smoothing table's level: input quads / divisor
    SmoothSettings level_smooth;               // what `qlod build` uses
    RemeshSettings base;                       // what `qlod remesh` uses
    std::string only;                          // --only SUBSTR: remesh runs whose model contains it
    uint32_t only_quads = 0;                   // --quads N: remesh runs of this count
    uint64_t permute_seed = 0;                 // --permute SEED: the input shuffled first (0: as read)
    uint32_t runs_each = 1;                    // --runs N
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--models") && i + 1 < argc) dir = argv[++i];
        else if (!std::strcmp(argv[i], "--remesh-only")) smooth_table = false;
        else if (!std::strcmp(argv[i], "--smooth-only")) remesh_table = false;
        else if (!std::strcmp(argv[i], "--samples") && i + 1 < argc) samples = std::strtoull(argv[++i], nullptr, 10);
        else if (!std::strcmp(argv[i], "--divisor") && i + 1 < argc) divisor = uint32_t(std::atoi(argv[++i]));
        else if (!std::strcmp(argv[i], "--qms") && i + 1 < argc) {  // QMS settings of the remesh runs
            const std::string kv = argv[++i];
            const size_t eq = kv.find('=');
            const std::string k = kv.substr(0, eq == std::string::npos ? kv.size() : eq);
            const double v = eq == std::string::npos ? 1.0 : std::atof(kv.c_str() + eq + 1);
            if (k == "improve_levels") base.simplify.improve_levels = v != 0;
            else if (k == "improve_interleaved") base.simplify.improve_interleaved = v != 0;
            else if (k == "improve_vertex") base.simplify.improve.vertex_rotations = v != 0;
            else if (k == "improve_min_sj") base.simplify.improve.min_sj = v;
            else if (k == "improve_after_smooth") base.improve_after_smooth = v != 0;
            else if (k == "predecimate") base.predecimate = v;
            else if (k == "deviation") base.simplify.deviation = v;
            else if (k == "crease_weight") base.simplify.quadric.crease_weight = v;
            else if (k == "max_valence") base.simplify.max_valence = uint32_t(v);
            else if (k == "move_gate") base.simplify.move_gate = v;
            else if (k == "alpha_q") base.simplify.weights.alpha_q = v;
            else if (k == "alpha_d") base.simplify.weights.alpha_d = v;
            else if (k == "alpha_v") base.simplify.weights.alpha_v = v;
            else {
                std::fprintf(stderr, "bench_remesh: bad --qms %s\n", kv.c_str());
                return 2;
            }
        } else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) {
            only = argv[++i];
        } else if (!std::strcmp(argv[i], "--quads") && i + 1 < argc) {
            only_quads = uint32_t(std::atoi(argv[++i]));
        } else if (!std::strcmp(argv[i], "--permute") && i + 1 < argc) {
            permute_seed = uint64_t(std::atoll(argv[++i]));
        } else if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) {
            runs_each = std::max(1, std::atoi(argv[++i]));
        } else if (!std::strcmp(argv[i], "--set") && i + 1 < argc) {
            const std::string kv = argv[++i];
            if (!apply_set(level_smooth, kv) || !apply_set(base.smoothing, kv)) {
                std::fprintf(stderr, "bench_remesh: bad --set %s\n", kv.c_str());
                return 2;
            }
        } else {
            std::fprintf(stderr, "usage: qlod_bench_remesh [--models DIR] [--remesh-only|--smooth-only] [--samples N] [--set k=v] [--qms k=v] [--only MODEL] [--quads N] [--runs N] [--permute SEED]\n");
            return 2;
        }
    }
    HausdorffSettings hs;
    hs.face_samples = samples;

    if (remesh_table) {
        struct Run {
            const char* model;
            uint32_t quads;
            const char* peer;
        };
        const Run runs[] = {
            {"tri/rocker-arm.obj", 5000, "4894 quads, 98.9 %, worst 5, 0.90 %, 5.6 s"},
            {"tri/amo_ascii.off", 8000, "6798 quads, 99.3 %, 0.87 %, 10.7 s"},
            {"tri/amo_ascii.off", 2000, "1810 quads, 97.7 %, 2.4 %, 8.3 s"},
            {"quad_dominant/sword-quad-dominant.obj", 5000, "-"},
        };
        std::printf("| input | input faces (tri) | decimated to | variant | requested | quads | %% ideal | worst valence | SJ min | SJ mean | SJ < 0 | Hausdorff max (%% diag) | wall s | CPU s (decimate + split + QMS + finish) | QuadriFlow (issue 5) |\n");
        std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        for (const Run& run : runs) {
            if (!only.empty() && std::string(run.model).find(only) == std::string::npos) continue;
            if (only_quads && run.quads != only_quads) continue;
            PolygonSoup in;
            if (Status s = read_mesh(dir + "/" + run.model, in); !s) {
                std::fprintf(stderr, "%s\n", s.message().c_str());
                continue;
            }
            if (permute_seed) in = bench::permuted(in, permute_seed);
            const MeshStats ins = compute_stats(in);
            for (RemeshSettings::Variant var : {RemeshSettings::Variant::direct, RemeshSettings::Variant::quarter}) {
                RemeshSettings rs = base;
                rs.quads = run.quads;
                rs.variant = var;
                PolygonSoup out;
                RemeshResult rr;
                bench::Clock clock;
                if (Status s = remesh(in, out, rs, &rr); !s) {
                    std::fprintf(stderr, "%s\n", s.message().c_str());
                    continue;
                }
                double secs = clock.wall();
                for (uint32_t again = 1; again < runs_each; ++again) {  // the fastest run's times
                    PolygonSoup o2;
                    RemeshResult r2;
                    bench::Clock c2;
                    if (!remesh(in, o2, rs, &r2)) break;
                    secs = std::min(secs, c2.wall());
                    if (r2.cpu_seconds < rr.cpu_seconds) {
                        rr.cpu_seconds = r2.cpu_seconds, rr.decimate_seconds = r2.decimate_seconds;
                        rr.split_seconds = r2.split_seconds, rr.simplify_seconds = r2.simplify_seconds;
                        rr.finish_seconds = r2.finish_seconds;
                    }
                }
                const MeshStats st = compute_stats(out);
                const HausdorffResult hd = hausdorff(in, out, hs);
                std::printf("| %s | %llu (%llu) | %u | %s | %u | %llu | %.1f | %u | %.3f | %.3f | %llu | %.2f | %.2f | %.2f (%.2f + %.2f + %.2f + %.2f) | %s |\n", run.model,
                            (unsigned long long)ins.faces, (unsigned long long)ins.triangles, rr.decimated_faces,
                            var == RemeshSettings::Variant::direct ? "direct" : "quarter", run.quads,
                            (unsigned long long)st.quads, st.ideal_pct, st.worst_valence, st.sj_min, st.sj_mean,
                            (unsigned long long)negative_quads(out), 100 * hd.max_rel, secs, rr.cpu_seconds, rr.decimate_seconds,
                            rr.split_seconds - rr.decimate_seconds,
                            rr.simplify_seconds, rr.finish_seconds,
                            var == RemeshSettings::Variant::direct ? run.peer : "");
                std::fflush(stdout);
            }
        }
    }

    if (smooth_table) {
        const char* models[] = {"quad/spot_quadrangulated.obj", "quad/blub_quadrangulated.obj", "quad/fandisk_quads.off"};
        std::printf("\n| model (QMS to 1/%u) | quads | SJ mean before | after | SJ min before | after | SJ < 0 before | after | Hausdorff max %% before | after | ratio | smoothing s |\n", divisor);
        std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        for (const char* model : models) {
            PolygonSoup in;
            if (Status s = read_mesh(dir + "/" + model, in); !s) {
                std::fprintf(stderr, "%s\n", s.message().c_str());
                continue;
            }
            QuadStore store;
            BuildReport br;
            if (!store.init() || !build_store(in, store, br)) continue;
            SimplifySettings ss;
            ss.target_quads = {std::max(1u, store.live_faces / std::max(1u, divisor))};
            LodChain chain;
            if (Status s = build_lod_chain(store, ss, chain); !s) continue;
            PolygonSoup level = std::move(chain.levels.back().mesh);
            const MeshStats before = compute_stats(level);
            const HausdorffResult hd0 = hausdorff(in, level, hs);
            const uint64_t neg0 = negative_quads(level);
            SurfaceProjector proj;
            bench::Clock clock;
            proj.build(in);
            SmoothResult sr;
            smooth_quads(level, &proj, level_smooth, &sr);
            const double secs = clock.wall();
            const MeshStats after = compute_stats(level);
            const HausdorffResult hd1 = hausdorff(in, level, hs);
            std::printf("| %s | %llu | %.4f | %.4f | %.3f | %.3f | %llu | %llu | %.3f | %.3f | %.3f | %.3f |\n", model,
                        (unsigned long long)before.quads, before.sj_mean, after.sj_mean, before.sj_min, after.sj_min,
                        (unsigned long long)neg0, (unsigned long long)negative_quads(level), 100 * hd0.max_rel,
                        100 * hd1.max_rel, hd1.max / hd0.max, secs);
            std::fflush(stdout);
        }
    }
    return 0;
}
