// SPDX-License-Identifier: MIT
// Wavefront OBJ (polygonal subset) in and out.
//
// Read: v (x y z, extra w or colour values ignored), vt (u [v [w]]), vn, f/fo with any polygon
// size and every corner form v, v/vt, v//vn, v/vt/vn, positive and negative (relative) indices,
// l polylines (l a b c gives the feature edges a-b, b-c), usemtl (faces before the first usemtl
// get the material "default"), mtllib (kept as text), # comments; g, o, s, mg, p and the
// free-form curve and surface statements are skipped. Anything else is an error.
// Write: the same statements, floats in their shortest round-trip form.
#pragma once

#include <string>

#include "mesh_io.h"
#include "soup.h"
#include "status.h"

namespace qlod {

Status read_obj(const std::string& path, PolygonSoup& out, const ReadSettings& settings = {});
Status write_obj(const std::string& path, const PolygonSoup& soup);

}  // namespace qlod
