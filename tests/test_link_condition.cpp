// SPDX-License-Identifier: MIT
// The link condition rules one by one: the diagonal rule of the quad collapse, and the group rule of the
// poly-chord collapse on groups written by hand (no quad removed: a plain merge of the group's vertices).
#include <vector>

#include <catch2/catch.hpp>

#include "fixtures.h"
#include "link_condition.h"
#include "polychord_collapse.h"

using namespace qlod;

namespace {

// A "chord" that removes nothing and merges the given vertices into one group.
PolyChord merge_only(const std::vector<uint32_t>& group) {
    PolyChord c;
    c.group_vert = group;
    c.group_start = {0, uint32_t(group.size())};
    return c;
}

Reject group_rule(const QuadStore& s, const PolyChord& c, OpScratch& sc) {
    const ChordMarks m = mark_polychord(s, c, sc);
    sc.d.clear();
    return link_condition_groups(s, c, m, sc);
}

}  // namespace

TEST_CASE("link condition: quad diagonal", "[link_condition]") {
    QuadStore s;
    OpScratch sc;
    SECTION("a grid quad passes, both diagonals") {
        make_grid(s, 3, 3);
        CHECK(link_condition_diagonal(s, 4, 0, sc) == Reject::none);
        CHECK(link_condition_diagonal(s, 4, 1, sc) == Reject::none);
    }
    SECTION("a common neighbour besides b and d") {
        make_doublet_cascade(s);
        // Quad 0 = (v, x, w, y) = (0, 1, 2, 3), diagonal x-y: both are joined to z = 4.
        CHECK(link_condition_diagonal(s, 0, 1, sc) == Reject::link_condition);
        // Diagonal v-w: their common neighbours are x and y = b and d only.
        CHECK(link_condition_diagonal(s, 0, 0, sc) == Reject::none);
    }
    SECTION("another quad holding both a and c") {
        make_store(s, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2, 3}, {3, 2, 1, 0}});
        CHECK(link_condition_diagonal(s, 0, 0, sc) == Reject::link_condition);
    }
    SECTION("a third common neighbour") {
        // The 3-quad sphere: in quad 1 = (2, 4, 0, 1), corners 2 and 0 have a third common neighbour, 3.
        make_store(s, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.5f, 1}},
                   {{0, 3, 2, 1}, {2, 4, 0, 1}, {3, 0, 4, 2}});
        CHECK(link_condition_diagonal(s, 1, 0, sc) == Reject::link_condition);
    }
}

TEST_CASE("link condition: group rule", "[link_condition]") {
    QuadStore s;
    make_grid(s, 4, 4);
    OpScratch sc;
    // v(i,j) = 5j + i.
    SECTION("two far vertices would pinch (two fans)") {
        CHECK(group_rule(s, merge_only({6, 18}), sc) == Reject::link_condition);
    }
    SECTION("diagonal corners of a surviving quad") {
        CHECK(group_rule(s, merge_only({6, 12}), sc) == Reject::link_condition);
    }
    SECTION("the two ends of a surviving edge") {
        CHECK(group_rule(s, merge_only({6, 7}), sc) == Reject::link_condition);
    }
    SECTION("two vertices with a common neighbour") {
        CHECK(group_rule(s, merge_only({6, 8}), sc) == Reject::link_condition);
    }
    SECTION("a single vertex is its own fan") {
        CHECK(group_rule(s, merge_only({12}), sc) == Reject::none);
        CHECK(group_rule(s, merge_only({0}), sc) == Reject::none);
    }
    SECTION("a real chord: the rule sees the new twins") {
        PolyChord c;
        REQUIRE(trace_polychord(s, 4 * 5 + 1, c, sc));
        CHECK(group_rule(s, c, sc) == Reject::none);
        CHECK(sc.d.size() == 3 * 4 + 2 * 2);  // fans: 3 interior groups of 4 quads, 2 border groups of 2
    }
}

TEST_CASE("link condition: chord marks", "[link_condition]") {
    QuadStore s;
    make_self_intersecting_torus(s);
    OpScratch sc;
    PolyChord c;
    REQUIRE(trace_polychord(s, 4 * 10 + 1, c, sc));
    const ChordMarks m = mark_polychord(s, c, sc);
    CHECK(sc.f_mark[10] == m.face_stamp);
    CHECK(sc.f_val[10] == 2);  // crossed twice
    CHECK(sc.v_mark[10] == m.vertex_stamp);
    CHECK(sc.v_val[10] == sc.v_val[17]);  // v(4,1) and v(5,2): the crossing quad's diagonal, one group
    // Quad (4,0) = 4 lies on column 4 of the chord; quad (0,0) = 0 on no row or column of it.
    CHECK(sc.f_mark[4] == m.face_stamp);
    CHECK(sc.f_mark[0] != m.face_stamp);
}
