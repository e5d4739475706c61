// SPDX-License-Identifier: MIT
// The stats of one mesh (and optionally its Hausdorff distance to another) as JSON and as a readable
// table. The JSON object is the per-level schema of `qlod stats --json` and `qlod build --report`:
// top-level fields named as in MeshStats (vertices, faces, quads, triangles, polygons, boundary_loops,
// components, genus, ideal_pct, critical, worst_valence, sj_min, sj_mean, sj_p5, sj_below_0_3_pct, ...),
// histograms as {"bins": [edges, one more than counts], "counts": [...]}, the rules as strings
// (ideal_rule, genus_rule, sj_rule, angle_rule), and null for a figure that is undefined (NaN, or
// genus -1).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "hausdorff.h"
#include "metrics.h"

namespace qlod {

nlohmann::json stats_to_json(const MeshStats& s);
// {"max", "mean", "max_rel", "mean_rel", "a_to_b_max", ..., "diagonal"}; infinite values become null.
nlohmann::json hausdorff_to_json(const HausdorffResult& h);

// Multi-line, aligned, for people; ends with a newline.
std::string stats_to_text(const MeshStats& s);
std::string hausdorff_to_text(const HausdorffResult& h);

}  // namespace qlod
