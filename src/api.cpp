// SPDX-License-Identifier: MIT
// build_lods() (qlod.h): the public call, assembled from the library's stages exactly as `qlod build`
// runs them: soup (soup.h), Catmull-Clark split of non-quad inputs (catmull_clark.h), store
// (build_store.h), optional dihedral features (feature_curves.h), the QMS chain (lod.h), smoothing on the
// input surface (smooth.h), figures (metrics.h) and Hausdorff distances (hausdorff.h).
#include "qlod.h"

#include <cmath>
#include <exception>
#include <memory>
#include <new>

#include "build_store.h"
#include "catmull_clark.h"
#include "closest_point.h"
#include "column.h"
#include "feature_curves.h"
#include "hausdorff.h"
#include "lod.h"
#include "metrics.h"
#include "smooth.h"

namespace qlod {
namespace {

LodResult failure(const Status& s) {
    LodResult r;
    r.ok = false;
    r.error_kind = int(s.kind());
    r.error = s.message();
    return r;
}

Status to_soup(const LodMesh& m, PolygonSoup& out) {
    if (m.positions.size() % 3 != 0) return Status::error(ErrorKind::usage, "build_lods: positions.size() is not a multiple of 3");
    const size_t nv = m.num_vertices();
    for (float x : m.positions)
        if (!std::isfinite(x)) return Status::bad_input("build_lods: a position is not finite");
    size_t corners = 0;
    if (m.face_sizes.empty()) {
        if (m.indices.size() % 4 != 0) return Status::error(ErrorKind::usage, "build_lods: indices.size() is not a multiple of 4 (quads)");
        corners = m.indices.size();
    } else {
        for (uint32_t n : m.face_sizes) {
            if (n < 3) return Status::bad_input("build_lods: a face has fewer than 3 corners");
            corners += n;
        }
        if (corners != m.indices.size()) return Status::error(ErrorKind::usage, "build_lods: face_sizes do not sum to indices.size()");
    }
    if (!m.uvs.empty() && m.uvs.size() != 2 * corners)
        return Status::error(ErrorKind::usage, "build_lods: uvs must hold one (u, v) pair per corner");
    for (size_t i = 0; i < m.indices.size(); ++i)
        if (m.indices[i] >= nv)
            return Status::bad_input("build_lods: index " + std::to_string(i) + " (" + std::to_string(m.indices[i]) +
                                     ") is out of range: " + std::to_string(nv) + " vertices");
    out = PolygonSoup();
    out.positions.resize(nv);
    for (size_t v = 0; v < nv; ++v) out.positions[v] = Vec3f{m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
    if (!m.uvs.empty()) {
        out.uvs.resize(corners);
        for (size_t c = 0; c < corners; ++c) out.uvs[c] = Vec2f{m.uvs[2 * c], m.uvs[2 * c + 1]};
    }
    std::vector<uint32_t> uv_idx;
    size_t at = 0;
    const size_t nf = m.num_faces();
    for (size_t f = 0; f < nf; ++f) {
        const uint32_t n = m.face_sizes.empty() ? 4 : m.face_sizes[f];
        uv_idx.resize(n);
        for (uint32_t k = 0; k < n; ++k) uv_idx[k] = uint32_t(at + k);
        out.add_face(&m.indices[at], n, m.uvs.empty() ? nullptr : uv_idx.data());
        at += n;
    }
    return Status::ok();
}

void from_soup(const PolygonSoup& s, LodMesh& out) {
    out = LodMesh();
    out.positions.reserve(3 * s.num_vertices());
    for (size_t v = 0; v < s.num_vertices(); ++v) {
        const Vec3f p = s.positions[v];
        out.positions.insert(out.positions.end(), {p.x, p.y, p.z});
    }
    const bool uvs = !s.corner_uv.empty();
    for (size_t f = 0; f < s.num_faces(); ++f) {
        const uint32_t* q = s.face(f);
        for (uint32_t k = 0; k < 4; ++k) {
            out.indices.push_back(q[k]);
            if (uvs) {
                const uint32_t t = s.corner_uv[s.face_start[f] + k];
                const Vec2f uv = t == kInvalid ? Vec2f{0, 0} : s.uvs[t];
                out.uvs.insert(out.uvs.end(), {uv.x, uv.y});
            }
        }
    }
}

}  // namespace

const char* version() { return QLOD_LIBRARY_VERSION; }

namespace {
LodResult build_lods_unguarded(const LodMesh& input, const LodSettings& settings);
}  // namespace

// The library reports, it does not throw (qlod.h): memory exhausted (std::bad_alloc, or a column that
// could not grow) is error kind 5, anything else thrown below is 6. Nothing the caller gave is changed.
LodResult build_lods(const LodMesh& input, const LodSettings& settings) {
    try {
        return build_lods_unguarded(input, settings);
    } catch (const ColumnSpaceError& e) {
        return failure(Status::error(e.on_disk() ? ErrorKind::io : ErrorKind::budget, std::string("build_lods: ") + e.what()));
    } catch (const std::bad_alloc&) {
        return failure(Status::error(ErrorKind::budget, "build_lods: out of memory"));
    } catch (const std::exception& e) {
        return failure(Status::error(ErrorKind::internal, std::string("build_lods: internal error: ") + e.what()));
    }
}

namespace {

LodResult build_lods_unguarded(const LodMesh& input, const LodSettings& settings) {
    PolygonSoup soup;
    if (Status s = to_soup(input, soup); !s) return failure(s);
    if (soup.num_faces() == 0) return failure(Status::bad_input("build_lods: the mesh has no faces"));
    bool all_quads = true;
    for (size_t f = 0; f < soup.num_faces() && all_quads; ++f) all_quads = soup.face_size(f) == 4;
    PolygonSoup split;
    if (!all_quads)
        if (Status s = catmull_clark_split(soup, split); !s) return failure(s);
    const PolygonSoup& quads = all_quads ? soup : split;

    QuadStore store;
    if (Status s = store.init(); !s) return failure(s);
    BuildReport br;
    if (Status s = build_store(quads, store, br); !s) return failure(s);
    if (settings.feature_angle > 0) {
        FeatureSettings fs;
        fs.angle_deg = settings.feature_angle;
        fs.uv_seams = false;
        fs.material_boundaries = false;
        annotate_features(store, fs);
    }

    SimplifySettings ss;
    ss.target_quads = settings.target_quads;
    ss.target_ratio = settings.ratio;
    ss.levels = settings.levels;
    ss.max_error = settings.max_error;
    ss.weights.alpha_q = settings.alpha_q;
    ss.weights.alpha_d = settings.alpha_d;
    ss.weights.alpha_v = settings.alpha_v;
    if (!(settings.alpha_q >= 0 && settings.alpha_d >= 0 && settings.alpha_v >= 0) ||
        std::abs(settings.alpha_q + settings.alpha_d + settings.alpha_v - 1) > 1e-6)
        return failure(Status::error(ErrorKind::usage, "build_lods: the alphas must be non-negative and sum to 1"));
    LodChain chain;
    if (Status s = build_lod_chain(store, ss, chain); !s) return failure(s);

    if (settings.smooth && chain.levels.size() > 1) {
        SurfaceProjector surface;
        surface.build(soup);
        for (size_t i = 1; i < chain.levels.size(); ++i)
            if (Status s = smooth_quads(chain.levels[i].mesh, &surface, SmoothSettings{}, nullptr); !s) return failure(s);
    }

    LodResult r;
    r.ok = true;
    HausdorffSettings hs;
    hs.face_samples = settings.hausdorff_samples;
    r.levels.resize(chain.levels.size());
    std::unique_ptr<HausdorffReference> reference;  // the input's BVH, built once for every level
    if (settings.measure && chain.levels.size() > 1) reference = std::make_unique<HausdorffReference>(soup);
    for (size_t i = 0; i < chain.levels.size(); ++i) {
        const PolygonSoup& mesh = chain.levels[i].mesh;
        const LevelInfo& info = chain.levels[i].info;
        ChainLevel& out = r.levels[i];
        from_soup(mesh, out.mesh);
        const MeshStats st = compute_stats(mesh);
        LodLevelStats& ls = out.stats;
        ls.level = info.index;
        ls.target = info.target;
        ls.quads = uint32_t(st.quads);
        ls.vertices = uint32_t(st.vertices);
        ls.reached = i == 0 || info.reached;
        ls.stop_reason = i == 0 ? "input" : stop_reason_name(info.reason);
        ls.ideal_pct = st.ideal_pct;
        ls.worst_valence = st.worst_valence;
        ls.sj_min = st.sj_min;
        ls.sj_mean = st.sj_mean;
        ls.seconds = info.seconds;
        if (settings.measure && i > 0) {
            const HausdorffResult hd = reference->measure(mesh, hs);
            ls.hausdorff = hd.max;
            ls.hausdorff_rel = hd.max_rel;
        }
    }
    return r;
}

}  // namespace

}  // namespace qlod
