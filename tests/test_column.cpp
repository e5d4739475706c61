// SPDX-License-Identifier: MIT
// Column<T>: both backings (anonymous memory, mapped file): create, grow, reopen, header checks.
#include <fstream>

#include "column.h"
#include "vec.h"
#include "support.h"

using namespace qlod;

TEST_CASE("anonymous column grows and keeps its contents", "[column]") {
    Column<uint32_t> c;
    CHECK(c.empty());
    CHECK_FALSE(c.file_backed());
    for (uint32_t i = 0; i < 100000; ++i) c.push_back(i * 3);
    REQUIRE(c.size() == 100000);
    for (uint32_t i = 0; i < 100000; ++i) REQUIRE(c[i] == i * 3);
    c.resize(10);
    c.resize(20);
    CHECK(c[9] == 27);
    CHECK(c[10] == 0);  // zeroed after a shrink and regrow
    CHECK(c[19] == 0);
}

// Found in the block path (session 8): block_simplify's fan split appended a copy of an element of the same
// column (s.v_pos.push_back(s.v_pos[v])) and the growth moved the data under the reference (a segfault in
// run_block on dragon_res2_s1 in blocks of 8600). Every growth step is crossed here, both backings.
TEST_CASE("column: push_back of one of its own elements survives every growth", "[column]") {
    test::TempDir tmp("column-alias");
    for (int backing = 0; backing < 2; ++backing) {
        CAPTURE(backing);
        Column<Vec3f> c;
        if (backing == 1) {
            REQUIRE(c.create_file(tmp.file("alias.col"), 1, "v_pos"));
            c[0] = Vec3f{1.5f, -2.f, 3.25f};
        } else {
            c.push_back(Vec3f{1.5f, -2.f, 3.25f});
        }
        for (uint32_t i = 0; i < 200000; ++i) c.push_back(c[c.size() - 1]);
        REQUIRE(c.size() == 200001);
        bool same = true;
        for (size_t i = 0; i < c.size(); ++i) same = same && c[i].x == 1.5f && c[i].y == -2.f && c[i].z == 3.25f;
        CHECK(same);
    }
}

TEST_CASE("file column: create, grow, reopen", "[column]") {
    test::TempDir dir("column");
    const std::string path = dir.file("v_pos.col");
    {
        Column<Vec3f> c;
        REQUIRE(c.create_file(path, 3, "v_pos"));
        CHECK(c.file_backed());
        c[0] = {1, 2, 3};
        for (int i = 0; i < 50000; ++i) c.push_back({float(i), 0, -float(i)});
        REQUIRE(c.size() == 50003);
        REQUIRE(c.sync());
    }
    Column<Vec3f> r;
    REQUIRE(r.open_file(path, "v_pos"));
    REQUIRE(r.size() == 50003);
    CHECK(r[0].x == 1);
    CHECK(r[0].z == 3);
    CHECK(r[1].x == 0);
    CHECK(r[50002].x == 49999);
    CHECK(r[50002].z == -49999);
    r.push_back({7, 7, 7});  // a reopened column grows too
    CHECK(r.size() == 50004);
}

TEST_CASE("file column header is checked on reopen", "[column]") {
    test::TempDir dir("column-hdr");
    const std::string path = dir.file("c.col");
    {
        Column<uint32_t> c;
        REQUIRE(c.create_file(path, 8, "he_twin"));
    }
    Column<uint64_t> wrong_size;
    Status s = wrong_size.open_file(path, "he_twin");
    CHECK_FALSE(s);
    CHECK(s.message().find("element size") != std::string::npos);
    Column<uint32_t> wrong_tag;
    s = wrong_tag.open_file(path, "he_vert");
    CHECK_FALSE(s);
    CHECK(s.message().find("tag") != std::string::npos);
    {
        std::ofstream f(dir.file("junk.col"), std::ios::binary);
        f << std::string(5000, 'x');
    }
    Column<uint32_t> junk;
    s = junk.open_file(dir.file("junk.col"), nullptr);
    CHECK_FALSE(s);
    CHECK(s.message().find("magic") != std::string::npos);
    Column<uint32_t> missing;
    s = missing.open_file(dir.file("none.col"), nullptr);
    CHECK_FALSE(s);
    CHECK(s.kind() == ErrorKind::io);
}
