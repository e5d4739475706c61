// SPDX-License-Identifier: MIT
// compute_stats(): connectivity and quad quality of a polygon soup (metrics.h states every rule).
// References: Daniels et al. 2008 (Table 1: % ideal, critical, worst valence; Fig. 7: angle and
// scaled-Jacobian histograms); the scaled Jacobian as in the Verdict library's quad metric.
//
// Method: 1. bucket the face sides by their lower vertex (a counting sort), then sort each bucket by
// (upper vertex, side) in parallel: a run of equal keys is one undirected edge, so no hash or map node
// is made per edge. 2. One pass over the edges: valences, boundary flags, and three union-finds:
// corners across edges (vertex fans), faces across edges with an orientation parity (components and
// orientability), fans along boundary edges (boundary loops). 3. Euler characteristic per component,
// genus. 4. One parallel pass over the faces: sizes, corner angles, scaled Jacobians.
#include "metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

namespace qlod {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 57.295779513082320876798154814105;

// Union-find with path halving; union by index (the smaller root wins) keeps results deterministic.
struct UnionFind {
    std::vector<uint32_t> parent;
    explicit UnionFind(size_t n) : parent(n) {
        for (size_t i = 0; i < n; ++i) parent[i] = uint32_t(i);
    }
    uint32_t find(uint32_t x) {
        while (parent[x] != x) {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        return x;
    }
    bool unite(uint32_t a, uint32_t b) {
        a = find(a);
        b = find(b);
        if (a == b) return false;
        if (a < b) parent[b] = a;
        else parent[a] = b;
        return true;
    }
};

// Union-find over faces that also tracks whether two faces have the same orientation (parity 0) or
// opposite ones (1); a relation that contradicts the known parity marks the component non-orientable.
struct ParityUnionFind {
    std::vector<uint32_t> parent;
    std::vector<uint8_t> parity;  // parity relative to the parent
    explicit ParityUnionFind(size_t n) : parent(n), parity(n, 0) {
        for (size_t i = 0; i < n; ++i) parent[i] = uint32_t(i);
    }
    // Root of x, and x's parity relative to it; compresses the path fully.
    uint32_t find(uint32_t x, uint8_t& px) {
        uint32_t r = x;
        uint8_t p = 0;
        while (parent[r] != r) { p ^= parity[r]; r = parent[r]; }
        px = p;
        while (parent[x] != r) {  // second walk: point everything at the root, fixing parities
            uint32_t next = parent[x];
            uint8_t pn = p ^ parity[x];
            parent[x] = r;
            parity[x] = p;
            x = next;
            p = pn;
        }
        return r;
    }
    // Records "a and b differ by parity d"; returns false when that contradicts what is known.
    bool relate(uint32_t a, uint32_t b, uint8_t d) {
        uint8_t pa, pb;
        uint32_t ra = find(a, pa), rb = find(b, pb);
        if (ra == rb) return (pa ^ pb) == d;
        if (ra > rb) { std::swap(ra, rb); std::swap(pa, pb); }
        parent[rb] = ra;
        parity[rb] = pa ^ pb ^ d;
        return true;
    }
};

// Face sides bucketed by their lower vertex and sorted within a bucket by (upper vertex, side index):
// entry = upper << 32 | side, side = the corner the side starts at.
struct SortedSides {
    std::vector<uint32_t> start;  // num_vertices + 1 offsets into side
    std::vector<uint64_t> side;
};

uint32_t next_corner(const PolygonSoup& m, const std::vector<uint32_t>& corner_face, uint32_t c) {
    uint32_t f = corner_face[c];
    return c + 1 == m.face_start[f + 1] ? m.face_start[f] : c + 1;
}

SortedSides sort_sides(const PolygonSoup& m, const std::vector<uint32_t>& corner_face) {
    const size_t nv = m.num_vertices(), nc = m.num_corners();
    const uint32_t* cv = m.corner_vert.data();
    SortedSides s;
    s.start.assign(nv + 1, 0);
    for (uint32_t c = 0; c < nc; ++c) {
        uint32_t a = cv[c], b = cv[next_corner(m, corner_face, c)];
        if (a != b) ++s.start[std::min(a, b) + 1];
    }
    for (size_t v = 0; v < nv; ++v) s.start[v + 1] += s.start[v];
    s.side.resize(s.start[nv]);
    std::vector<uint32_t> fill(s.start.begin(), s.start.end() - 1);
    for (uint32_t c = 0; c < nc; ++c) {
        uint32_t a = cv[c], b = cv[next_corner(m, corner_face, c)];
        if (a == b) continue;
        uint32_t lo = std::min(a, b), hi = std::max(a, b);
        s.side[fill[lo]++] = (uint64_t(hi) << 32) | c;
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 4096), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t v = r.begin(); v < r.end(); ++v)
            std::sort(s.side.begin() + s.start[v], s.side.begin() + s.start[v + 1]);
    });
    return s;
}

// Per-face pass results, merged by parallel_reduce (integer counts and min/max only: deterministic).
struct FacePass {
    uint64_t triangles = 0, quads = 0, polygons = 0, degenerate_faces = 0, degenerate_quads = 0;
    std::vector<uint64_t> angle_counts;
    double angle_min = std::numeric_limits<double>::infinity();
    double angle_max = -std::numeric_limits<double>::infinity();
};

bool has_repeated_vertex(const uint32_t* v, uint32_t n) {
    for (uint32_t i = 0; i < n; ++i)
        for (uint32_t j = i + 1; j < n; ++j)
            if (v[i] == v[j]) return true;
    return false;
}

uint32_t bin_of(double x, double lo, double hi, uint32_t bins) {
    double t = (x - lo) / (hi - lo) * bins;
    if (!(t > 0)) return 0;
    return t >= bins ? bins - 1 : uint32_t(t);
}

Histogram make_histogram(double lo, double hi, uint32_t bins) {
    Histogram h;
    h.edges.resize(bins + 1);
    for (uint32_t i = 0; i <= bins; ++i) h.edges[i] = lo + (hi - lo) * i / bins;
    h.counts.assign(bins, 0);
    return h;
}

}  // namespace

double quad_scaled_jacobian(Vec3d p0, Vec3d p1, Vec3d p2, Vec3d p3) {
    const Vec3d p[4] = {p0, p1, p2, p3};
    Vec3d n = cross(p2 - p0, p3 - p1);
    double nn = norm(n);
    if (!(nn > 0)) return 0;
    n = n * (1.0 / nn);
    double sj = 1;
    for (int i = 0; i < 4; ++i) {
        Vec3d e_in = p[i] - p[(i + 3) & 3], e_out = p[(i + 1) & 3] - p[i];
        double l = norm(e_in) * norm(e_out);
        if (!(l > 0)) return 0;
        sj = std::min(sj, dot(n, cross(e_in, e_out)) / l);
    }
    return std::max(-1.0, std::min(1.0, sj));
}

MeshStats compute_stats(const PolygonSoup& m, const StatsSettings& settings) {
    MeshStats st;
    const size_t nv = m.num_vertices(), nf = m.num_faces(), nc = m.num_corners();
    const uint32_t* cv = m.corner_vert.data();
    st.vertices = nv;
    st.faces = nf;

    // Corner -> face, and which vertices faces use.
    std::vector<uint32_t> corner_face(nc);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nf, 4096), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t f = r.begin(); f < r.end(); ++f)
            for (uint32_t c = m.face_start[f]; c < m.face_start[f + 1]; ++c) corner_face[c] = uint32_t(f);
    });
    std::vector<uint8_t> referenced(nv, 0);
    for (size_t c = 0; c < nc; ++c) referenced[cv[c]] = 1;

    // 1. Edges: runs of equal keys in the sorted sides.
    SortedSides sides = sort_sides(m, corner_face);
    auto corner_at = [&](uint32_t c, uint32_t v) { return cv[c] == v ? c : next_corner(m, corner_face, c); };

    // 2. One pass over the edges.
    std::vector<uint32_t> valence(nv, 0);
    std::vector<uint8_t> on_boundary(nv, 0);
    UnionFind fans(nc);
    ParityUnionFind comps(nf);
    bool orientable = true;
    std::vector<std::pair<uint32_t, uint32_t>> nonmanifold;  // side ranges of edges with 3+ sides
    for (uint32_t lo = 0; lo < nv; ++lo) {
        for (uint32_t i = sides.start[lo], e; i < sides.start[lo + 1]; i = e) {
            const uint32_t hi = uint32_t(sides.side[i] >> 32);
            for (e = i + 1; e < sides.start[lo + 1] && uint32_t(sides.side[e] >> 32) == hi; ++e) {}
            const uint32_t n = e - i, c0 = uint32_t(sides.side[i]);
            ++st.edges;
            ++valence[lo];
            ++valence[hi];
            if (n == 1) {
                ++st.boundary_edges;
                on_boundary[lo] = on_boundary[hi] = 1;
                continue;
            }
            for (uint32_t k = i + 1; k < e; ++k) {
                const uint32_t ck = uint32_t(sides.side[k]);
                fans.unite(corner_at(c0, lo), corner_at(ck, lo));
                fans.unite(corner_at(c0, hi), corner_at(ck, hi));
            }
            if (n > 2) {
                ++st.nonmanifold_edges;
                nonmanifold.push_back({i, e});
                continue;
            }
            const uint32_t c1 = uint32_t(sides.side[i + 1]);
            const uint8_t same_way = cv[c0] == cv[c1];  // both sides run lo->hi: the faces disagree
            st.orientation_conflicts += same_way;
            if (!comps.relate(corner_face[c0], corner_face[c1], same_way)) orientable = false;
        }
    }
    // Orientability is decided on the two-sided edges alone (the surface cut along non-manifold
    // edges); these then only join components, their parities are meaningless.
    for (auto [i, e] : nonmanifold)
        for (uint32_t k = i + 1; k < e; ++k)
            comps.relate(corner_face[uint32_t(sides.side[i])], corner_face[uint32_t(sides.side[k])], 0);

    // Fans (vertices of the split surface) and non-manifold vertices.
    std::vector<uint32_t> fans_at(nv, 0);
    uint64_t num_fans = 0;
    for (uint32_t c = 0; c < nc; ++c)
        if (fans.find(c) == c) { ++fans_at[cv[c]]; ++num_fans; }
    for (size_t v = 0; v < nv; ++v) st.nonmanifold_vertices += fans_at[v] > 1;

    // 3. Euler characteristic per component (faces joined across edges), then the genus.
    std::vector<uint32_t> comp_id(nf, kInvalid);
    uint64_t ncomp = 0;
    for (uint32_t f = 0; f < nf; ++f) {
        uint8_t p;
        uint32_t r = comps.find(f, p);
        if (comp_id[r] == kInvalid) comp_id[r] = uint32_t(ncomp++);
        comp_id[f] = comp_id[r];
    }
    st.components = ncomp;
    std::vector<int64_t> chi(ncomp, 0), bnd(ncomp, 0);
    for (uint32_t f = 0; f < nf; ++f) ++chi[comp_id[f]];

    // Second pass over the edges: each edge counts -1 in its component; boundary edges join fans
    // into boundary loops.
    UnionFind loops(nc);
    std::vector<uint8_t> boundary_fan(nc, 0);
    for (uint32_t lo = 0; lo < nv; ++lo) {
        for (uint32_t i = sides.start[lo], e; i < sides.start[lo + 1]; i = e) {
            const uint32_t hi = uint32_t(sides.side[i] >> 32), c = uint32_t(sides.side[i]);
            for (e = i + 1; e < sides.start[lo + 1] && uint32_t(sides.side[e] >> 32) == hi; ++e) {}
            --chi[comp_id[corner_face[c]]];
            if (e - i != 1) continue;
            const uint32_t a = fans.find(corner_at(c, lo)), b = fans.find(corner_at(c, hi));
            boundary_fan[a] = boundary_fan[b] = 1;
            loops.unite(a, b);
        }
    }
    sides = SortedSides();

    for (uint32_t c = 0; c < nc; ++c) {
        if (fans.find(c) != c) continue;
        ++chi[comp_id[corner_face[c]]];
        if (boundary_fan[c] && loops.find(c) == c) { ++bnd[comp_id[corner_face[c]]]; ++st.boundary_loops; }
    }
    st.euler = int64_t(num_fans) - int64_t(st.edges) + int64_t(nf);
    bool genus_defined = st.nonmanifold_edges == 0 && orientable;
    int64_t genus = 0;
    for (uint64_t k = 0; k < ncomp && genus_defined; ++k) {
        int64_t x = 2 - chi[k] - bnd[k];
        if (x < 0 || (x & 1)) genus_defined = false;
        else genus += x / 2;
    }
    st.orientable = orientable;
    st.genus = genus_defined ? genus : -1;

    // Valences, by kIdealRule.
    uint64_t referenced_count = 0, ideal = 0;
    int64_t worst_dev = -1;
    bool have_box = false;
    for (size_t v = 0; v < nv; ++v) {
        if (!referenced[v]) { ++st.unreferenced_vertices; continue; }
        ++referenced_count;
        const int64_t val = valence[v], want = on_boundary[v] ? 3 : 4;
        st.boundary_vertices += on_boundary[v];
        st.max_valence = std::max(st.max_valence, valence[v]);
        ideal += val == want;
        st.interior_irregular += !on_boundary[v] && val != 4;
        const int64_t dev = val > want ? val - want : want - val;
        if (dev > worst_dev || (dev == worst_dev && valence[v] > st.worst_valence)) {
            worst_dev = dev;
            st.worst_valence = valence[v];
        }
        const Vec3d p = to_d(m.positions[v]);
        if (!have_box) { st.bbox_min = st.bbox_max = p; have_box = true; }
        st.bbox_min = {std::min(st.bbox_min.x, p.x), std::min(st.bbox_min.y, p.y), std::min(st.bbox_min.z, p.z)};
        st.bbox_max = {std::max(st.bbox_max.x, p.x), std::max(st.bbox_max.y, p.y), std::max(st.bbox_max.z, p.z)};
    }
    st.critical = referenced_count - ideal;
    st.ideal_pct = referenced_count ? 100.0 * double(ideal) / double(referenced_count) : 0;
    st.bbox_diagonal = norm(st.bbox_max - st.bbox_min);

    // 4. Faces: sizes, corner angles, scaled Jacobians (per face, NaN for non-quads).
    const uint32_t abins = std::max(1u, settings.angle_bins), sbins = std::max(1u, settings.sj_bins);
    std::vector<double> face_sj(nf);
    FacePass init;
    init.angle_counts.assign(abins, 0);
    FacePass fp = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, nf, 2048), init,
        [&](const tbb::blocked_range<size_t>& r, FacePass acc) {
            for (size_t f = r.begin(); f < r.end(); ++f) {
                const uint32_t n = m.face_size(f);
                const uint32_t* fv = m.face(f);
                face_sj[f] = kNaN;
                if (n < 3 || has_repeated_vertex(fv, n)) ++acc.degenerate_faces;
                if (n == 3) ++acc.triangles;
                else if (n >= 5) ++acc.polygons;
                if (n != 4) continue;
                ++acc.quads;
                Vec3d p[4];
                for (int i = 0; i < 4; ++i) p[i] = to_d(m.positions[fv[i]]);
                const double sj = quad_scaled_jacobian(p[0], p[1], p[2], p[3]);
                face_sj[f] = sj;
                bool degenerate = norm(cross(p[2] - p[0], p[3] - p[1])) == 0;
                for (int i = 0; i < 4; ++i) {
                    Vec3d a = p[(i + 3) & 3] - p[i], b = p[(i + 1) & 3] - p[i];
                    if (norm(a) == 0 || norm(b) == 0) { degenerate = true; continue; }
                    double deg = std::atan2(norm(cross(a, b)), dot(a, b)) * kRadToDeg;
                    deg = std::round(deg * 1e6) * 1e-6;
                    acc.angle_min = std::min(acc.angle_min, deg);
                    acc.angle_max = std::max(acc.angle_max, deg);
                    ++acc.angle_counts[bin_of(deg, 0, 180, abins)];
                }
                acc.degenerate_quads += degenerate;
            }
            return acc;
        },
        [](FacePass a, const FacePass& b) {
            a.triangles += b.triangles;
            a.quads += b.quads;
            a.polygons += b.polygons;
            a.degenerate_faces += b.degenerate_faces;
            a.degenerate_quads += b.degenerate_quads;
            for (size_t i = 0; i < a.angle_counts.size(); ++i) a.angle_counts[i] += b.angle_counts[i];
            a.angle_min = std::min(a.angle_min, b.angle_min);
            a.angle_max = std::max(a.angle_max, b.angle_max);
            return a;
        });
    st.triangles = fp.triangles;
    st.quads = fp.quads;
    st.polygons = fp.polygons;
    st.degenerate_faces = fp.degenerate_faces;
    st.degenerate_quads = fp.degenerate_quads;
    st.angle_hist = make_histogram(0, 180, abins);
    st.angle_hist.counts = fp.angle_counts;
    st.sj_hist = make_histogram(-1, 1, sbins);

    // Scaled-Jacobian summary, summed in face order (deterministic).
    std::vector<double> sj;
    sj.reserve(st.quads);
    double sum = 0;
    uint64_t below = 0;
    for (size_t f = 0; f < nf; ++f) {
        const double x = face_sj[f];
        if (std::isnan(x)) continue;
        sj.push_back(x);
        sum += x;
        below += x < 0.3;
        ++st.sj_hist.counts[bin_of(x, -1, 1, sbins)];
    }
    if (sj.empty()) {
        st.sj_min = st.sj_mean = st.sj_p5 = st.sj_below_0_3_pct = kNaN;
        st.angle_min = st.angle_max = kNaN;
    } else {
        st.sj_min = *std::min_element(sj.begin(), sj.end());
        st.sj_mean = sum / double(sj.size());
        st.sj_below_0_3_pct = 100.0 * double(below) / double(sj.size());
        const size_t rank = (sj.size() * 5 + 99) / 100;  // 1-based nearest rank: ceil(0.05 n)
        const size_t k = rank - 1;
        std::nth_element(sj.begin(), sj.begin() + k, sj.end());
        st.sj_p5 = sj[k];
        st.angle_min = fp.angle_min;
        st.angle_max = fp.angle_max;
    }
    return st;
}

}  // namespace qlod
