// SPDX-License-Identifier: MIT
// pair_triangles(): greedy best-first matching of triangle pairs into quads (method in the header).
#include "pair_triangles.h"

#include <algorithm>
#include <vector>

#include "metrics.h"

namespace qlod {

namespace {

double d2(const Vec3d& a, const Vec3d& b) {
    const double x = a.x - b.x, y = a.y - b.y, z = a.z - b.z;
    return x * x + y * y + z * z;
}

struct Candidate {
    double score;
    bool convex;  // scaled Jacobian > 0
    uint32_t t0, t1;
    uint32_t quad[4];
};

}  // namespace

PairTrianglesResult pair_triangles(const PolygonSoup& in, PolygonSoup& out) {
    out = PolygonSoup();
    for (size_t i = 0; i < in.num_vertices(); ++i) out.positions.push_back(in.positions[i]);
    const size_t nf = in.num_faces();

    // Directed sides of the triangles: key (min, max) vertex, then the triangle and corner.
    struct Side { uint64_t key; uint32_t tri, corner; };
    std::vector<Side> sides;
    for (size_t f = 0; f < nf; ++f) {
        if (in.face_size(f) != 3) continue;
        const uint32_t* v = in.face(f);
        for (uint32_t k = 0; k < 3; ++k) {
            const uint32_t a = v[k], b = v[(k + 1) % 3];
            if (a == b) continue;
            sides.push_back({uint64_t(std::min(a, b)) << 32 | std::max(a, b), uint32_t(f), k});
        }
    }
    std::sort(sides.begin(), sides.end(), [](const Side& x, const Side& y) {
        return x.key != y.key ? x.key < y.key : x.tri < y.tri;
    });

    // Candidates: edges with exactly two triangles running opposite ways along them.
    std::vector<Candidate> cand;
    for (size_t i = 0; i < sides.size();) {
        size_t j = i;
        while (j < sides.size() && sides[j].key == sides[i].key) ++j;
        if (j - i == 2 && sides[i].tri != sides[i + 1].tri) {
            const Side &s0 = sides[i], &s1 = sides[i + 1];
            const uint32_t* a = in.face(s0.tri);
            const uint32_t* b = in.face(s1.tri);
            // s0 runs a[k] -> a[k+1]; s1 must run a[k+1] -> a[k].
            const uint32_t p = a[s0.corner], q = a[(s0.corner + 1) % 3], r = a[(s0.corner + 2) % 3];
            if (b[s1.corner] == q && b[(s1.corner + 1) % 3] == p) {
                const uint32_t o = b[(s1.corner + 2) % 3];
                if (o != r) {
                    // Quad r, p, o, q (counter-clockwise): diagonal p-q is the shared edge.
                    Candidate c{0, false, s0.tri, s1.tri, {r, p, o, q}};
                    const Vec3d P[4] = {to_d(in.positions[r]), to_d(in.positions[p]), to_d(in.positions[o]),
                                        to_d(in.positions[q])};
                    const double sj = quad_scaled_jacobian(P[0], P[1], P[2], P[3]);
                    const bool shorter = d2(P[1], P[3]) <= d2(P[0], P[2]) * (1 + 1e-4);
                    c.score = sj + (shorter ? 1.0 : 0.0);
                    c.convex = sj > 0;
                    cand.push_back(c);
                }
            }
        }
        i = j;
    }
    std::stable_sort(cand.begin(), cand.end(), [](const Candidate& x, const Candidate& y) { return x.score > y.score; });

    // Greedy matching over the convex candidates: match[t] is the candidate that pairs triangle t
    // (kInvalid: none).
    std::vector<uint32_t> match(nf, kInvalid);
    std::vector<std::vector<uint32_t>> adj(nf);  // candidates per triangle, best first
    for (uint32_t ci = 0; ci < cand.size(); ++ci) {
        const Candidate& c = cand[ci];
        adj[c.t0].push_back(ci);
        adj[c.t1].push_back(ci);
        if (!c.convex || match[c.t0] != kInvalid || match[c.t1] != kInvalid) continue;
        match[c.t0] = match[c.t1] = ci;
    }
    // Augmenting paths: an unpaired triangle t, a chain t - u1 = w1 - u2 = w2 ... - uk with uk unpaired
    // (-: any candidate, =: a current pair), found breadth first (no blossoms, at most kSearch triangles),
    // is re-paired (t, u1), (w1, u2), ...: one more quad. Quads of a quad mesh cut in two always admit
    // a complete pairing, so the greedy choice's leftovers are mostly one short path apart.
    constexpr size_t kSearch = 8192;
    auto other = [&](uint32_t ci, uint32_t t) { return cand[ci].t0 == t ? cand[ci].t1 : cand[ci].t0; };
    struct From { uint32_t even, ci, odd; };
    std::vector<From> from(nf);
    std::vector<uint32_t> seen(nf, 0);
    uint32_t stamp = 0;
    std::vector<uint32_t> queue;
    for (int round = 0; round < 2; ++round) {  // convex candidates only, then any
        for (uint32_t t = 0; t < nf; ++t) {
            if (match[t] != kInvalid || adj[t].empty()) continue;
            ++stamp;
            queue.assign(1, t);
            seen[t] = stamp;
            bool found = false;
            uint32_t x = 0, xci = 0, xu = 0;
            for (size_t head = 0; head < queue.size() && !found && queue.size() < kSearch; ++head) {
                const uint32_t e = queue[head];
                for (uint32_t ci : adj[e]) {
                    if (round == 0 && !cand[ci].convex) continue;
                    const uint32_t u = other(ci, e);
                    if (seen[u] == stamp) continue;
                    if (match[u] == kInvalid) {
                        found = true, x = e, xci = ci, xu = u;
                        break;
                    }
                    const uint32_t w = other(match[u], u);
                    if (seen[w] == stamp) continue;
                    seen[u] = seen[w] = stamp;
                    from[w] = {e, ci, u};
                    queue.push_back(w);
                }
            }
            if (!found) continue;
            match[x] = match[xu] = xci;
            while (x != t) {
                const From f = from[x];
                match[f.even] = match[f.odd] = f.ci;
                x = f.even;
            }
        }
    }

    std::vector<const Candidate*> quad_of(nf, nullptr);
    for (uint32_t t = 0; t < nf; ++t)
        if (match[t] != kInvalid && std::min(cand[match[t]].t0, cand[match[t]].t1) == t) quad_of[t] = &cand[match[t]];

    PairTrianglesResult res;
    for (size_t f = 0; f < nf; ++f) {
        if (quad_of[f]) {
            out.add_face(quad_of[f]->quad, 4);
            ++res.quads;
        }
    }
    for (size_t f = 0; f < nf; ++f) {
        if (in.face_size(f) == 3 && match[f] != kInvalid) continue;
        out.add_face(in.face(f), in.face_size(f));
        res.triangles_left += in.face_size(f) == 3;
    }
    return res;
}

}  // namespace qlod
