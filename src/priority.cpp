// SPDX-License-Identifier: MIT
// The QMS priority terms; see priority.h for the definitions and the normalisation.
#include "priority.h"

#include <array>
#include <cmath>

namespace qlod {

bool PriorityWeights::normalize() {
    if (alpha_q < 0 || alpha_d < 0 || alpha_v < 0) return false;
    const double s = alpha_q + alpha_d + alpha_v;
    if (s <= 0) {
        *this = PriorityWeights{};
        return true;
    }
    alpha_q /= s;
    alpha_d /= s;
    alpha_v /= s;
    return true;
}

double quad_valence_term(int na, int nb, int nc, int nd, bool ba, bool bb, bool bc, bool bd, ValenceRule rule) {
    const bool bv = ba || bc;
    const int dv = valence_deviation(na + nc - 2, bv);
    return valence_charge(valence_deviation(na, ba), dv, rule) + valence_charge(valence_deviation(nc, bc), dv, rule) +
           valence_charge(valence_deviation(nb, bb), valence_deviation(nb - 1, bb), rule) +
           valence_charge(valence_deviation(nd, bd), valence_deviation(nd - 1, bd), rule);
}

void PolychordValence::begin_group(int new_valence, bool new_boundary) {
    new_dev_ = valence_deviation(new_valence, new_boundary);
    group_sum_ = 0;
    group_n_ = 0;
}

void PolychordValence::add_vertex(int valence, bool boundary) {
    const double t = valence_charge(valence_deviation(valence, boundary), new_dev_, rule_);
    if (t > worst_) worst_ = t;
    group_sum_ += t;
    ++group_n_;
}

void PolychordValence::end_group() {
    if (group_n_ == 0) return;
    mean_sum_ += group_sum_ / group_n_;
    ++groups_;
}

double PolychordValence::value() const {
    if (groups_ == 0) return 0;
    return worst_ + mean_sum_ / groups_;
}

namespace {

// 1 - e^-x: a table for the integer values E_v of quad collapses takes, a short series for the small
// geometric terms, exp otherwise (same values to ~1e-12; only speed differs).
double one_minus_exp(double x) {
    static const auto table = [] {
        std::array<double, 41> t{};
        for (int i = 0; i < 41; ++i) t[i] = 1 - std::exp(-double(i - 8));
        return t;
    }();
    if (x >= -8 && x <= 32 && x == std::floor(x)) return table[size_t(int(x) + 8)];
    if (x >= 0 && x < 1e-3) return x * (1 - x * (0.5 - x * (1.0 / 6 - x * (1.0 / 24))));
    return -std::expm1(-x);
}

}  // namespace

double combine(const PriorityWeights& w, const PriorityTerms& t) {
    // A zero weight skips its term: the same sum, one exponential fewer.
    double e = w.alpha_v * one_minus_exp(t.ev);
    if (w.alpha_q != 0) e += w.alpha_q * one_minus_exp(t.eq);
    if (w.alpha_d != 0) e += w.alpha_d * one_minus_exp(t.ed);
    return e;
}

}  // namespace qlod
