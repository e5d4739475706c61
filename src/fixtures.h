// SPDX-License-Identifier: MIT
// Tiny quad meshes drawn in code, with exactly known connectivity, for the operator and driver tests
// (STYLE.md: "tiny meshes drawn in code with exact expected output"), and the topology summary the
// tests assert after every operation. Not for production paths (fixtures allocate freely).
//
// Index conventions (all fixtures CCW seen from outside):
//  grid n x m:      vertex (i, j) = j * (n + 1) + i at (i, j, 0), 0 <= i <= n, 0 <= j <= m;
//                   quad (i, j) = j * n + i = (v(i,j), v(i+1,j), v(i+1,j+1), v(i,j+1)).
//  torus n x m:     vertex (i, j) = j * n + i, i around the tube's axis (angle 2 pi i / n, radius R),
//                   j around the tube (radius r); quad (i, j) = j * n + i = (v(i,j), v(i+1,j),
//                   v(i+1,j+1), v(i,j+1)) with indices mod n, m. Needs n, m >= 3 (no double edges).
//  cylinder n x m:  open tube, vertex (i, j) = j * n + i at (cos, sin of 2 pi i / n, j), quads as the torus
//                   around and as the grid up; m quads high, two boundary loops of n edges.
//  cube:            vertex x + 2y + 4z at (x, y, z) in {0,1}^3; quads bottom, top, front (y=0),
//                   back, left (x=0), right.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "store.h"

namespace qlod {

// A store from positions and quads; twins by matching each half-edge with its reverse (the fixture
// must not have an edge used twice in one direction), then rebuild_vertex_links().
void make_store(QuadStore& out, const std::vector<Vec3f>& positions, const std::vector<std::array<uint32_t, 4>>& quads);

void make_grid(QuadStore& out, uint32_t n, uint32_t m);
void make_torus(QuadStore& out, uint32_t n, uint32_t m, float R = 2.0f, float r = 1.0f);
// An 80 x 40 torus (3200 quads) whose vertices are lifted along z by up to 0.05, by a hash of their index:
// its collapses' errors differ, spread over several of the global poly-chord sort's error steps.
void make_jittered_torus(QuadStore& out);
void make_cylinder(QuadStore& out, uint32_t n, uint32_t m);
void make_cube(QuadStore& out);

// Grid 6 x 6 with the edge v(3,3)-v(4,3) rotated (quads 15 and 21 replaced): interior valences
// v(3,3) = 3, v(4,3) = 3, v(4,4) = 5, v(3,2) = 5; the two valence 3/5 pairs are the edges
// v(3,3)-v(3,2) and v(4,3)-v(4,4). Interior positions relaxed (Tutte) so every quad is convex.
void make_valence35(QuadStore& out);

// Three quads forming a square disk whose doublets cascade: vertices 0 = v, 1 = x (interior),
// 2 = w, 3 = y, 4 = z, 5 = p (boundary square w-y-z-p); quads (v, x, w, y), (v, y, z, x), (x, z, p, w).
// v is a doublet; removing it leaves x a doublet; removing that leaves the one quad (w, y, z, p).
void make_doublet_cascade(QuadStore& out);

// Four quads around the edge 0-1 between two interior vertices of valence 3, A = 0 at (0, 0, h) and
// B = 1 at (1, 0, h), the rest in the plane z = 0: (0, 1, 2, 3), (1, 0, 4, 5), (0, 3, 6, 4), (1, 5, 7, 2)
// with 2 (1, 1), 3 (0, 1), 4 (0, -1), 5 (1, -1), 6 (-1, 0), 7 (2, 0). The chord of the first two quads
// (boundary edge 4-5, then 0-1, then boundary edge 2-3) merges A with B into a vertex of valence 2:
// its doublet removal leaves the one quad (3~2, 6, 4~5, 7) and takes the ridge of height h away.
void make_doublet_chord(QuadStore& out, float h);

// The next two are for topology: the merged vertices sit on the torus at their quad's middle, and on a
// torus this coarse some quads around them are not convex (a geometric check would say normal_flip).
// Torus 6 x 6 after the quad collapse of quad (1, 1) along corners 0-2: row 1 and
// column 1 have become one poly-chord that runs alongside itself at v(1,1) (group {v(1,1), v(2,1),
// v(1,2)}). Collapsing it gives a regular 5 x 5 torus.
void make_self_adjacent_torus(QuadStore& out);

// Torus 6 x 6 after quad collapses of quads (1,1), (4,4) and (1,4) (corners 0-2): rows 1, 4
// and columns 1, 4 have become one poly-chord crossing itself in quad (4, 1) = 10. Collapsing it gives a
// regular 4 x 4 torus.
void make_self_intersecting_torus(QuadStore& out);

// What the invariant checks compare before and after an operation.
struct Topology {
    int64_t vertices = 0, edges = 0, faces = 0;  // live elements
    uint32_t boundary_loops = 0;
    uint32_t components = 0;
    int64_t euler() const { return vertices - edges + faces; }
};
// Counts live elements, boundary loops (by walking boundary half-edges) and connected components.
// Needs a valid store (validate()). O(size).
Topology topology(const QuadStore& s);

}  // namespace qlod
