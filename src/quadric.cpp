// SPDX-License-Identifier: MIT
// Quad quadrics: four centroid triangles per quad, area-weighted planes per vertex, boundary planes,
// and the regularised minimiser. See quadric.h for the method.
#include "quadric.h"

#include <algorithm>
#include <cmath>

namespace qlod {

QuadricFrame compute_quadric_frame(const QuadStore& store) {
    QuadricFrame fr;
    Vec3d lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    bool any = false;
    const uint32_t nv = store.num_vertices();
    for (uint32_t v = 0; v < nv; ++v) {
        if (store.vertex_dead(v)) continue;
        const Vec3d p = to_d(store.v_pos[v]);
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
        any = true;
    }
    if (!any) return fr;
    fr.centre = (lo + hi) * 0.5;
    const double diag = norm(hi - lo);
    fr.scale = diag > 0 ? diag : 1.0;
    fr.inv_scale = 1.0 / fr.scale;
    return fr;
}

Quadric to_float(const QuadricD& q, Vec3d o) {
    // About o: b' = b + A o, c' = Q(o) (at least 0: a sum of squares).
    const Vec3d ao = quadric_times(q, o);
    const double c = dot(o, ao) + 2 * (q.b0 * o.x + q.b1 * o.y + q.b2 * o.z) + q.c;
    return {float(q.a00), float(q.a01), float(q.a02), float(q.a11), float(q.a12), float(q.a22),
            float(q.b0 + ao.x), float(q.b1 + ao.y), float(q.b2 + ao.z), float(std::max(0.0, c))};
}

QuadricD vertex_quadric(const QuadStore& s, const QuadricFrame& frame, uint32_t v) {
    return to_double(s.v_quadric[v], frame.to_local(s.v_pos[v]));
}

void set_vertex_quadric(QuadStore& s, const QuadricFrame& frame, uint32_t v, const QuadricD& q) {
    s.v_quadric[v] = to_float(q, frame.to_local(s.v_pos[v]));
}

QuadricD plane_quadric(Vec3d n, double d, double w) {
    QuadricD q;
    q.a00 = w * n.x * n.x; q.a01 = w * n.x * n.y; q.a02 = w * n.x * n.z;
    q.a11 = w * n.y * n.y; q.a12 = w * n.y * n.z; q.a22 = w * n.z * n.z;
    q.b0 = w * d * n.x; q.b1 = w * d * n.y; q.b2 = w * d * n.z;
    q.c = w * d * d;
    return q;
}

double evaluate(const QuadricD& q, Vec3d p) {
    const double ax = q.a00 * p.x + q.a01 * p.y + q.a02 * p.z;
    const double ay = q.a01 * p.x + q.a11 * p.y + q.a12 * p.z;
    const double az = q.a02 * p.x + q.a12 * p.y + q.a22 * p.z;
    return p.x * ax + p.y * ay + p.z * az + 2 * (q.b0 * p.x + q.b1 * p.y + q.b2 * p.z) + q.c;
}

double weight(const QuadricD& q) { return q.a00 + q.a11 + q.a22; }

namespace {

// Adds plane quadric q (about the origin) to a stored quadric about o: q about o, then in float.
void add_to(Quadric& dst, const QuadricD& q, Vec3d o) {
    const Quadric t = to_float(q, o);
    dst.a00 += t.a00; dst.a01 += t.a01; dst.a02 += t.a02; dst.a11 += t.a11; dst.a12 += t.a12; dst.a22 += t.a22;
    dst.b0 += t.b0; dst.b1 += t.b1; dst.b2 += t.b2; dst.c += t.c;
}

}  // namespace

void compute_vertex_quadrics(QuadStore& store, const QuadricFrame& frame, const QuadricSettings& settings) {
    const uint32_t nv = store.num_vertices();
    store.v_quadric.resize(nv);
    for (uint32_t v = 0; v < nv; ++v) store.v_quadric[v] = Quadric{0, 0, 0, 0, 0, 0, 0, 0, 0, 0};

    const uint32_t nf = store.num_faces();
    for (uint32_t f = 0; f < nf; ++f) {
        if (store.face_dead(f)) continue;
        uint32_t vi[4];
        Vec3d p[4];
        for (uint32_t k = 0; k < 4; ++k) {
            vi[k] = store.he_vert[4 * f + k];
            p[k] = frame.to_local(store.v_pos[vi[k]]);
        }
        const Vec3d m = (p[0] + p[1] + p[2] + p[3]) * 0.25;
        Vec3d face_n{0, 0, 0};
        for (uint32_t k = 0; k < 4; ++k) {
            const uint32_t k1 = (k + 1) & 3;
            const Vec3d n2 = cross(p[k1] - p[k], m - p[k]);  // twice the area along the normal
            face_n += n2;
            const double len = norm(n2);
            if (len <= 0) continue;
            const Vec3d n = n2 * (1.0 / len);
            const QuadricD q = plane_quadric(n, -dot(n, p[k]), 0.5 * len);
            add_to(store.v_quadric[vi[k]], q, p[k]);
            add_to(store.v_quadric[vi[k1]], q, p[k1]);
        }
        if (settings.boundary_weight <= 0) continue;
        for (uint32_t k = 0; k < 4; ++k) {
            if (store.he_twin[4 * f + k] != kInvalid) continue;
            const uint32_t k1 = (k + 1) & 3;
            const Vec3d e = p[k1] - p[k];
            const Vec3d n = normalized(cross(e, face_n));
            if (dot(n, n) == 0) continue;
            const QuadricD q = plane_quadric(n, -dot(n, p[k]), settings.boundary_weight * dot(e, e));
            add_to(store.v_quadric[vi[k]], q, p[k]);
            add_to(store.v_quadric[vi[k1]], q, p[k1]);
        }
    }
    if (settings.crease_weight <= 0) return;
    QuadricD q;
    const uint32_t nh = store.num_halfedges();
    for (uint32_t h = 0; h < nh; ++h) {
        const uint32_t t = store.he_twin[h];
        if (t == kInvalid || t < h || !crease_plane(store, frame, settings, h, q)) continue;
        const uint32_t a = store.he_vert[h], b = store.head(h);
        add_to(store.v_quadric[a], q, frame.to_local(store.v_pos[a]));
        add_to(store.v_quadric[b], q, frame.to_local(store.v_pos[b]));
    }
}

// Crease planes: through the interior edge, containing the edge and the difference of its two quads' unit
// normals, weighted by crease_weight * (1 - cos theta) / 2 * length^2 (theta: the angle between the
// normals). On a flat or smoothly curved part the weight vanishes (theta^2 / 4); on a thin sheet's rim
// (theta near 180 degrees) it is a boundary plane, which the two sides' planes (the same plane up to
// sign) cannot replace: without it the rim slides inwards at no cost.
Vec3d face_unit_normal(const QuadStore& store, const QuadricFrame& frame, uint32_t f) {
    const Vec3d a = frame.to_local(store.v_pos[store.he_vert[4 * f]]), b = frame.to_local(store.v_pos[store.he_vert[4 * f + 1]]);
    const Vec3d c = frame.to_local(store.v_pos[store.he_vert[4 * f + 2]]), d = frame.to_local(store.v_pos[store.he_vert[4 * f + 3]]);
    return normalized(cross(c - a, d - b));
}

bool crease_plane_of(const QuadricSettings& settings, Vec3d n1, Vec3d n2, Vec3d pa, Vec3d pb, QuadricD& out) {
    const double sharp = 0.5 * (1.0 - dot(n1, n2));
    if (!(sharp > settings.crease_min)) return false;
    const Vec3d e = pb - pa;
    const Vec3d n = normalized(cross(e, n1 - n2));
    if (dot(n, n) == 0) return false;
    out = plane_quadric(n, -dot(n, pa), settings.crease_weight * sharp * dot(e, e));
    return true;
}

bool crease_edge(const QuadStore& store, const QuadricSettings& settings, uint32_t h) {
    if (settings.crease_weight <= 0 || store.he_twin[h] == kInvalid || store.face_dead(he_face(h))) return false;
    return store.he_flags.empty() || !(store.he_flags[h] & kHFeature);  // features: kept by the feature rules
}

bool crease_plane(const QuadStore& store, const QuadricFrame& frame, const QuadricSettings& settings, uint32_t h,
                  QuadricD& out) {
    if (!crease_edge(store, settings, h)) return false;
    const uint32_t t = store.he_twin[h];
    const Vec3d n1 = face_unit_normal(store, frame, he_face(h)), n2 = face_unit_normal(store, frame, he_face(t));
    const Vec3d pa = frame.to_local(store.v_pos[store.he_vert[h]]), pb = frame.to_local(store.v_pos[store.head(h)]);
    return crease_plane_of(settings, n1, n2, pa, pb, out);
}

bool minimize(const QuadricD& q, Vec3d c, double radius, const QuadricSettings& settings, Vec3d& out) {
    out = c;
    const double tr = weight(q);
    if (!(tr > 0)) return true;  // empty quadric: the centroid
    // Offset x from the centroid: (A + eps I) x = r with r = -(A c + b), the residual of A p = -b at c.
    const double eps = settings.regularization * tr;
    const double a00 = q.a00 + eps, a11 = q.a11 + eps, a22 = q.a22 + eps, a01 = q.a01, a02 = q.a02, a12 = q.a12;
    const double r0 = -(q.a00 * c.x + q.a01 * c.y + q.a02 * c.z + q.b0);
    const double r1 = -(q.a01 * c.x + q.a11 * c.y + q.a12 * c.z + q.b1);
    const double r2 = -(q.a02 * c.x + q.a12 * c.y + q.a22 * c.z + q.b2);
    // Cramer's rule on the symmetric 3x3 (positive definite once regularised).
    const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
    const double det = a00 * c00 + a01 * c01 + a02 * c02;
    if (!(std::fabs(det) > 1e-30 * tr * tr * tr)) return false;
    const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
    const double inv = 1.0 / det;
    const Vec3d x{(c00 * r0 + c01 * r1 + c02 * r2) * inv, (c01 * r0 + c11 * r1 + c12 * r2) * inv,
                  (c02 * r0 + c12 * r1 + c22 * r2) * inv};
    if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z)) return false;
    if (radius > 0 && norm(x) > settings.max_offset * radius) return false;
    out = c + x;
    return true;
}

MergeResult evaluate_merge(const QuadStore& store, const QuadricFrame& frame, const uint32_t* verts, uint32_t n,
                           Placement placement, const QuadricSettings& settings) {
    MergeResult r;
    QuadricD q;
    const bool have_q = !store.v_quadric.empty();
    // Local positions (kept for small groups, which are nearly all of them).
    constexpr uint32_t kKeep = 8;
    Vec3d local[kKeep];
    auto pos = [&](uint32_t i) { return i < kKeep ? local[i] : frame.to_local(store.v_pos[verts[i]]); };
    Vec3d c{0, 0, 0};
    for (uint32_t i = 0; i < n; ++i) {
        const Vec3d p = frame.to_local(store.v_pos[verts[i]]);
        if (have_q) add(q, to_double(store.v_quadric[verts[i]], p));
        if (i < kKeep) local[i] = p;
        c += p;
    }
    c = c * (1.0 / double(n ? n : 1));
    double radius2 = 0;
    for (uint32_t i = 0; i < n; ++i) {
        const Vec3d d = pos(i) - c;
        radius2 = std::max(radius2, dot(d, d));
    }

    Vec3d p = c;
    if (placement == Placement::quadric && have_q && !minimize(q, c, std::sqrt(radius2), settings, p)) {
        // Refused: the best of the centroid and the group's own vertices.
        r.fallback = true;
        double best = evaluate(q, c);
        p = c;
        for (uint32_t i = 0; i < n; ++i) {
            const Vec3d pi = pos(i);
            const double e = evaluate(q, pi);
            if (e < best) {
                best = e;
                p = pi;
            }
        }
    }
    r.position = frame.to_world(p);
    r.error = have_q ? std::max(0.0, evaluate(q, p)) : 0.0;
    const double w = weight(q);
    r.mean_sq = w > 0 ? r.error / w : 0.0;
    return r;
}

}  // namespace qlod
