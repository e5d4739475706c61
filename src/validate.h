// SPDX-License-Identifier: MIT
// validate(): checks every invariant of a QuadStore; tests call it after every operation.
#pragma once

#include <cstdint>

#include "status.h"
#include "store.h"

namespace qlod {

// Checks: sizes of columns agree; twin(twin(h)) == h, twins reversed (same two vertices, opposite
// direction), no twin inside its own quad; live quads reference live vertices only and have four
// distinct vertices; tombstones carry no references; every live vertex has a valid v_out that starts
// at it, its outgoing orbit is closed (interior) or runs boundary to boundary, and the orbit covers
// every half-edge leaving it (so the vertex is manifold); kVBoundary agrees with the orbit;
// live_faces and live_vertices match. Returns the first violation with its element index.
Status validate(const QuadStore& store);

// The same checks, restricted to the given vertices and the quads around them (cheap after a collapse).
Status validate_local(const QuadStore& store, const uint32_t* vertices, uint32_t count);

}  // namespace qlod
