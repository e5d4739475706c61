// SPDX-License-Identifier: MIT
// Small helpers shared by the QMS benchmarks (bench_qms.cpp, bench_scaling.cpp): a wall + CPU clock,
// the process's resident-set figures from /proc/self/status (VmRSS, VmHWM) and the reset of the
// high-water mark (writing "5" to /proc/self/clear_refs, Linux >= 4.0), medians, the two-triangles-
// per-quad triangulation used for meshoptimizer (the same split hausdorff() makes: (0,1,2), (0,2,3)),
// and the meshopt_simplify chain (each level from the previous one).
#pragma once

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include <meshoptimizer.h>

#include "soup.h"

namespace qlod::bench {

// Wall seconds, CPU seconds of the whole process (all threads, user + system) and CPU seconds of the
// calling thread. simplify() and meshopt_simplify run on the calling thread alone, so its CPU time is
// their core time; the process figure also counts TBB workers still spinning after a parallel step.
struct Clock {
    std::chrono::steady_clock::time_point wall0 = std::chrono::steady_clock::now();
    double cpu0 = cpu_now(CLOCK_PROCESS_CPUTIME_ID), thread0 = cpu_now(CLOCK_THREAD_CPUTIME_ID);
    static double cpu_now(clockid_t id) {
        timespec t{};
        clock_gettime(id, &t);
        return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
    }
    double wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(); }
    double cpu() const { return cpu_now(CLOCK_PROCESS_CPUTIME_ID) - cpu0; }
    double thread() const { return cpu_now(CLOCK_THREAD_CPUTIME_ID) - thread0; }
};

// A field of /proc/self/status in bytes ("VmRSS", "VmHWM"); 0 when it cannot be read.
inline uint64_t proc_status_bytes(const char* field) {
    FILE* f = std::fopen("/proc/self/status", "r");
    if (!f) return 0;
    char line[256];
    uint64_t kb = 0;
    const size_t n = std::strlen(field);
    while (std::fgets(line, sizeof line, f))
        if (std::strncmp(line, field, n) == 0 && line[n] == ':') {
            kb = std::strtoull(line + n + 1, nullptr, 10);
            break;
        }
    std::fclose(f);
    return kb * 1024;
}
inline uint64_t rss_bytes() { return proc_status_bytes("VmRSS"); }
inline uint64_t hwm_bytes() { return proc_status_bytes("VmHWM"); }

// Resets VmHWM to the current VmRSS; false when the kernel does not allow it.
inline bool reset_hwm() {
    FILE* f = std::fopen("/proc/self/clear_refs", "w");
    if (!f) return false;
    const bool ok = std::fputs("5", f) >= 0;
    return std::fclose(f) == 0 && ok;
}

inline double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// Triangle index buffer of a soup: quads as (0,1,2), (0,2,3), larger faces fanned from corner 0.
inline std::vector<uint32_t> triangulate(const PolygonSoup& m) {
    std::vector<uint32_t> idx;
    idx.reserve(m.num_corners() * 3 / 2 + 16);
    for (size_t f = 0; f < m.num_faces(); ++f) {
        const uint32_t* c = m.face(f);
        for (uint32_t k = 1; k + 1 < m.face_size(f); ++k) {
            idx.push_back(c[0]);
            idx.push_back(c[k]);
            idx.push_back(c[k + 1]);
        }
    }
    return idx;
}

// A triangle soup on the positions of `like` (unreferenced positions are ignored by every metric).
inline void triangles_to_soup(const PolygonSoup& like, const uint32_t* idx, size_t count, PolygonSoup& out) {
    out = PolygonSoup();
    out.positions.resize(like.positions.size());
    std::copy(like.positions.begin(), like.positions.end(), out.positions.begin());
    for (size_t i = 0; i + 2 < count; i += 3) out.add_face(idx + i, 3);
}

// meshopt_simplify from `input` to each triangle budget in turn, each level from the previous one
// (no error limit, options 0). levels[k] holds level k's index buffer, errors[k] meshopt's relative
// error. Returns the wall, process CPU and thread CPU seconds spent inside meshopt_simplify.
struct Seconds {
    double wall = 0, cpu = 0, thread = 0;
};
inline Seconds meshopt_chain(const PolygonSoup& mesh, const std::vector<uint32_t>& input,
                             const std::vector<size_t>& triangle_budgets, std::vector<std::vector<uint32_t>>& levels,
                             std::vector<float>* errors = nullptr) {
    levels.assign(triangle_budgets.size(), {});
    if (errors) errors->assign(triangle_budgets.size(), 0.f);
    const float* pos = &mesh.positions[0].x;
    const size_t nv = mesh.positions.size();
    Seconds t;
    const std::vector<uint32_t>* from = &input;
    for (size_t k = 0; k < triangle_budgets.size(); ++k) {
        std::vector<uint32_t>& dst = levels[k];
        dst.resize(from->size());
        float err = 0;
        const Clock c;
        const size_t n = meshopt_simplify(dst.data(), from->data(), from->size(), pos, nv, sizeof(float) * 3,
                                          3 * triangle_budgets[k], FLT_MAX, 0, &err);
        t.wall += c.wall();
        t.cpu += c.cpu();
        t.thread += c.thread();
        dst.resize(n);
        if (errors) (*errors)[k] = err;
        from = &dst;
    }
    return t;
}

}  // namespace qlod::bench
