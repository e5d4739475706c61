// SPDX-License-Identifier: MIT
// Wavefront OBJ (polygonal subset) in and out.
//
// Read: v (x y z, extra w or colour values ignored), vt (u [v [w]]), vn, f/fo with any polygon
// size and every corner form v, v/vt, v//vn, v/vt/vn, positive and negative (relative) indices,
// l polylines (l a b c gives the feature edges a-b, b-c), usemtl (faces before the first usemtl
// get the material "default"), mtllib (kept as text), # comments; g, o, s, mg, p and the
// free-form curve and surface statements are skipped. Anything else is an error.
// Write: the same statements, floats in their shortest round-trip form. write_store_obj() writes a
// store's live quads straight from its columns (the out-of-core levels, which are not held as soups).
#pragma once

#include <string>

#include "mesh_io.h"
#include "soup.h"
#include "status.h"
#include "store.h"

namespace qlod {

Status read_obj(const std::string& path, PolygonSoup& out, const ReadSettings& settings = {});
Status write_obj(const std::string& path, const PolygonSoup& soup);

// The live quads of `store` as OBJ, the same bytes as write_obj(path, store_to_soup(store)) without
// building the soup: vertices renumbered in storage order through a column of 4 B a vertex, mapped from
// scratch_dir/obj-vertex-map.col when scratch_dir is not empty (removed before this returns), then the
// quads (usemtl where the material changes) and the feature edges. For stores without texture
// coordinates or normals (stream_ingest's): with them it is a usage error (take store_to_soup and
// write_obj). Written atomically (atomic_file.h).
Status write_store_obj(const std::string& path, const QuadStore& store, const std::string& scratch_dir = {});

}  // namespace qlod
