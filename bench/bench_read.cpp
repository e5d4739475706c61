// SPDX-License-Identifier: MIT
// Reader throughput: reads one mesh file N times with read_mesh() and prints one fixed-format line
//   read file=<path> mb=<size MB> runs=<N> median_s=<s> mb_per_s=<MB/s> vertices=<V> faces=<F>
// (MB = 10^6 bytes). bench/read_throughput.sh sets it against `cat FILE > /dev/null`.
// Usage: qlod_bench_read FILE [runs=7]
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "mesh_io.h"

using namespace qlod;

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s FILE [runs]\n", argv[0]);
        return 2;
    }
    const std::string path = argv[1];
    const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 7;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        std::fprintf(stderr, "%s: cannot stat\n", path.c_str());
        return 4;
    }
    std::vector<double> secs;
    size_t nv = 0, nf = 0;
    for (int r = 0; r < runs; ++r) {
        PolygonSoup soup;
        const auto t0 = std::chrono::steady_clock::now();
        Status s = read_mesh(path, soup);
        const auto t1 = std::chrono::steady_clock::now();
        if (!s) {
            std::fprintf(stderr, "%s\n", s.message().c_str());
            return int(s.kind());
        }
        secs.push_back(std::chrono::duration<double>(t1 - t0).count());
        nv = soup.num_vertices();
        nf = soup.num_faces();
    }
    std::sort(secs.begin(), secs.end());
    const double med = secs[secs.size() / 2];
    const double mb = double(st.st_size) / 1e6;
    std::printf("read file=%s mb=%.3f runs=%d median_s=%.5f mb_per_s=%.1f vertices=%zu faces=%zu\n", path.c_str(), mb,
                runs, med, mb / med, nv, nf);
    return 0;
}
