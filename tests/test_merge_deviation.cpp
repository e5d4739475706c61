// SPDX-License-Identifier: MIT
// merge_deviation(): exact values on a flat grid (a slide in the plane costs nothing, a lift costs its
// height) and on a thin sheet's rim (a slide inwards, which no quadric of the two sides sees).
#include <cmath>

#include "fixtures.h"
#include "merge_deviation.h"
#include "support.h"
#include "validate.h"

using namespace qlod;

TEST_CASE("merge deviation: in-plane merge, lifted vertex, rim pulled in", "[merge_deviation]") {
    QuadStore s;
    make_grid(s, 3, 3);  // v(i, j) = 4 j + i at (i, j, 0)
    const uint32_t pair[2] = {5, 6};  // v(1,1) and v(2,1), merged at their midpoint: still the plane
    CHECK(merge_deviation(s, pair, 2, {1.5, 1, 0}) == Approx(0).margin(1e-12));
    // v(1,1) alone lifted by 0.5: its place is 0.5 from the old surface (the nearer side of the max).
    const uint32_t one[1] = {5};
    CHECK(merge_deviation(s, one, 1, {1, 1, 0.5}) == Approx(0.5));
    // Moved in the plane, the vertex stays on the new surface and the new place is on the old one.
    CHECK(merge_deviation(s, one, 1, {1.25, 1.25, 0}) == Approx(0).margin(1e-12));
    CHECK(merge_deviation(s, one, 0, {1, 1, 0.5}) == 0);

    // Two unit quads back to back along v0-v3 (a sheet of no thickness, its rim on x = 0): pulling the rim
    // vertex v0 in to (0.25, 0, 0) keeps the new place on the old surface, but leaves v0 outside the new
    // sheet, 1 / sqrt 17 from its edge 4x + y = 1 (through (0.25, 0) and (0, 1)).
    QuadStore sheet;
    make_store(sheet, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}, {{0, 1, 2, 3}, {0, 3, 4, 5}});
    REQUIRE(validate(sheet));
    const uint32_t rim[1] = {0};
    CHECK(merge_deviation(sheet, rim, 1, {0.25, 0, 0}) == Approx(1 / std::sqrt(17.0)));

    // The early-exit test agrees on both sides of each value (0.5 and 1 / sqrt 17 = 0.2425).
    CHECK(merge_deviation_exceeds(s, one, 1, {1, 1, 0.5}, 0.49));
    CHECK_FALSE(merge_deviation_exceeds(s, one, 1, {1, 1, 0.5}, 0.51));
    CHECK_FALSE(merge_deviation_exceeds(s, pair, 2, {1.5, 1, 0}, 1e-9));
    CHECK(merge_deviation_exceeds(sheet, rim, 1, {0.25, 0, 0}, 0.24));
    CHECK_FALSE(merge_deviation_exceeds(sheet, rim, 1, {0.25, 0, 0}, 0.245));
}
