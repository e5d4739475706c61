// SPDX-License-Identifier: MIT
// Out-of-core ingest throughput (issue 6): stream_ingest() of one big quad PLY into a file-backed
// store in a scratch directory, set against `cat FILE > /dev/null` of the same file (both warm in
// the page cache; cat's wall time includes its process start). Prints one fixed-format line:
//   ingest file=F mb=M quads=Q vertices=V budget_mb=B threads=T runs=R passes=P cat_s=S ingest_s=S
//     mb_per_s=X cat_mb_per_s=Y ratio=Z read_s= clean_s= vorder_s= forder_s= twins_s= links_s=
//     scratch_mb=W peak_run_mb=K
// ratio = cat seconds / ingest seconds (1 would be ingest at raw read speed). With QLOD_BENCH_INCORE=1
// a second line times the in-core path on the same file (read_mesh + build_store, anonymous memory):
//   incore file=F quads=Q vertices=V read_s=S build_s=S total_s=S ooc_over_incore=X
// QLOD_BENCH_VALIDATE=1 runs validate() on the ingested store (exit 6 when it fails).
// Usage: qlod_bench_ingest FILE [budget_mb=256] [threads=0] [scratch_parent=/tmp]
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <spdlog/spdlog.h>

#include "build_store.h"
#include "mesh_io.h"
#include "scratch_dir.h"
#include "stream_ingest.h"
#include "validate.h"

using namespace qlod;

namespace {

double wall_of(const std::string& cmd) {
    const auto t0 = std::chrono::steady_clock::now();
    if (std::system(cmd.c_str()) != 0) return -1;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s FILE [budget_mb] [threads] [scratch_parent]\n", argv[0]);
        return 2;
    }
    const std::string path = argv[1];
    IngestSettings settings;
    settings.memory_budget = size_t(argc > 2 ? std::atof(argv[2]) : 256) << 20;
    settings.threads = argc > 3 ? std::atoi(argv[3]) : 0;
    const std::string parent = argc > 4 ? argv[4] : "/tmp";
    if (std::getenv("QLOD_BENCH_VERBOSE") == nullptr) spdlog::set_level(spdlog::level::warn);
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        std::fprintf(stderr, "%s: cannot stat\n", path.c_str());
        return 4;
    }
    const std::string cat = "cat '" + path + "' > /dev/null";
    wall_of(cat);  // warm the page cache
    double cat_s = 1e30;
    for (int i = 0; i < 3; ++i) cat_s = std::min(cat_s, wall_of(cat));

    ScratchDir dir;
    Status s = dir.create(parent);
    QuadStore store;
    IngestReport rep;
    const auto t0 = std::chrono::steady_clock::now();
    if (s) s = stream_ingest(path, dir, store, rep, settings);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!s) {
        std::fprintf(stderr, "%s\n", s.message().c_str());
        return int(s.kind());
    }
    if (std::getenv("QLOD_BENCH_VALIDATE")) {
        Status v = validate(store);
        if (!v) {
            std::fprintf(stderr, "validate: %s\n", v.message().c_str());
            return 6;
        }
    }
    const double mb = double(st.st_size) / 1e6;
    std::printf(
        "ingest file=%s mb=%.1f quads=%u vertices=%u budget_mb=%zu threads=%d runs=%u passes=%u cat_s=%.3f "
        "ingest_s=%.3f mb_per_s=%.1f cat_mb_per_s=%.1f ratio=%.3f read_s=%.3f clean_s=%.3f vorder_s=%.3f "
        "forder_s=%.3f twins_s=%.3f links_s=%.3f scratch_mb=%.1f peak_run_mb=%.1f\n",
        path.c_str(), mb, rep.quads, rep.vertices, settings.memory_budget >> 20, settings.threads, rep.sort_runs,
        rep.merge_passes, cat_s, secs, mb / secs, mb / cat_s, cat_s / secs, rep.seconds_read, rep.seconds_clean,
        rep.seconds_vertex_order, rep.seconds_face_order, rep.seconds_twins, rep.seconds_links,
        double(rep.bytes_written) / 1e6, double(rep.peak_run_bytes) / 1048576.0);
    if (std::getenv("QLOD_BENCH_INCORE")) {
        store = QuadStore();
        dir.remove();
        const auto r0 = std::chrono::steady_clock::now();
        PolygonSoup soup;
        Status rs = read_mesh(path, soup);
        const auto r1 = std::chrono::steady_clock::now();
        QuadStore in_core;
        BuildReport br;
        if (rs) rs = build_store(soup, in_core, br);
        const auto r2 = std::chrono::steady_clock::now();
        if (!rs) {
            std::fprintf(stderr, "%s\n", rs.message().c_str());
            return int(rs.kind());
        }
        const double read_s = std::chrono::duration<double>(r1 - r0).count();
        const double build_s = std::chrono::duration<double>(r2 - r1).count();
        std::printf("incore file=%s quads=%u vertices=%u read_s=%.3f build_s=%.3f total_s=%.3f ooc_over_incore=%.2f\n",
                    path.c_str(), in_core.live_faces, in_core.live_vertices, read_s, build_s, read_s + build_s,
                    secs / (read_s + build_s));
    }
    return 0;
}
