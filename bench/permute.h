// SPDX-License-Identifier: MIT
// permuted(): a soup in another storage order, for the benchmarks that compare settings over several
// orders (bench_ooc incore --permute, bench_remesh --permute): on small levels the order of collapses is
// chaotic, so one order is one sample.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "soup.h"

namespace qlod::bench {

// m with its vertices and faces shuffled (seed): the same surface in another storage order, positions and
// faces only (UVs, normals and materials are dropped). A fixed-seed std::mt19937_64 and a Fisher-Yates pass
// written out here, so that the order is the same with every standard library.
inline PolygonSoup permuted(const PolygonSoup& m, uint64_t seed) {
    std::mt19937_64 rng(seed);
    auto shuffle = [&](std::vector<uint32_t>& p) {
        for (size_t i = p.size(); i > 1; --i) std::swap(p[i - 1], p[size_t(rng() % i)]);
    };
    std::vector<uint32_t> vnew(m.num_vertices()), forder(m.num_faces());
    for (uint32_t i = 0; i < vnew.size(); ++i) vnew[i] = i;
    for (uint32_t i = 0; i < forder.size(); ++i) forder[i] = i;
    shuffle(vnew);
    shuffle(forder);
    PolygonSoup out;
    out.positions.resize(m.num_vertices());
    for (uint32_t v = 0; v < vnew.size(); ++v) out.positions[vnew[v]] = m.positions[v];
    std::vector<uint32_t> f;
    for (uint32_t k : forder) {
        f.assign(m.face(k), m.face(k) + m.face_size(k));
        for (uint32_t& v : f) v = vnew[v];
        out.add_face(f.data(), uint32_t(f.size()));
    }
    return out;
}

}  // namespace qlod::bench
