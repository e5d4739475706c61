// SPDX-License-Identifier: MIT
// Feature annotation (Daniels et al. 2008, "Sharp Features"; see feature_curves.h).
// Method: one pass over the half-edges with a twin, flagging the edge when any source says so (dihedral
// angle between the two quads' diagonal normals, differing UVs at either end, differing materials), then
// feature valences by one pass over the flagged edges (each counted once).
#include "feature_curves.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>

namespace qlod {

namespace {

Vec3d face_normal(const QuadStore& s, uint32_t f) {
    const uint32_t* q = &s.he_vert[4 * f];
    return cross(to_d(s.v_pos[q[2]]) - to_d(s.v_pos[q[0]]), to_d(s.v_pos[q[3]]) - to_d(s.v_pos[q[1]]));
}

bool same_uv(const QuadStore& s, uint32_t i, uint32_t j) {
    if (i == j) return true;
    if (i == kInvalid || j == kInvalid) return false;
    return s.uv[i].x == s.uv[j].x && s.uv[i].y == s.uv[j].y;
}

}  // namespace

void mark_feature_vertices(QuadStore& s, FeatureReport* report) {
    const uint32_t nv = s.num_vertices(), nh = s.num_halfedges();
    std::vector<uint32_t> fv(nv, 0);
    uint32_t edges = 0;
    if (!s.he_flags.empty())
        for (uint32_t h = 0; h < nh; ++h) {
            if (s.he_vert[h] == kInvalid || !(s.he_flags[h] & kHFeature)) continue;
            const uint32_t t = s.he_twin[h];
            if (t != kInvalid && t < h) continue;  // each edge once
            ++edges;
            ++fv[s.he_vert[h]];
            ++fv[s.head(h)];
        }
    uint32_t vertices = 0, corners = 0;
    for (uint32_t v = 0; v < nv; ++v) {
        if (s.vertex_dead(v)) continue;
        s.v_flags[v] &= uint8_t(~(kVFeature | kVCorner));
        if (fv[v] == 0) continue;
        ++vertices;
        s.v_flags[v] |= kVFeature;
        if (fv[v] != 2 || s.is_boundary_vertex(v)) {
            s.v_flags[v] |= kVCorner;
            ++corners;
        }
    }
    if (report) {
        report->edges = edges;
        report->vertices = vertices;
        report->corners = corners;
    }
}

bool uv_sides_differ(const QuadStore& s, uint32_t h) {
    // Corner UVs: at the tail of h, he_uv[h] and he_uv[next(t)]; at its head, he_uv[next(h)] and he_uv[t].
    const uint32_t t = s.he_twin[h];
    return !same_uv(s, s.he_uv[h], s.he_uv[he_next(t)]) || !same_uv(s, s.he_uv[he_next(h)], s.he_uv[t]);
}

void annotate_features(QuadStore& s, const FeatureSettings& cfg, FeatureReport* report) {
    FeatureReport r;
    const uint32_t nh = s.num_halfedges();
    const bool angle = cfg.angle_deg > 0;
    const double cos_max = std::cos(cfg.angle_deg * 3.14159265358979323846 / 180.0);
    const bool seams = cfg.uv_seams && !s.he_uv.empty();
    const bool mats = cfg.material_boundaries && !s.f_material.empty();
    if (s.he_flags.empty() && (angle || seams || mats)) s.he_flags.assign(nh, 0);
    for (uint32_t h = 0; h < nh; ++h) {
        const uint32_t t = s.he_twin[h];
        if (s.he_vert[h] == kInvalid || t == kInvalid || t < h) continue;
        uint8_t add = 0;
        if (!s.he_flags.empty() && (s.he_flags[h] & kHFeature)) ++r.input_edges;
        if (angle) {
            const Vec3d a = face_normal(s, he_face(h)), b = face_normal(s, he_face(t));
            const double la = norm(a), lb = norm(b);
            if (la > 0 && lb > 0 && dot(a, b) < cos_max * la * lb) add |= kHFeature, ++r.angle_edges;
        }
        if (seams && uv_sides_differ(s, h)) add |= kHFeature | kHSeam, ++r.seam_edges;
        if (mats && s.f_material[he_face(h)] != s.f_material[he_face(t)])
            add |= kHFeature | kHMaterial, ++r.material_edges;
        if (add) {
            s.he_flags[h] |= add;
            s.he_flags[t] |= add;
        }
    }
    mark_feature_vertices(s, &r);
    if (report) *report = r;
}

Status read_feature_file(const std::string& path, size_t num_vertices, std::vector<uint32_t>& pairs) {
    std::ifstream in(path);
    if (!in) return Status::io(path + ": cannot open feature file");
    std::vector<uint64_t> raw;
    std::vector<uint32_t> line_of;
    int base = -1;  // -1: decide from the indices
    std::string line;
    bool first = true;
    for (uint32_t no = 1; std::getline(in, line); ++no) {
        const size_t hash = line.find('#');
        if (hash != std::string::npos) line.resize(hash);
        const char* p = line.c_str();
        while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
        if (!*p) continue;
        if (first && line.compare(size_t(p - line.c_str()), 4, "base") == 0) {
            first = false;
            char* end;
            const long b = std::strtol(p + 4, &end, 10);
            while (*end == ' ' || *end == '\t' || *end == '\r') ++end;
            if ((b != 0 && b != 1) || *end) return Status::bad_input(path + ":" + std::to_string(no) + ": base must be 0 or 1");
            base = int(b);
            continue;
        }
        first = false;
        uint64_t v[2];
        for (int k = 0; k < 2; ++k) {
            while (*p == ' ' || *p == '\t') ++p;
            if (*p < '0' || *p > '9')
                return Status::bad_input(path + ":" + std::to_string(no) + ": expected two vertex indices");
            char* end;
            errno = 0;
            v[k] = std::strtoull(p, &end, 10);
            if (errno) return Status::bad_input(path + ":" + std::to_string(no) + ": index out of range");
            p = end;
        }
        while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
        if (*p) return Status::bad_input(path + ":" + std::to_string(no) + ": expected two vertex indices");
        raw.push_back(v[0]);
        raw.push_back(v[1]);
        line_of.push_back(no);
    }
    if (base < 0) base = std::find(raw.begin(), raw.end(), 0) != raw.end() ? 0 : 1;
    for (size_t i = 0; i < raw.size(); ++i) {
        const uint64_t v = raw[i];
        if ((base == 1 && v == 0) || v - base >= num_vertices)
            return Status::bad_input(path + ":" + std::to_string(line_of[i / 2]) + ": vertex index " + std::to_string(v) +
                                     " is out of range (" + std::to_string(num_vertices) + " vertices, " +
                                     std::to_string(base) + "-based)");
        pairs.push_back(uint32_t(v - base));
    }
    return Status::ok();
}

Vec3f feature_constrained_position(const QuadStore& s, const uint32_t* group, uint32_t n, Vec3f proposed) {
    // A corner (or lock) absorbs the others in place: corners never move.
    for (uint32_t i = 0; i < n; ++i)
        if (s.v_flags[group[i]] & (kVCorner | kVLocked)) return s.v_pos[group[i]];
    uint32_t f[2], nf = 0;
    for (uint32_t i = 0; i < n && nf < 2; ++i)
        if (s.v_flags[group[i]] & (kVFeature | kVCorner | kVLocked)) f[nf++] = group[i];
    if (nf == 0) {
        // Open boundaries: the same rule for boundary members, so a boundary vertex never moves inwards.
        for (uint32_t i = 0; i < n && nf < 2; ++i)
            if (s.is_boundary_vertex(group[i])) f[nf++] = group[i];
        if (nf == 0) return proposed;
    }
    if (nf == 1) return s.v_pos[f[0]];
    // Nearest point of the segment f0-f1.
    const Vec3d a = to_d(s.v_pos[f[0]]), b = to_d(s.v_pos[f[1]]), d = b - a;
    const double dd = dot(d, d);
    const double t = dd > 0 ? std::max(0.0, std::min(1.0, dot(to_d(proposed) - a, d) / dd)) : 0.0;
    return to_f(a + d * t);
}

}  // namespace qlod
