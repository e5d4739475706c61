// SPDX-License-Identifier: MIT
// Poly-chord collapse (Daniels et al. 2008, Sec. 3.1, 3.2 and "Topology Preservation"; the dual sheet
// removal of Borden et al. 2002 one dimension down).
// Method: trace the chord through opposite edges (h -> opp(h) -> twin -> ...), closed or border to
// border; union-find over the endpoints of the crossed edges gives the vertex groups V_i. Collapsing
// kills the chord's quads, merges each group into one vertex and glues the two side edges of every
// removed quad into one (a chain of removed quads glued side to side becomes one edge). Counting shows
// V - E + F changes by cycle_rank - self_intersections, so that must be zero; the merged valence of a
// group is sum(valence) - 2 * (crossed edges in it) - (quad visits touching it, self-intersections
// excepted). Legality is checked by simulating the new twins (link_condition.h), never by copying.
#include "polychord_collapse.h"

#include <algorithm>
#include <cmath>

#include "closest_point.h"
#include "doublet_collapse.h"
#include "feature_curves.h"
#include "link_condition.h"

namespace qlod {

namespace {

// After a trial's collapse and cascade: the farthest that a vertex the cascade deleted, or a member of a
// group whose survivor it deleted, lay before the collapse from the nearest live quad the trial saved
// (world units; 0 when the cascade deleted none). The merge deviation (merge_deviation.h) measures a
// group against the surface before the cascade; a doublet removal then takes the merged vertex away.
double cascade_loss(const QuadStore& s, const PolyChord& chord, const OpScratch& sc) {
    const auto& t = sc.trial;
    if (t.removed_doublets.empty()) return 0;
    double loss = 0;
    auto measure = [&](uint32_t v) {
        const uint32_t slot = t.v_saved[v];
        if (slot == 0) return;
        const Vec3d p = to_d(t.v_pos[slot - 1]);
        double best = -1;
        for (uint32_t f : t.faces)
            if (!s.face_dead(f)) {
                Vec3d q[4];
                for (uint32_t k = 0; k < 4; ++k) q[k] = to_d(s.v_pos[s.he_vert[4 * f + k]]);
                const double d = quad_distance(p, q);
                if (best < 0 || d < best) best = d;
            }
        loss = std::max(loss, best);
    };
    for (uint32_t v : t.removed_doublets) measure(v);
    for (uint32_t g = 0; g < chord.num_groups(); ++g) {
        const uint32_t* m = chord.group(g);
        if (std::find(t.removed_doublets.begin(), t.removed_doublets.end(), m[0]) == t.removed_doublets.end()) continue;
        for (uint32_t i = 1; i < chord.group_size(g); ++i) measure(m[i]);
    }
    return loss;
}

float distance(Vec3f a, Vec3f b) {
    const float dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    return std::sqrt(dx * dx + dy * dy + dz * dz);
}

bool has_flag(const QuadStore& s, uint32_t h, uint8_t flag) { return !s.he_flags.empty() && (s.he_flags[h] & flag); }

}  // namespace

bool trace_polychord(const QuadStore& s, uint32_t h, PolyChord& out, OpScratch& sc, uint32_t max_quads) {
    out.start_he = h;
    out.closed = out.self_intersecting = false;
    out.self_intersections = out.cycle_rank = 0;
    out.quads.clear();
    out.edges.clear();
    out.group_vert.clear();
    out.group_start.clear();
    out.vert_valence.clear();
    out.group_valence_after.clear();
    out.group_edge_length.clear();
    out.group_boundary.clear();
    out.max_edge_length = 0;
    if (h >= s.num_halfedges() || s.face_dead(he_face(h))) return false;
    sc.fit(s);
    sc.reserve_stamps(2);
    const uint32_t fs = sc.new_stamp();
    const uint64_t limit = std::min<uint64_t>(max_quads, s.num_halfedges());

    // 1. Walk the chord. A quad's first visit stores its entry half-edge, the second one (through the
    //    other pair of opposite edges) kInvalid; a visit through the same pair twice is refused.
    uint32_t visits = 0;
    auto enter = [&](uint32_t e) {
        const uint32_t q = he_face(e);
        if (sc.f_mark[q] != fs) {
            sc.f_mark[q] = fs;
            sc.f_val[q] = e;
        } else {
            if (sc.f_val[q] == kInvalid || ((sc.f_val[q] ^ e) & 1) == 0) return false;
            sc.f_val[q] = kInvalid;
            ++out.self_intersections;
        }
        return ++visits <= limit;
    };
    for (uint32_t e = h;;) {
        if (!enter(e)) return false;
        out.edges.push_back(e);
        const uint32_t t = s.he_twin[he_opp(e)];
        if (t == kInvalid) break;
        if (t == h) {
            out.closed = true;
            break;
        }
        e = t;
    }
    if (!out.closed) {
        // Backwards from h to the other border, then put that part in front.
        sc.a.clear();
        for (uint32_t t = s.he_twin[h]; t != kInvalid;) {
            const uint32_t e = he_opp(t);
            if (!enter(e)) return false;
            sc.a.push_back(e);
            t = s.he_twin[e];
        }
        if (!sc.a.empty()) out.edges.insert(out.edges.begin(), sc.a.rbegin(), sc.a.rend());
    }
    for (uint32_t e : out.edges) out.quads.push_back(he_face(e));
    if (!out.closed) out.edges.push_back(he_opp(out.edges.back()));
    out.self_intersecting = out.self_intersections > 0;

    // 2. Union-find over the endpoints of the crossed edges (local indices by stamp).
    const uint32_t vs = sc.new_stamp();
    auto& verts = sc.a;
    auto& parent = sc.b;
    verts.clear();
    parent.clear();
    auto local = [&](uint32_t v) {
        if (sc.v_mark[v] != vs) {
            sc.v_mark[v] = vs;
            sc.v_val[v] = uint32_t(verts.size());
            parent.push_back(uint32_t(verts.size()));
            verts.push_back(v);
        }
        return sc.v_val[v];
    };
    auto find = [&](uint32_t i) {
        while (parent[i] != i) {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        return i;
    };
    for (uint32_t e : out.edges) {
        const uint32_t u = find(local(s.he_vert[e])), w = find(local(s.head(e)));
        if (u == w)
            ++out.cycle_rank;
        else
            parent[std::max(u, w)] = std::min(u, w);
    }

    // 3. Groups numbered by first appearance; vertices listed in order of appearance.
    const uint32_t n = uint32_t(verts.size());
    auto& group_of = sc.c;  // per local index
    group_of.assign(n, kInvalid);
    uint32_t ng = 0;
    for (uint32_t i = 0; i < n; ++i) {
        const uint32_t r = find(i);
        if (group_of[r] == kInvalid) group_of[r] = ng++;
        group_of[i] = group_of[r];
    }
    out.group_start.assign(ng + 1, 0);
    for (uint32_t i = 0; i < n; ++i) ++out.group_start[group_of[i] + 1];
    for (uint32_t g = 0; g < ng; ++g) out.group_start[g + 1] += out.group_start[g];
    out.group_vert.resize(n);
    out.vert_valence.resize(n);
    auto& cursor = sc.d;
    cursor.assign(out.group_start.begin(), out.group_start.end() - 1);
    auto& valence = parent;  // the union-find is done: reused for the valences
    for (uint32_t i = 0; i < n; ++i) {
        valence[i] = s.valence(verts[i]);
        const uint32_t at = cursor[group_of[i]]++;
        out.group_vert[at] = verts[i];
        out.vert_valence[at] = valence[i];
    }

    // 4. Per group: merged valence, crossed-edge length, boundary.
    auto& val = cursor;  // reused as signed accumulators
    val.assign(ng, 0);
    out.group_edge_length.assign(ng, 0.0f);
    out.group_boundary.assign(ng, 0);
    for (uint32_t i = 0; i < n; ++i) {
        const uint32_t g = group_of[i];
        val[g] += valence[i];
        if (s.is_boundary_vertex(verts[i])) out.group_boundary[g] = 1;
    }
    auto group_of_vertex = [&](uint32_t v) { return group_of[sc.v_val[v]]; };
    for (uint32_t e : out.edges) {
        const uint32_t g = group_of_vertex(s.he_vert[e]);
        val[g] -= 2;
        const float len = distance(s.v_pos[s.he_vert[e]], s.v_pos[s.head(e)]);
        out.group_edge_length[g] += len;
        out.max_edge_length = std::max(out.max_edge_length, len);
    }
    for (uint32_t i = 0, k = uint32_t(out.quads.size()); i < k; ++i) {
        const uint32_t e = out.edges[i];
        if (sc.f_val[he_face(e)] == kInvalid) continue;  // a self-intersection has no side edges
        val[group_of_vertex(s.he_vert[e])] -= 1;
        val[group_of_vertex(s.he_vert[he_opp(e)])] -= 1;
    }
    out.group_valence_after.resize(ng);
    for (uint32_t g = 0; g < ng; ++g) out.group_valence_after[g] = uint32_t(std::max<int32_t>(int32_t(val[g]), 0));
    return true;
}

Reject check_polychord_collapse(QuadStore& s, const PolyChord& chord, OpScratch& sc, const Vec3f* pos) {
    sc.trial.doublet_loss = 0;
    const uint32_t k = uint32_t(chord.quads.size()), ng = chord.num_groups();
    if (k == 0 || ng == 0 || chord.edges.size() != k + (chord.closed ? 0u : 1u)) return Reject::stale;

    // Stale: a dead quad, or a chain of crossings that no longer matches the store.
    for (uint32_t i = 0; i < k; ++i) {
        const uint32_t q = chord.quads[i], e = chord.edges[i];
        if (q >= s.num_faces() || s.face_dead(q) || he_face(e) != q) return Reject::stale;
        if (chord.closed || i + 1 < k) {
            if (s.he_twin[he_opp(e)] != chord.edges[chord.closed ? (i + 1) % k : i + 1]) return Reject::stale;
        } else if (chord.edges[k] != he_opp(e) || s.he_twin[chord.edges[k]] != kInvalid) {
            return Reject::stale;
        }
    }
    if (!chord.closed && s.he_twin[chord.edges[0]] != kInvalid) return Reject::stale;
    for (uint32_t v : chord.group_vert)
        if (v >= s.num_vertices() || s.vertex_dead(v)) return Reject::stale;
    const ChordMarks m = mark_polychord(s, chord, sc);
    for (uint32_t e : chord.edges) {
        const uint32_t u = s.he_vert[e], w = s.head(e);
        if (sc.v_mark[u] != m.vertex_stamp || sc.v_mark[w] != m.vertex_stamp || sc.v_val[u] != sc.v_val[w])
            return Reject::stale;
    }
    auto removed = [&](uint32_t q) { return sc.f_mark[q] == m.face_stamp; };

    // Locks never merge; a feature corner absorbs its group in place (feature_constrained_position), so
    // two corners never share a group (the feature rule below keeps other feature members off it unless
    // a crossed feature edge joins them: the curve then loses its edge at the corner).
    for (uint32_t v : chord.group_vert)
        if (s.v_flags[v] & kVLocked) return Reject::locked;

    // V - E + F changes by cycle_rank - self_intersections.
    if (chord.cycle_rank != chord.self_intersections) return Reject::link_condition;

    // Boundary (and feature) vertices of a group must be joined by crossed boundary (feature) edges:
    // per group, vertices minus such edges may be at most one.
    auto& nb = sc.a;
    auto& nfeat = sc.b;
    nb.assign(ng, 0);
    nfeat.assign(ng, 0);
    for (uint32_t v : chord.group_vert) {
        const uint32_t g = sc.v_val[v];
        if (s.v_flags[v] & kVBoundary) ++nb[g];
        if (s.v_flags[v] & kVFeature) ++nfeat[g];
    }
    for (uint32_t g = 0; g < ng; ++g) {  // two corners in one group
        uint32_t corners = 0;
        for (uint32_t i = 0; i < chord.group_size(g); ++i) corners += (s.v_flags[chord.group(g)[i]] & kVCorner) != 0;
        if (corners > 1) return Reject::feature;
    }
    for (uint32_t e : chord.edges) {
        const uint32_t g = sc.v_val[s.he_vert[e]];
        if (s.he_twin[e] == kInvalid) --nb[g];
        if (has_flag(s, e, kHFeature)) --nfeat[g];
    }
    for (uint32_t g = 0; g < ng; ++g) {
        if (int32_t(nb[g]) > 1) return Reject::boundary;
        if (int32_t(nfeat[g]) > 1) return Reject::feature;
    }

    // Side edges: every chain of removed quads glued side to side becomes one edge. It needs a surviving
    // quad at one end at least, must not join two feature edges, and the chains must cover every
    // removed quad (else a ring of side edges would vanish).
    uint64_t covered = 0, plain = 0;
    for (uint32_t i = 0; i < k; ++i) {
        const uint32_t q = chord.quads[i];
        if (sc.f_val[q] != 1) continue;  // self-intersection: all four edges are crossed
        ++plain;
        const uint32_t e = chord.edges[i];
        for (uint32_t y : {he_next(e), he_prev(e)}) {
            const uint32_t t = s.he_twin[y];
            if (t != kInvalid && removed(he_face(t))) continue;  // not a chain end
            uint32_t z = y, len = 1, flagged = has_flag(s, y, kHFeature), t2;
            for (;;) {
                const uint32_t z2 = he_opp(z);
                flagged += has_flag(s, z2, kHFeature);
                t2 = s.he_twin[z2];
                if (t2 == kInvalid || !removed(he_face(t2))) break;
                z = t2;
                if (++len > k) return Reject::non_manifold;
            }
            if (t == kInvalid && t2 == kInvalid) return Reject::boundary;  // the edge would keep no quad
            if (flagged >= 2) return Reject::feature;
            covered += len;
        }
    }
    if (covered != 2 * plain) return Reject::non_manifold;

    // The group rule of the link condition, with the fans the merged vertices will have.
    sc.d.clear();
    if (Reject r = link_condition_groups(s, chord, m, sc); r != Reject::none) return r;

    // Geometry: no surviving quad around a merged vertex may fold (at the positions the application
    // will use: feature vertices keep their place, feature_curves.h).
    if (pos) {
        sc.fpos.resize(ng);
        for (uint32_t g = 0; g < ng; ++g)
            sc.fpos[g] = feature_constrained_position(s, chord.group(g), chord.group_size(g), pos[g]);
        sc.reserve_stamps(1);
        const uint32_t fs = sc.new_stamp();
        for (uint32_t q : sc.d) {
            if (sc.f_mark2[q] == fs) continue;
            sc.f_mark2[q] = fs;
            Vec3f before[4], after[4];
            uint32_t skip = 0;  // corners of merged vertices that become doublets cannot be convex
            for (uint32_t c = 0; c < 4; ++c) {
                const uint32_t v = s.he_vert[4 * q + c];
                before[c] = s.v_pos[v];
                after[c] = before[c];
                if (sc.v_mark[v] != m.vertex_stamp) continue;
                const uint32_t g = sc.v_val[v];
                after[c] = sc.fpos[g];
                if (chord.group_valence_after[g] <= 2 && !chord.group_boundary[g]) skip |= 1u << c;
            }
            if (quad_folds(before, after, skip)) return Reject::normal_flip;
        }
        // The exact test (ops.h, trial application): apply, run the doublet cascade, judge, put back.
        trial_begin(s, sc);
        for (uint32_t v : chord.group_vert) trial_save_star(s, v, sc);
        Touched& t = sc.trial.touched;
        apply_polychord_collapse(s, chord, pos, t, sc);
        collapse_doublets(s, t.vertices.data(), uint32_t(t.vertices.size()), t, sc);
        sc.trial.doublet_loss = cascade_loss(s, chord, sc);
        bool doublet_left = false;  // one the cascade could not remove (a refused feature doublet) stays: refused
        for (uint32_t v : t.vertices) doublet_left = doublet_left || is_doublet(s, v);
        const Reject verdict = trial_end(s, sc);
        return verdict == Reject::none && doublet_left ? Reject::feature : verdict;
    }
    return Reject::none;
}

void apply_polychord_collapse(QuadStore& s, const PolyChord& chord, const Vec3f* pos, Touched& touched,
                              OpScratch& sc) {
    const ChordMarks m = mark_polychord(s, chord, sc);
    const uint32_t ng = chord.num_groups(), k = uint32_t(chord.quads.size());
    auto removed = [&](uint32_t q) { return sc.f_mark[q] == m.face_stamp; };
    auto& any_out = sc.a;
    auto& corners = sc.b;
    auto& member = sc.c;
    auto& gone = sc.d;
    any_out.assign(ng, kInvalid);

    // 1. Per group: move the surviving corners of every member to the survivor (the orbits are still
    //    the old ones here), blend corner attributes, or the flags, place the survivor.
    for (uint32_t g = 0; g < ng; ++g) {
        const uint32_t* grp = chord.group(g);
        const uint32_t n = chord.group_size(g), sv = grp[0];
        Vec3d centroid{0, 0, 0};
        for (uint32_t j = 0; j < n; ++j) centroid += to_d(s.v_pos[grp[j]]);
        const Vec3f place = feature_constrained_position(s, grp, n, pos ? pos[g] : to_f(centroid * (1.0 / n)));
        corners.clear();
        member.clear();
        gone.clear();
        uint8_t flags = 0;
        for (uint32_t j = 0; j < n; ++j) {
            const uint32_t u = grp[j];
            flags |= s.v_flags[u];
            s.for_each_outgoing(u, [&](uint32_t h) {
                if (removed(he_face(h))) {
                    gone.push_back(he_face(h));  // the removed quads at the group: they cover its place
                    return;
                }
                corners.push_back(h);
                member.push_back(j);
            });
        }
        blend_corner_attributes(s, corners, member, gone.data(), uint32_t(gone.size()), place);
        for (uint32_t h : corners) s.he_vert[h] = sv;
        if (!corners.empty()) any_out[g] = corners[0];
        s.v_flags[sv] |= uint8_t(flags & (kVFeature | kVCorner | kVLocked));
        s.v_pos[sv] = place;
    }

    // 2. Glue the two sides of every removed quad: each surviving half-edge at a chain end gets the far
    //    end of its chain as twin; half-edge flags along the chain are or-ed onto the new edge.
    const bool flags_on = !s.he_flags.empty();
    for (uint32_t i = 0; i < k; ++i) {
        if (sc.f_val[chord.quads[i]] != 1) continue;
        const uint32_t e = chord.edges[i];
        for (uint32_t y : {he_next(e), he_prev(e)}) {
            const uint32_t t = s.he_twin[y];
            if (t == kInvalid || removed(he_face(t))) continue;
            const uint32_t tt = s.he_twin[t];
            if (tt == kInvalid || !removed(he_face(tt))) continue;  // already glued from the other end
            uint8_t fl = flags_on ? uint8_t(s.he_flags[t] | s.he_flags[y]) : 0;
            uint32_t z = y, w;
            for (;;) {
                const uint32_t z2 = he_opp(z);
                if (flags_on) fl |= s.he_flags[z2];
                w = s.he_twin[z2];
                if (w == kInvalid || !removed(he_face(w))) break;
                z = w;
            }
            s.he_twin[t] = w;
            if (w != kInvalid) s.he_twin[w] = t;
            if (flags_on) {
                s.he_flags[t] = fl;
                if (w != kInvalid) s.he_flags[w] = fl;
            }
        }
    }

    // 3. Kill the chord's quads and the merged-away vertices.
    for (uint32_t q : chord.quads)
        if (!s.face_dead(q)) {
            s.kill_face(q);
            ++touched.removed_quads;
        }
    for (uint32_t g = 0; g < ng; ++g) {
        const uint32_t* grp = chord.group(g);
        for (uint32_t j = 1, n = chord.group_size(g); j < n; ++j) {
            s.kill_vertex(grp[j]);
            ++touched.removed_vertices;
        }
    }

    // 4. Outgoing half-edge and boundary flag of every survivor; report what changed.
    sc.reserve_stamps(1);
    const uint32_t fs = sc.new_stamp();
    for (uint32_t g = 0; g < ng; ++g) {
        const uint32_t sv = chord.group(g)[0];
        relink_vertex(s, sv, any_out[g]);
        touched.vertices.push_back(sv);
        s.for_each_outgoing(sv, [&](uint32_t h) {
            const uint32_t q = he_face(h);
            if (sc.f_mark2[q] == fs) return;
            sc.f_mark2[q] = fs;
            touched.quads.push_back(q);
        });
    }
}

void sum_group_quadrics(const QuadStore& store, const QuadricFrame& frame, const PolyChord& chord,
                        std::vector<QuadricD>& out) {
    out.assign(chord.num_groups(), QuadricD{});
    for (uint32_t g = 0; g < chord.num_groups(); ++g)
        for (uint32_t i = 0; i < chord.group_size(g); ++i) add(out[g], vertex_quadric(store, frame, chord.group(g)[i]));
}

}  // namespace qlod
