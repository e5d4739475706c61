// SPDX-License-Identifier: MIT
// polychord_terms(): the valence and edge terms of a traced poly-chord's priority (Daniels et al. 2008,
// Sec. 3.2: E_v over its groups, E_d the longest summed length of the crossed edges inside one group), with
// the two checks that need no quadric: the valence cap and E_v's worst single term. Shared by the in-core
// driver (simplify.cpp) and the global rounds of the out-of-core path (global_polychord.cpp), which read
// the members' valences from different places (a cached column, the store).
#pragma once

#include <algorithm>
#include <cstdint>

#include "ops.h"
#include "priority.h"

namespace qlod {

struct PolychordTerms {
    double ed = 0;  // object units (the caller scales)
    double ev = 0;
};

// False when some group's merged vertex would exceed max_valence (when > 0) and its members' largest
// valence, or when E_v's worst term exceeds max_worst. valence(v), boundary(v): a member's current ones.
template <class Valence, class Boundary>
bool polychord_terms(const PolyChord& pc, ValenceRule rule, uint32_t max_valence, double max_worst, Valence valence,
                     Boundary boundary, PolychordTerms& out) {
    PolychordValence pv(rule);
    double ed = 0;
    for (uint32_t g = 0; g < pc.num_groups(); ++g) {
        pv.begin_group(int(pc.group_valence_after[g]), pc.group_boundary[g] != 0);
        const uint32_t* gv = pc.group(g);
        int old_max = 0;
        for (uint32_t i = 0; i < pc.group_size(g); ++i) {
            const int val = valence(gv[i]);
            pv.add_vertex(val, boundary(gv[i]));
            old_max = std::max(old_max, val);
        }
        pv.end_group();
        const int nv = int(pc.group_valence_after[g]);
        if (max_valence > 0 && nv > int(max_valence) && nv > old_max) return false;
        ed = std::max(ed, double(pc.group_edge_length[g]));
    }
    if (pv.worst() > max_worst) return false;
    out.ed = ed;
    out.ev = pv.value();
    return true;
}

}  // namespace qlod
