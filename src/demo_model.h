// SPDX-License-Identifier: MIT
// make_bumpy_torus(): the model `qlod demo` works on, generated so the demo needs no input file.
// Like the paper's bumpy torus (Daniels et al. 2008, Fig. 6): a triangulated torus with smooth
// bumps that one Catmull-Clark split (catmull_clark.h) turns into an irregular quad mesh.
#pragma once

#include <cstdint>

#include "soup.h"

namespace qlod {

struct DemoSettings {
    double major_radius = 1.0;        // centre of the torus to the centre of the tube
    double minor_radius = 0.35;       // radius of the tube before the bumps
    uint32_t major_segments = 180;    // grid cells around the torus (>= 3)
    uint32_t minor_segments = 80;     // grid cells around the tube (>= 3)
    double bump_height = 0.12;        // bump amplitude, relative to minor_radius
    uint32_t bumps_major = 9;         // bump periods around the torus
    uint32_t bumps_minor = 5;         // bump periods around the tube
    bool uvs = true;                  // per-corner UVs (u around the torus, v around the tube; one seam each way)
};

// Writes a closed genus-1 triangle mesh into `out` (replacing its contents), deterministic for
// given settings: V = major_segments * minor_segments vertices and 2V triangles, each grid cell
// (i, j)-(i+1, j)-(i+1, j+1)-(i, j+1) cut along the same diagonal, so every vertex has valence 6;
// counter-clockwise seen from outside. The tube radius at angles (u, v) is
//   minor_radius * (1 + bump_height * (0.7 sin(bumps_major u) sin(bumps_minor v)
//                                     + 0.3 sin(2 bumps_major u + bumps_minor v))).
// With the defaults: 14400 vertices, 28800 triangles, 43200 edges; one split gives 86400 quads
// on 86400 vertices (valences 6 at the old vertices, 4 at edge points, 3 at face points).
void make_bumpy_torus(PolygonSoup& out, const DemoSettings& s = {});

}  // namespace qlod
