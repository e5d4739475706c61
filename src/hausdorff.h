// SPDX-License-Identifier: MIT
// hausdorff(): symmetric sampled Hausdorff distance between two polygon soups (the Metro approach,
// Cignoni et al. 1998): points sampled on each surface, exact nearest-point distance to the other
// surface's triangles through a bounding-volume hierarchy.
#pragma once

#include <cstdint>
#include <memory>

#include "soup.h"
#include "vec.h"

namespace qlod {

struct HausdorffSettings {
    // Area-weighted points sampled on the faces of each mesh (per direction), on top of every referenced
    // vertex. Quads are split into two triangles (quad_cut), larger polygons fanned from their first corner.
    uint64_t face_samples = 1000000;
    // Which diagonal splits a quad: fan (0-2, from the first corner: every figure of the README), or the
    // shorter one (ties 0-2), as qlod's glTF writer cuts the levels it ships (gltf_level_mesh.h). The two
    // differ only on quads that are not planar, and there by up to the quad's bend: on dragon_split2's
    // 1/4 level in blocks one folded quad at a spike is 1.1e-4 (world units) from the input's apex
    // split 0-2 and 1.3e-5 split 1-3, the shorter diagonal (session 21).
    enum class QuadCut { fan, shorter_diagonal };
    QuadCut quad_cut = QuadCut::fan;
    bool vertex_samples = true;  // also measure from every referenced vertex
    // When in (0, 1): also the q-quantile of each side's sample distances (HausdorffResult::quantile),
    // a statistic of the worst share 1 - q of the surface that one collapse cannot swing as it swings
    // the maximum. Costs 4 B per sample while it runs. 0: not computed.
    double quantile = 0;
};

// Distances in the meshes' units; *_rel divides by the FIRST mesh's bounding-box diagonal (referenced
// vertices). a_to_b is the one-sided distance from samples on a to the surface of b.
struct HausdorffResult {
    double max = 0;       // max(a_to_b_max, b_to_a_max): the symmetric Hausdorff distance
    double mean = 0;      // (a_to_b_mean + b_to_a_mean) / 2
    double max_rel = 0;
    double mean_rel = 0;
    double a_to_b_max = 0, a_to_b_mean = 0;
    double b_to_a_max = 0, b_to_a_mean = 0;
    // (HausdorffSettings::quantile) max of the two sides' q-quantiles of the sample distances: the
    // smallest distance that at most a share 1 - q of a side's samples exceed (0 when not computed).
    double quantile = 0, quantile_rel = 0;
    double a_to_b_quantile = 0, b_to_a_quantile = 0;
    uint64_t a_samples = 0, b_samples = 0;  // points measured from each side
    double diagonal = 0;                     // the first mesh's bounding-box diagonal
    // Where each one-sided maximum was measured: the sample point (on a for a_to_b, on b for b_to_a).
    // Among equal distances the first in the deterministic sample order.
    Vec3d a_to_b_where{0, 0, 0}, b_to_a_where{0, 0, 0};
};

// Deterministic for given inputs and settings, whatever the thread count. A mesh without faces has no
// surface: every distance is then infinite (or 0 when both are empty). Working memory: about 80 B per
// triangle of each mesh (triangle copy 36, BVH nodes ~21, build scratch 16, area prefix 8).
// Speed: see bench/bench_hausdorff.cpp.
HausdorffResult hausdorff(const PolygonSoup& a, const PolygonSoup& b, const HausdorffSettings& settings = {});

// The first mesh of many comparisons, prepared once (its triangles and BVH): a chain's input against each
// of its levels builds the input's BVH once instead of once per level. measure(b) equals hausdorff(a, b),
// field for field. Keeps a reference to `a`, which must outlive it.
class HausdorffReference {
public:
    // a's quads are cut as `cut` says (HausdorffSettings::quad_cut; measure() cuts b's by its settings).
    explicit HausdorffReference(const PolygonSoup& a, HausdorffSettings::QuadCut cut = HausdorffSettings::QuadCut::fan);
    ~HausdorffReference();
    HausdorffReference(const HausdorffReference&) = delete;
    HausdorffReference& operator=(const HausdorffReference&) = delete;
    HausdorffResult measure(const PolygonSoup& b, const HausdorffSettings& settings = {}) const;

private:
    struct Prepared;
    const PolygonSoup& a_;
    std::unique_ptr<Prepared> p_;
};

}  // namespace qlod
