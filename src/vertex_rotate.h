// SPDX-License-Identifier: MIT
// Vertex rotation (Tarini et al. 2010, "Practical quad mesh simplification", Sec. 4, "vertex rotation"):
// every edge at an interior vertex v is turned at once to the far corner of the quad it bounds, so v keeps
// its valence, its k neighbours n_i lose one edge each and the k far corners d_i gain one. No vertex
// moves; the quad count stays.
//
// Naming: v's outgoing half-edges h_0..h_{k-1}, counter-clockwise from v_out[v]; quad Q_i of h_i is
// (v, n_i, d_i, n_i+1). After the rotation Q_i's slot holds (v, d_i-1, n_i, d_i) (indices mod k): the
// ring half-edges d_i-1 -> n_i and n_i -> d_i at corners 1 and 2, the new spokes at corners 0 and 3.
#pragma once

#include <cstdint>

#include "ops.h"

namespace qlod {

// How much the rotation lowers the summed valence energy (edge_rotate.h valence_energy) of the 2k ring
// vertices (positive: better); 0 when v is not an interior live vertex. O(sum of the ring's valences).
int vertex_rotation_gain(const QuadStore& store, uint32_t v);

// Is the rotation of v legal? Reject::none when it is.
//  stale          v is dead;
//  boundary       v lies on a boundary;
//  feature        v is a feature vertex or corner, or an edge at v is a feature edge, seam or material
//                 boundary (or the quads around v differ in material);
//  locked         v or a ring vertex is kVLocked;
//  non_manifold   v has fewer than three quads, or the 2k ring vertices are not distinct (nor from v);
//  link_condition an edge v-d_i exists already, or a neighbour n_i would go below valence 3 inside
//                 (a doublet) or 2 on a boundary;
//  normal_flip    a new quad would have a scaled Jacobian below limits.min_sj, fold, or flip its UVs (trial
//                 application, ops.h: applied and put back exactly);
//  deviation      limits.max_deviation > 0 and the rotation would move the surface by more than that share of the
//                 quads' edge length (rotation_deviation.h; the last test, after every other).
Reject check_vertex_rotation(QuadStore& store, uint32_t v, OpScratch& scratch, const RotationLimits& limits = {});

// Applies a legal rotation in place (see above); twins, flags and corner attributes travel with the ring
// half-edges, v's new corners take its old corner attributes, d_i's new corner those of its old one.
// v_out of v and the ring fixed. Touched: v, the ring vertices and the k quads.
void apply_vertex_rotation(QuadStore& store, uint32_t v, Touched& touched);

}  // namespace qlod
