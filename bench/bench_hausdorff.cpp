// SPDX-License-Identifier: MIT
// Metrics speed: compute_stats() on a mesh, and hausdorff() between the mesh and (a) a copy shifted by
// 0.1% of its bbox diagonal along x, (b) its Catmull-Clark split (on-surface points: ~0 distance,
// four times the faces). One fixed-format line per measurement, wall and CPU (user + system, all
// threads) seconds; on a shared machine the CPU figure is the one to compare:
//   stats file=<path> faces=<F> corners=<C> seconds=<wall> cpu_s=<cpu>
//   hausdorff file=<path> case=<shift|split> a_tris=<n> b_tris=<n> samples=<a+b> seconds=<wall> cpu_s=<cpu> max_rel=<r> mean_rel=<r>
// Usage: qlod_bench_hausdorff FILE [face_samples=1000000]   (threads: all, as TBB picks)
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "catmull_clark.h"
#include "hausdorff.h"
#include "mesh_io.h"
#include "metrics.h"

using namespace qlod;

namespace {

struct Clock {
    std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
    double cpu = cpu_now();
    static double cpu_now() {
        rusage u{};
        getrusage(RUSAGE_SELF, &u);
        return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
    }
    double wall_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count(); }
    double cpu_s() const { return cpu_now() - cpu; }
};

uint64_t triangles(const PolygonSoup& m) {
    uint64_t n = 0;
    for (size_t f = 0; f < m.num_faces(); ++f) n += m.face_size(f) >= 3 ? m.face_size(f) - 2 : 0;
    return n;
}

void run(const char* file, const char* name, const PolygonSoup& a, const PolygonSoup& b, const HausdorffSettings& hs) {
    const Clock c;
    const HausdorffResult r = hausdorff(a, b, hs);
    const double wall = c.wall_s(), cpu = c.cpu_s();
    std::printf("hausdorff file=%s case=%s a_tris=%llu b_tris=%llu samples=%llu seconds=%.3f cpu_s=%.3f max_rel=%.3g mean_rel=%.3g\n",
                file, name, (unsigned long long)triangles(a), (unsigned long long)triangles(b),
                (unsigned long long)(r.a_samples + r.b_samples), wall, cpu, r.max_rel, r.mean_rel);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s FILE [face_samples]\n", argv[0]);
        return 2;
    }
    const char* file = argv[1];
    HausdorffSettings hs;
    if (argc > 2) hs.face_samples = std::strtoull(argv[2], nullptr, 10);
    PolygonSoup mesh;
    if (Status s = read_mesh(file, mesh); !s) {
        std::fprintf(stderr, "%s\n", s.message().c_str());
        return int(s.kind());
    }

    Clock c;
    const MeshStats st = compute_stats(mesh);
    std::printf("stats file=%s faces=%zu corners=%zu seconds=%.3f cpu_s=%.3f\n", file, mesh.num_faces(), mesh.num_corners(),
                c.wall_s(), c.cpu_s());

    PolygonSoup shifted;
    const float dx = float(0.001 * st.bbox_diagonal);
    for (Vec3f p : mesh.positions) shifted.positions.push_back({p.x + dx, p.y, p.z});
    for (size_t f = 0; f < mesh.num_faces(); ++f) shifted.add_face(mesh.face(f), mesh.face_size(f));
    run(file, "shift", mesh, shifted, hs);

    PolygonSoup split;
    if (Status s = catmull_clark_split(mesh, split); !s) {
        std::fprintf(stderr, "%s\n", s.message().c_str());
        return int(s.kind());
    }
    c = Clock();
    compute_stats(split);
    std::printf("stats file=%s(split) faces=%zu corners=%zu seconds=%.3f cpu_s=%.3f\n", file, split.num_faces(),
                split.num_corners(), c.wall_s(), c.cpu_s());
    run(file, "split", mesh, split, hs);
    return 0;
}
