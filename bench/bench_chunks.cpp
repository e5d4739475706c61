// SPDX-License-Identifier: MIT
// Draco chunks of a streamed level (issue 6): what the chunk size of write_gltf_lods' streamed path
// (gltf_write.h streamed_chunk_quads) costs in time, bytes and memory. The quad mesh FILE is read, built
// into a store, written to a scratch file as a streamed level (gltf_store_level.h), freed; then the level
// is Draco-encoded once per chunk size given, the same way `qlod build --memory` writes a level that
// does not fit. A thread polls RssAnon (/proc/self/status, every 2 ms) during each write: the anonymous
// peak above the level's own baseline is the encoder's (the mapped level file is page cache, reclaimable,
// and not in RssAnon). One fixed-format line per size:
//   chunks quads=Q chunk=C primitives=P seconds=S us_per_quad=U bytes=B anon_peak_mb=M bytes_per_chunk_quad=X
// bytes_per_chunk_quad = anon peak / (chunks in flight x chunk), the figure cmd_build_ooc.cpp's
// kChunkEncodeBytesPerQuad allows for. Usage: qlod_bench_chunks FILE CHUNK... (run under `taskset -c 0`
// for one thread).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include <malloc.h>

#include "bench_util.h"
#include "build_store.h"
#include "gltf_store_level.h"
#include "gltf_write.h"
#include "mesh_io.h"
#include "scratch_dir.h"

using namespace qlod;

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: qlod_bench_chunks FILE CHUNK_QUADS...\n");
        return 2;
    }
    ScratchDir scratch;
    if (Status st = scratch.create("/tmp"); !st) {
        std::fprintf(stderr, "%s\n", st.message().c_str());
        return 1;
    }
    GltfStreamedLevel level;
    {
        PolygonSoup soup;
        if (Status st = read_mesh(argv[1], soup); !st) {
            std::fprintf(stderr, "%s\n", st.message().c_str());
            return 1;
        }
        QuadStore store;
        BuildReport br;
        if (Status st = build_store(soup, store, br); !st) {
            std::fprintf(stderr, "%s\n", st.message().c_str());
            return 1;
        }
        if (Status st = write_store_level(store, scratch, "lod0", StoreLevelSettings{}, level); !st) {
            std::fprintf(stderr, "%s\n", st.message().c_str());
            return 1;
        }
    }
    malloc_trim(0);
    const std::string out = scratch.path() + "/chunks.glb";
    for (int i = 2; i < argc; ++i) {
        const uint32_t chunk = uint32_t(std::strtoul(argv[i], nullptr, 10));
        if (chunk == 0) return 2;
        const uint64_t base = bench::proc_status_bytes("RssAnon");
        std::atomic<bool> done{false};
        std::atomic<uint64_t> peak{base};
        std::thread poll([&] {
            while (!done.load()) {
                peak = std::max<uint64_t>(peak.load(), bench::proc_status_bytes("RssAnon"));
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
            }
        });
        LodLevelOut lo;
        lo.streamed = &level;
        GltfWriteSettings gs;
        gs.draco = true;
        gs.streamed_chunk_quads = chunk;
        GltfWriteResult r;
        const bench::Clock clock;
        const Status st = write_gltf_lods(out, {lo}, gs, &r);
        const double s = clock.wall();
        done = true;
        poll.join();
        if (!st) {
            std::fprintf(stderr, "%s\n", st.message().c_str());
            return 1;
        }
        const double anon = double(peak.load() - std::min(peak.load(), base));
        std::printf("chunks quads=%llu chunk=%u primitives=%llu seconds=%.3f us_per_quad=%.3f bytes=%llu "
                    "anon_peak_mb=%.1f bytes_per_chunk_quad=%.0f\n",
                    (unsigned long long)level.quads, chunk, (unsigned long long)((level.quads + chunk - 1) / chunk), s,
                    1e6 * s / double(level.quads), (unsigned long long)r.level_bytes.at(0), anon / 1048576.0,
                    anon / (double(kStreamedChunksInFlight) * double(std::min<uint64_t>(chunk, level.quads))));
        malloc_trim(0);
    }
    return 0;
}
