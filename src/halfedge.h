// SPDX-License-Identifier: MIT
// Implicit quad half-edges (STYLE.md rule 2; QMS-NOTES.md "Indexing").
//
// A quad and its four half-edges, counter-clockwise seen from outside:
//
//        v3 <------ 4f+2 ------ v2
//        |                      ^
//      4f+3        quad f      4f+1
//        v                      |
//        v0 ------ 4f+0 ------> v1
//
// Half-edge h = 4f + k runs from he_vert[h] to he_vert[next(h)]; the quad index buffer is the
// half-edge-to-vertex column. opp(h) = h ^ 2 is the edge across the quad; a chord (the dual edge
// pair crossing a quad through h and opp(h)) has id 2f + (k & 1).
#pragma once

#include <cstdint>

namespace qlod {

inline uint32_t he_face(uint32_t h) { return h >> 2; }
inline uint32_t he_corner(uint32_t h) { return h & 3; }
inline uint32_t he_next(uint32_t h) { return (h & ~3u) | ((h + 1) & 3u); }
inline uint32_t he_prev(uint32_t h) { return (h & ~3u) | ((h + 3) & 3u); }
inline uint32_t he_opp(uint32_t h) { return h ^ 2u; }
inline uint32_t he_of(uint32_t f, uint32_t k) { return 4 * f + k; }
inline uint32_t chord_of(uint32_t h) { return 2 * (h >> 2) + (h & 1); }

}  // namespace qlod
