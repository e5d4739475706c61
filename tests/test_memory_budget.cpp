// SPDX-License-Identifier: MIT
// The memory budget: sizes in human form, the in-core working set counted from the column layouts,
// and `qlod build --memory` refusing a budget below it up front (exit 5, the minimum stated, nothing
// written) while a sufficient budget builds as usual.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "memory_budget.h"
#include "run_cli.h"
#include "support.h"

using namespace qlod;

TEST_CASE("sizes in human form", "[budget]") {
    uint64_t b = 0;
    REQUIRE(parse_size("123", b));
    CHECK(b == 123);
    REQUIRE(parse_size("64K", b));
    CHECK(b == 65536);
    REQUIRE(parse_size("512m", b));
    CHECK(b == 512ull << 20);
    REQUIRE(parse_size("2G", b));
    CHECK(b == 2ull << 30);
    REQUIRE(parse_size("2GiB", b));
    CHECK(b == 2ull << 30);
    REQUIRE(parse_size("1.5T", b));
    CHECK(b == 3ull << 39);
    REQUIRE(parse_size("10B", b));
    CHECK(b == 10);
    for (const char* bad : {"", "G", "2X", "-1G", "0", "2GG", "1.2.3M", "0.1B"}) {
        INFO(bad);
        Status s = parse_size(bad, b);
        CHECK_FALSE(s);
        CHECK(s.kind() == ErrorKind::usage);
    }
    CHECK(format_size(900) == "900B");
    CHECK(format_size(1536) == "1.5K");
    CHECK(format_size(3ull << 30) == "3.0G");
    CHECK(format_size(300ull << 20) == "300M");
}

TEST_CASE("in-core working set from the column layouts", "[budget]") {
    WorkingSetInput in;
    in.quads = 1000;
    in.vertices = 1000;
    in.ratio = 0.5;
    const WorkingSet w = in_core_working_set(in);
    CHECK(w.store == 4000 * 9 + 1000 * 17);   // he_vert + he_twin + he_flags; v_pos + v_out + v_flags
    CHECK(w.quadrics == 1000 * 40);
    CHECK(w.queues == 1000 * 4 + 500 + 1000 + 1000 + 1000);  // keys, tree, state, poly-chord heap, valence
    CHECK(w.scratch == 0);
    CHECK(w.snapshots == 2 * (1000 * 12 + 1000 * 4 + 4000 * 4));  // level 0 plus r / (1 - r) = 1 of it
    CHECK(w.process == 16u << 20);
    CHECK(w.total() == w.store + w.quadrics + w.queues + w.scratch + w.snapshots + w.process);
    in.uvs = true;
    CHECK(in_core_working_set(in).store == w.store + 16000);
    const Status s = check_memory_budget(1000, w, 1000, "m.obj");
    REQUIRE_FALSE(s);
    CHECK(s.kind() == ErrorKind::budget);
    CHECK(s.message().find("m.obj: --memory 1000B is below the minimum working set of") == 0);
    CHECK(check_memory_budget(w.total(), w, 1000, "m.obj"));
}

TEST_CASE("qlod build --memory below the minimum is refused up front", "[budget][cli]") {
    test::TempDir dir("budget");
    const std::string in = dir.file("grid.obj"), out = dir.file("out.obj");
    {
        std::ofstream f(in);
        const int n = 40;
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) f << "v " << i << ' ' << j << " 0\n";
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const int a = j * (n + 1) + i + 1;
                f << "f " << a << ' ' << a + 1 << ' ' << a + n + 2 << ' ' << a + n + 1 << '\n';
            }
    }
    test::CliResult r = test::run_qlod({"build", in, "-o", out, "--memory", "20K"});
    REQUIRE(r.exited);
    CHECK(r.code == 5);
    INFO(r.err);
    CHECK(r.err.find(in + ": --memory 20K is below the minimum working set of") != std::string::npos);
    CHECK(r.err.find("1600 quads") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(out));

    r = test::run_qlod({"build", in, "-o", out, "--memory", "nonsense"});
    CHECK(r.code == 2);
    CHECK_FALSE(std::filesystem::exists(out));

    r = test::run_qlod({"build", in, "-o", out, "--memory", "1G"});
    CHECK(r.code == 0);
    CHECK(std::filesystem::exists(out));
}
