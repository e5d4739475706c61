// SPDX-License-Identifier: MIT
// The QMS priority of a collapse (Daniels et al. 2008, Sec. 3.2):
//     E = a_q (1 - e^-Eq) + a_d (1 - e^-Ed) + a_v (1 - e^-Ev),   a_q + a_d + a_v = 1,
// smallest first. Eq is the worst quadric error over the merged groups, Ed the longest collapsed edge
// (poly-chord: the summed length of the crossed edges of a group; quad: the distance between the two
// merged corners), Ev the valence term.
//
// Normalisation (so the alphas mean the same on every model and at every level): both geometric terms
// are lengths in units of the bounding-box diagonal. Eq = sqrt(Q(v~) / trace(A)), the area-weighted RMS
// distance of the merged vertex to its planes in the quadric frame (quadric.h: diagonal 1); Ed = length /
// diagonal. Both stay well below 1, where 1 - e^-x ~ x, so a_q and a_d weigh diagonal fractions linearly.
// Valence deviations are taken from 4 at interior vertices and 3 at boundary vertices (the ideal rule of
// metrics.h). The paper prints the a/c (and poly-chord) terms as beta * (|nu(v) - 4| - |nu(v~) - 4|) with
// beta = 1 only when that difference is positive, i.e. it would charge collapses that improve a vertex,
// while its delta terms for b and d charge deteriorations (|nu - 5| - |nu - 4| when positive) and the text
// says E_v "penalizes collapses that lower the quality". ValenceRule::paper reads every term the
// consistent way: each vertex is charged max(0, new deviation - old deviation). ValenceRule::signed_change
// drops the switches, so improvements lower E_v (and E can go below 0); see SimplifySettings.
#pragma once

#include <cstdint>

namespace qlod {

enum class ValenceRule : uint8_t {
    paper,          // beta/delta switches: only deteriorations count (E_v >= 0)
    signed_change,  // every change counts, improvements with a negative sign
};

struct PriorityWeights {
    // The paper's results use alpha_v >= 0.95 and leave the rest open. The other 0.05 goes to E_q: with
    // E_d in the tie-break (0.025 / 0.025) the Hausdorff distance to the input was up to 2.4x larger
    // (blub at 1/4: 0.52 % against 0.22 % of the diagonal), as shorter chords went before flatter ones.
    // A trace of E_d (0.001, session 16) orders the collapses that E_v and E_q cannot tell apart (a flat
    // part's, E_q exactly 0 since the quadrics are stored about their vertices, store.h) shortest first,
    // so a flat part is simplified evenly instead of in storage order. The quadrics' float noise did that
    // by chance before. Medians of six storage orders of the four shared quad models, 12 levels, against
    // the float quadrics without E_d: worst point 0.96x, mean distance 1.01x (exact quadrics alone 1.03x,
    // 1.03x; horse's 1/4 2.0x); the remeshing bench's eight runs 1.06x (exact alone 1.31x); E_d 0.0005:
    // 0.92x / 0.92x and 1.22x, 0.002: 1.01x / 0.98x and 1.04x. Over six storage orders the remeshing is
    // 1.09x (session 17, README Remeshing). qlod.h's LodSettings repeats these (test_api checks them).
    double alpha_q = 0.049;  // quadric error term
    double alpha_d = 0.001;  // collapsed length term
    double alpha_v = 0.95;   // valence term
    ValenceRule rule = ValenceRule::paper;
    // Scales the alphas so they sum to 1 (all zero: the default weights). Returns false if any was negative.
    bool normalize();
};

struct PriorityTerms {
    double eq = 0;  // RMS quadric distance / diagonal (worst group)
    double ed = 0;  // collapsed length / diagonal (longest)
    double ev = 0;  // valence term
};

inline int valence_deviation(int valence, bool boundary) {
    const int d = valence - (boundary ? 3 : 4);
    return d < 0 ? -d : d;
}

// One vertex's charge: new deviation - old deviation, clamped at 0 by the paper rule.
inline double valence_charge(int old_dev, int new_dev, ValenceRule rule) {
    const int d = new_dev - old_dev;
    return rule == ValenceRule::paper && d < 0 ? 0.0 : double(d);
}

// E_v of the quadrilateral collapse of quad (a, b, c, d) merging a and c (paper's E_v(q)):
// nu(v~) = nu(a) + nu(c) - 2, and b and d lose one edge each. Valences are edge counts (store.h).
double quad_valence_term(int na, int nb, int nc, int nd, bool ba, bool bb, bool bc, bool bd, ValenceRule rule);

// E_v of a poly-chord collapse (paper's E_v(p)): the worst charge over all vertices of all groups plus
// the mean over groups of the mean charge in the group. Feed it group by group.
class PolychordValence {
public:
    explicit PolychordValence(ValenceRule rule) : rule_(rule) {}
    void begin_group(int new_valence, bool new_boundary);
    void add_vertex(int valence, bool boundary);
    void end_group();
    double value() const;  // 0 when there is no group
    double worst() const { return groups_ ? worst_ : 0.0; }  // the max term alone
private:
    ValenceRule rule_;
    int new_dev_ = 0;
    double worst_ = -1e300, group_sum_ = 0, mean_sum_ = 0;
    uint32_t group_n_ = 0, groups_ = 0;
};

// E from its three terms.
double combine(const PriorityWeights& w, const PriorityTerms& t);

}  // namespace qlod
