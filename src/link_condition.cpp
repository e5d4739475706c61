// SPDX-License-Identifier: MIT
// Link condition for the QMS collapses (Edelsbrunner 2006; Daniels et al. 2008, "Topology Preservation";
// for triangles Dey et al. 1999). Method, on the 1-skeleton of the quad mesh plus its quads:
//  - quadrilateral collapse of a-c: Lk(a) ∩ Lk(c) = Lk(ac) = {b, d} among edge neighbours, and no other
//    quad holds both a and c (marks by stamp, no set per check);
//  - poly-chord collapse: for each group V_i, with every other group replaced by its merged vertex (the
//    paper's rule), simulate the merged vertex's fan with the twins the collapse will create
//    (chord_new_twin) and require one fan that covers every surviving quad of the group's vertices,
//    distinct edge neighbours (a repeated one is a vertex in the links of two group vertices that is not
//    in the link of an edge between them) and quads without a repeated merged vertex.
#include "link_condition.h"

namespace qlod {

namespace {

// Calls f(neighbour) for every vertex joined to v by an edge (the boundary one included).
template <class F>
void for_each_neighbour(const QuadStore& s, uint32_t v, F&& f) {
    const uint32_t start = s.v_out[v];
    uint32_t h = start, last = start;
    do {
        f(s.head(h), he_face(h));
        last = h;
        h = s.rotate_ccw(h);
    } while (h != kInvalid && h != start);
    if (h == kInvalid) f(s.he_vert[he_prev(last)], kInvalid);
}

}  // namespace

Reject link_condition_diagonal(const QuadStore& s, uint32_t f, uint32_t diag, OpScratch& sc) {
    sc.fit(s);
    sc.reserve_stamps(2);
    const uint32_t h0 = 4 * f + diag;
    const uint32_t a = s.he_vert[h0], b = s.he_vert[he_next(h0)], c = s.he_vert[he_opp(h0)],
                   d = s.he_vert[he_prev(h0)];
    const uint32_t vs = sc.new_stamp(), fs = sc.new_stamp();
    for_each_neighbour(s, a, [&](uint32_t x, uint32_t q) {
        sc.v_mark[x] = vs;
        if (q != kInvalid) sc.f_mark[q] = fs;
    });
    Reject r = Reject::none;
    for_each_neighbour(s, c, [&](uint32_t x, uint32_t q) {
        if (x == a || (x != b && x != d && sc.v_mark[x] == vs)) r = Reject::link_condition;
        if (q != kInvalid && q != f && sc.f_mark[q] == fs) r = Reject::link_condition;
    });
    return r;
}

ChordMarks mark_polychord(const QuadStore& s, const PolyChord& chord, OpScratch& sc) {
    sc.fit(s);
    sc.reserve_stamps(2);
    ChordMarks m;
    m.vertex_stamp = sc.new_stamp();
    m.face_stamp = sc.new_stamp();
    for (uint32_t g = 0, ng = chord.num_groups(); g < ng; ++g)
        for (uint32_t i = chord.group_start[g]; i < chord.group_start[g + 1]; ++i) {
            const uint32_t v = chord.group_vert[i];
            sc.v_mark[v] = m.vertex_stamp;
            sc.v_val[v] = g;
        }
    for (uint32_t q : chord.quads) {
        if (sc.f_mark[q] != m.face_stamp) {
            sc.f_mark[q] = m.face_stamp;
            sc.f_val[q] = 1;
        } else {
            ++sc.f_val[q];
        }
    }
    return m;
}

Reject link_condition_groups(const QuadStore& s, const PolyChord& chord, const ChordMarks& m, OpScratch& sc) {
    const uint32_t ng = chord.num_groups();
    const uint32_t max_steps = uint32_t(chord.quads.size()) + 1;
    sc.reserve_stamps(ng + 1);
    auto removed = [&](uint32_t q) { return sc.f_mark[q] == m.face_stamp; };
    auto merged = [&](uint32_t v) {
        return sc.v_mark[v] == m.vertex_stamp ? chord.group_vert[chord.group_start[sc.v_val[v]]] : v;
    };
    auto new_twin = [&](uint32_t p) { return chord_new_twin(s, p, m, sc, max_steps); };

    for (uint32_t g = 0; g < ng; ++g) {
        // Surviving outgoing half-edges of the group's vertices: what the merged fan must cover.
        uint32_t expected = 0, start = kInvalid;
        for (uint32_t i = chord.group_start[g]; i < chord.group_start[g + 1]; ++i)
            s.for_each_outgoing(chord.group_vert[i], [&](uint32_t h) {
                if (removed(he_face(h))) return;
                ++expected;
                if (start == kInvalid) start = h;
            });
        if (expected == 0) return Reject::non_manifold;  // the merged vertex would keep no quad

        const uint32_t ns = sc.new_stamp();
        uint32_t visited = 0;
        Reject r = Reject::none;
        auto add_neighbour = [&](uint32_t x) {
            const uint32_t mx = merged(x);
            if (sc.v_mark2[mx] == ns) r = Reject::link_condition;  // two edges to one vertex
            sc.v_mark2[mx] = ns;
        };
        auto visit = [&](uint32_t h) {
            ++visited;
            const uint32_t q = he_face(h);
            uint32_t mv[4];
            for (uint32_t k = 0; k < 4; ++k) {
                mv[k] = merged(s.he_vert[4 * q + k]);
                for (uint32_t j = 0; j < k; ++j)
                    if (mv[j] == mv[k]) r = Reject::link_condition;  // the quad would repeat a vertex
            }
            add_neighbour(s.head(h));
            sc.d.push_back(q);
        };
        // Counter-clockwise from start, then clockwise if a boundary stopped us.
        uint32_t h = start;
        bool boundary = false;
        for (;;) {
            visit(h);
            if (r != Reject::none) return r;
            if (visited > expected) return Reject::link_condition;
            const uint32_t p = he_prev(h);
            const uint32_t t = new_twin(p);
            if (t == kInvalid) {
                boundary = true;
                add_neighbour(s.he_vert[p]);  // the incoming boundary edge
                break;
            }
            h = t;
            if (h == start) break;
        }
        if (boundary) {
            for (uint32_t t = new_twin(start); t != kInvalid; t = new_twin(h)) {
                h = he_next(t);
                visit(h);
                if (r != Reject::none) return r;
                if (visited > expected) return Reject::link_condition;
            }
        }
        if (r != Reject::none) return r;
        if (visited != expected) return Reject::link_condition;  // two fans: the collapse would pinch
        // Two quads glued on all four edges (a "pillow") have only valence-2 vertices, so only a merged
        // interior vertex with two quads needs the test.
        if (visited == 2 && !boundary) {
            const uint32_t q = he_face(start);
            uint32_t tf[4];
            for (uint32_t k = 0; k < 4; ++k) {
                const uint32_t t = new_twin(4 * q + k);
                tf[k] = t == kInvalid ? kInvalid : he_face(t);
            }
            if (tf[0] != kInvalid && tf[0] == tf[1] && tf[0] == tf[2] && tf[0] == tf[3]) return Reject::non_manifold;
        }
    }
    return Reject::none;
}

}  // namespace qlod
