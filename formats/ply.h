// SPDX-License-Identifier: MIT
// PLY (Turk, "The PLY polygon file format", 1994) in and out.
//
// Read: ascii, binary_little_endian and binary_big_endian. Element "vertex" with x, y, z of any
// scalar type among any other properties (skipped); optional per-vertex normals nx ny nz and UVs
// (u v, s t, texture_u texture_v or texture_s texture_t). Element "face" with a list vertex_indices
// (or vertex_index) of any integer count and index types, and optionally a float list texcoord of
// 2 values per corner (MeshLab's per-wedge UVs). Element "edge" with vertex1, vertex2: feature
// edges. Every other element and property is skipped by its declared size. ASCII bodies must hold
// one element per line (as the format's writers do); that is what lets the counts be checked.
// Write: binary little-endian; per-vertex normals and UVs when each vertex has one value, else
// UVs as per-corner texcoord lists (normals are then averaged per vertex), feature edges as "edge".
#pragma once

#include <string>

#include "mesh_io.h"
#include "soup.h"
#include "status.h"

namespace qlod {

Status read_ply(const std::string& path, PolygonSoup& out, const ReadSettings& settings = {});
Status write_ply(const std::string& path, const PolygonSoup& soup);

}  // namespace qlod
