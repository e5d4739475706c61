// SPDX-License-Identifier: MIT
// Store memory and build speed: builds the QuadStore of an n x m quad torus (V = F, E = 2F, like a
// large closed scan after one split) and prints one fixed-format line per size:
//   store quads=<F> bytes=<B> bytes_per_quad=<B/F> build_s=<median s> build_peak_extra_mb=<MB>
// Usage: qlod_bench_store [quads ...]   (default: 1e5 1e6 4e6)
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "build_store.h"

using namespace qlod;

namespace {

PolygonSoup torus(uint32_t n, uint32_t m) {
    PolygonSoup s;
    const double pi = 3.14159265358979323846;
    for (uint32_t j = 0; j < m; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            double u = 2 * pi * i / n, v = 2 * pi * j / m;
            s.positions.push_back({float((3 + std::cos(v)) * std::cos(u)), float((3 + std::cos(v)) * std::sin(u)),
                                   float(std::sin(v))});
        }
    s.face_start.reserve(size_t(n) * m + 1);
    s.corner_vert.reserve(size_t(n) * m * 4);
    for (uint32_t j = 0; j < m; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t i1 = (i + 1) % n, j1 = (j + 1) % m;
            uint32_t q[4] = {j * n + i, j * n + i1, j1 * n + i1, j1 * n + i};
            s.add_face(q, 4);
        }
    return s;
}

long peak_rss_kb() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<double> sizes;
    for (int i = 1; i < argc; ++i) sizes.push_back(std::atof(argv[i]));
    if (sizes.empty()) sizes = {1e5, 1e6, 4e6};
    for (double want : sizes) {
        uint32_t n = uint32_t(std::sqrt(want * 4)), m = uint32_t(want / n);
        PolygonSoup soup = torus(n, m);
        std::vector<double> secs;
        size_t bytes = 0;
        long before = peak_rss_kb();
        for (int rep = 0; rep < 3; ++rep) {
            QuadStore s;
            BuildReport r;
            auto t0 = std::chrono::steady_clock::now();
            if (!build_store(soup, s, r)) return 1;
            secs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            bytes = s.bytes();
        }
        std::sort(secs.begin(), secs.end());
        const double quads = double(n) * m;
        std::printf("store quads=%.0f bytes=%zu bytes_per_quad=%.1f build_s=%.3f build_peak_extra_mb=%.0f\n", quads, bytes,
                    bytes / quads, secs[1], (peak_rss_kb() - before) / 1024.0);
    }
    return 0;
}
