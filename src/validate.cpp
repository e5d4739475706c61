// SPDX-License-Identifier: MIT
// validate: every invariant of a QuadStore, checked element by element (see validate.h for the list).
// Method: per face the local checks; per vertex a counter-clockwise walk of its orbit, whose length must
// equal the number of half-edges leaving the vertex (counted once over all half-edges), which is exactly
// "the vertex is manifold": one fan, closed or running boundary to boundary.
#include "validate.h"

#include <algorithm>
#include <string>
#include <vector>

namespace qlod {

namespace {

std::string he_str(uint32_t h) {
    return "half-edge " + std::to_string(h) + " (quad " + std::to_string(h >> 2) + ")";
}

Status fail(std::string msg) { return Status::error(ErrorKind::internal, "validate: " + std::move(msg)); }

Status check_face(const QuadStore& s, uint32_t f) {
    const uint32_t nv = s.num_vertices(), nh = s.num_halfedges();
    if (s.face_dead(f)) {
        for (uint32_t k = 0; k < 4; ++k)
            if (s.he_vert[4 * f + k] != kInvalid || s.he_twin[4 * f + k] != kInvalid)
                return fail("dead quad " + std::to_string(f) + " still holds references");
        return Status::ok();
    }
    for (uint32_t k = 0; k < 4; ++k) {
        const uint32_t h = 4 * f + k, v = s.he_vert[h];
        if (v >= nv) return fail(he_str(h) + " references vertex " + std::to_string(v) + " out of range");
        if (s.vertex_dead(v)) return fail(he_str(h) + " references dead vertex " + std::to_string(v));
        for (uint32_t j = 0; j < k; ++j)
            if (s.he_vert[4 * f + j] == v) return fail("quad " + std::to_string(f) + " repeats vertex " + std::to_string(v));
        const uint32_t t = s.he_twin[h];
        if (t == kInvalid) {
            if (!s.is_boundary_vertex(v) || !s.is_boundary_vertex(s.head(h)))
                return fail(he_str(h) + " is a boundary edge between vertices not flagged boundary");
            continue;
        }
        if (t >= nh) return fail(he_str(h) + " has twin " + std::to_string(t) + " out of range");
        if (he_face(t) == f) return fail(he_str(h) + " is twinned inside its own quad");
        if (s.face_dead(he_face(t))) return fail(he_str(h) + " is twinned with dead quad " + std::to_string(t >> 2));
        if (s.he_twin[t] != h) return fail(he_str(h) + ": twin of twin is " + std::to_string(s.he_twin[t]));
        if (s.he_vert[t] != s.head(h) || s.head(t) != v) return fail(he_str(h) + " and its twin are not reversed");
    }
    return Status::ok();
}

// outgoing: number of live half-edges leaving v, or kInvalid when not counted (local mode).
Status check_vertex(const QuadStore& s, uint32_t v, uint32_t outgoing) {
    const uint32_t nh = s.num_halfedges();
    const bool dead = s.vertex_dead(v);
    if (dead) {
        if (s.v_out[v] != kInvalid) return fail("dead vertex " + std::to_string(v) + " keeps an outgoing half-edge");
        if (outgoing != kInvalid && outgoing != 0) return fail("dead vertex " + std::to_string(v) + " is still used");
        return Status::ok();
    }
    const uint32_t start = s.v_out[v];
    if (start == kInvalid) return fail("live vertex " + std::to_string(v) + " has no outgoing half-edge");
    if (start >= nh || s.face_dead(he_face(start)) || s.he_vert[start] != v)
        return fail("vertex " + std::to_string(v) + ": v_out " + std::to_string(start) + " does not leave it");
    const bool boundary = s.he_twin[start] == kInvalid;
    if (boundary != s.is_boundary_vertex(v))
        return fail("vertex " + std::to_string(v) + ": boundary flag disagrees with its outgoing half-edge");
    uint32_t n = 0, h = start;
    const uint32_t limit = outgoing != kInvalid ? outgoing : nh;
    do {
        if (s.he_vert[h] != v) return fail("vertex " + std::to_string(v) + ": orbit reaches " + he_str(h) + " of another vertex");
        if (++n > limit) return fail("vertex " + std::to_string(v) + ": orbit does not close");
        h = s.rotate_ccw(h);
    } while (h != kInvalid && h != start);
    if (h == kInvalid && !boundary) return fail("vertex " + std::to_string(v) + ": interior orbit hits a boundary");
    if (h == start && boundary) return fail("vertex " + std::to_string(v) + ": boundary orbit closes");
    if (outgoing != kInvalid && n != outgoing)
        return fail("vertex " + std::to_string(v) + " is non-manifold: orbit has " + std::to_string(n) + " of " +
                    std::to_string(outgoing) + " outgoing half-edges");
    return Status::ok();
}

Status check_sizes(const QuadStore& s) {
    const size_t nh = s.he_vert.size(), nv = s.v_pos.size();
    if (nh % 4) return fail("he_vert size is not a multiple of 4");
    if (s.he_twin.size() != nh) return fail("he_twin size differs from he_vert");
    if (s.v_out.size() != nv || s.v_flags.size() != nv) return fail("vertex columns differ in size");
    if (!s.he_flags.empty() && s.he_flags.size() != nh) return fail("he_flags size differs from he_vert");
    if (!s.he_uv.empty() && s.he_uv.size() != nh) return fail("he_uv size differs from he_vert");
    if (!s.he_nrm.empty() && s.he_nrm.size() != nh) return fail("he_nrm size differs from he_vert");
    if (!s.v_quadric.empty() && s.v_quadric.size() != nv) return fail("v_quadric size differs from v_pos");
    if (!s.f_material.empty() && s.f_material.size() != nh / 4) return fail("f_material size differs from quads");
    return Status::ok();
}

}  // namespace

Status validate(const QuadStore& s) {
    Status st = check_sizes(s);
    if (!st) return st;
    const uint32_t nf = s.num_faces(), nv = s.num_vertices();
    std::vector<uint32_t> outgoing(nv, 0);
    uint32_t live_f = 0, live_v = 0;
    for (uint32_t f = 0; f < nf; ++f) {
        if (!(st = check_face(s, f))) return st;
        if (s.face_dead(f)) continue;
        ++live_f;
        for (uint32_t k = 0; k < 4; ++k) ++outgoing[s.he_vert[4 * f + k]];
    }
    for (uint32_t v = 0; v < nv; ++v) {
        if (!(st = check_vertex(s, v, outgoing[v]))) return st;
        live_v += !s.vertex_dead(v);
    }
    if (live_f != s.live_faces) return fail("live_faces is " + std::to_string(s.live_faces) + ", counted " + std::to_string(live_f));
    if (live_v != s.live_vertices) return fail("live_vertices is " + std::to_string(s.live_vertices) + ", counted " + std::to_string(live_v));
    return Status::ok();
}

Status validate_local(const QuadStore& s, const uint32_t* vertices, uint32_t count) {
    Status st = check_sizes(s);
    if (!st) return st;
    for (uint32_t i = 0; i < count; ++i) {
        const uint32_t v = vertices[i];
        if (v >= s.num_vertices()) return fail("vertex " + std::to_string(v) + " out of range");
        // A second fan at v cannot be counted without a global pass; instead every quad around a
        // neighbour of v that contains v must lie on v's own orbit (this catches pinches by collapses).
        if (!(st = check_vertex(s, v, kInvalid))) return st;
        if (s.vertex_dead(v)) continue;
        std::vector<uint32_t> fan;
        uint32_t h = s.v_out[v];
        do {
            fan.push_back(he_face(h));
            if (!(st = check_face(s, he_face(h)))) return st;
            h = s.rotate_ccw(h);
        } while (h != kInvalid && h != s.v_out[v]);
        for (uint32_t f : fan) {
            for (uint32_t k = 0; k < 4; ++k) {
                const uint32_t w = s.he_vert[4 * f + k];
                if (!(st = check_vertex(s, w, kInvalid))) return st;
                uint32_t g = s.v_out[w];
                do {
                    const uint32_t q = he_face(g);
                    bool has_v = false;
                    for (uint32_t j = 0; j < 4; ++j) has_v |= s.he_vert[4 * q + j] == v;
                    if (has_v && std::find(fan.begin(), fan.end(), q) == fan.end())
                        return fail("vertex " + std::to_string(v) + " is non-manifold: quad " + std::to_string(q) +
                                    " around neighbour " + std::to_string(w) + " is not on its orbit");
                    g = s.rotate_ccw(g);
                } while (g != kInvalid && g != s.v_out[w]);
            }
        }
    }
    return Status::ok();
}

}  // namespace qlod
