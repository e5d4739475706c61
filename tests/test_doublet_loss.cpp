// SPDX-License-Identifier: MIT
// doublet_loss(): the distance a quad collapse's doublet deletes, on a three-quad star drawn in code
// (exact value), and the cases with no doublet (valence 4, boundary corner), which must give 0; the
// closest point on a triangle in each of its Voronoi regions.
#include <array>
#include <cmath>

#include <catch2/catch.hpp>

#include "closest_point.h"
#include "doublet_loss.h"
#include "fixtures.h"
#include "simplify.h"
#include "validate.h"

using namespace qlod;

namespace {

// An interior vertex b = 0 of valence 3 raised h above the plane z = 0 of the others: neighbours a = 1
// (90 degrees), c = 2 (210), e = 3 (330) at radius 1, the far corners d = 4 (150), p = 5 (270), q = 6
// (30) at radius 1.4. Quads (b, a, d, c), (b, c, p, e), (b, e, q, a), counter-clockwise seen from +z.
void make_star(QuadStore& s, float h) {
    auto at = [](double deg, double r) {
        const double t = deg * M_PI / 180;
        return Vec3f{float(r * std::cos(t)), float(r * std::sin(t)), 0.0f};
    };
    make_store(s, {{0, 0, h}, at(90, 1), at(210, 1), at(330, 1), at(150, 1.4), at(270, 1.4), at(30, 1.4)},
               {{0, 1, 4, 2}, {0, 2, 5, 3}, {0, 3, 6, 1}});
}

}  // namespace

TEST_CASE("doublet loss: the deleted vertex's distance to the quad that replaces it", "[doublet_loss]") {
    QuadStore s;
    make_star(s, 0.25f);
    REQUIRE(validate(s));
    REQUIRE(s.valence(0) == 3);
    REQUIRE_FALSE(s.is_boundary_vertex(0));
    // Quad 0 = (b, a, d, c) collapsed along a-c (corners 1 and 3) at their midpoint: b's doublet goes and
    // (v~, p, e, q) is left in z = 0, with b's foot (0, 0) inside it: the loss is b's height.
    const Vec3d mid = (to_d(s.v_pos[1]) + to_d(s.v_pos[2])) * 0.5;
    CHECK(doublet_loss(s, 0, 0, mid) == Approx(0.25).margin(1e-7));
    QuadStore flat;
    make_star(flat, 0.0f);
    CHECK(doublet_loss(flat, 0, 0, mid) == Approx(0.0).margin(1e-7));
    // No doublet: a corner on the boundary (a = corner 1), and an interior vertex of valence 4.
    CHECK(doublet_loss(s, 0, 1, to_d(s.v_pos[0])) == 0.0);
    QuadStore g;
    make_grid(g, 2, 2);  // 3 x 3 vertices, the centre 4 of valence 4 is a corner of every quad
    uint32_t f = 0, k = 0;
    for (uint32_t h = 0; h < 16; ++h)
        if (g.he_vert[h] == 4) f = h / 4, k = h & 3;
    g.v_pos[4].z = 1;  // raised, but removing nothing
    REQUIRE(g.valence(4) == 4);
    CHECK(doublet_loss(g, f, k, to_d(g.v_pos[g.he_vert[4 * f + ((k + 1) & 3)]])) == 0.0);
}

TEST_CASE("doublet loss: the default E_q floor", "[doublet_loss]") {
    const SimplifySettings def;
    CHECK(def.doublet_loss == 0.8);
}

TEST_CASE("closest point on a triangle, region by region", "[doublet_loss]") {
    const Vec3d a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
    auto same = [](Vec3d x, Vec3d y) { return norm(x - y) < 1e-15; };
    CHECK(same(closest_on_triangle({0.25, 0.25, 2}, a, b, c), {0.25, 0.25, 0}));  // face
    CHECK(same(closest_on_triangle({-1, -1, 0}, a, b, c), a));                     // vertex regions
    CHECK(same(closest_on_triangle({2, -0.5, 0}, a, b, c), b));
    CHECK(same(closest_on_triangle({-0.5, 3, 1}, a, b, c), c));
    CHECK(same(closest_on_triangle({0.5, -1, 0}, a, b, c), {0.5, 0, 0}));  // edge ab
    CHECK(same(closest_on_triangle({-1, 0.5, 0}, a, b, c), {0, 0.5, 0}));  // edge ca
    CHECK(same(closest_on_triangle({1, 1, 0}, a, b, c), {0.5, 0.5, 0}));   // edge bc
}
