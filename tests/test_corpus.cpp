// SPDX-License-Identifier: MIT
// Every shared model loads, is split to quads when it is not quad-only, builds a store that passes
// validate(), and keeps the counts of ../shared/models/SOURCES.md.
#include "build_store.h"
#include "catmull_clark.h"
#include "mesh_io.h"
#include "support.h"
#include "validate.h"

using namespace qlod;

namespace {

struct Expected {
    const char* path;
    uint32_t vertices, faces, tris, quads;
};

// From SOURCES.md.
const Expected kModels[] = {
    {"quad/blub_quadrangulated.obj", 7106, 7104, 0, 7104},
    {"quad/spot_quadrangulated.obj", 2930, 2928, 0, 2928},
    {"quad/gear.obj", 9934, 9934, 0, 9934},
    {"quad/fandisk_quads.off", 766, 764, 0, 764},
    {"quad/bigguyhalf.off", 739, 711, 0, 711},
    {"quad/horse_quad.obj", 2400, 2398, 0, 2398},
    {"quad_dominant/sword-quad-dominant.obj", 22293, 22465, 348, 22117},
    {"quad_dominant/suzanne.obj", 507, 500, 32, 468},
    {"tri/rocker-arm.obj", 10044, 20088, 20088, 0},
    {"tri/amo_ascii.off", 90112, 180220, 180220, 0},
    {"tri/dragon_vrip_res2.ply", 100250, 202520, 202520, 0},
    {"tri/dragon_vrip.ply", 437645, 871414, 871414, 0},
};

}  // namespace

TEST_CASE("every shared model builds a valid store", "[corpus]") {
    for (const Expected& e : kModels) {
        DYNAMIC_SECTION(e.path) {
            const std::string path = test::model(e.path);
            if (path.empty()) continue;
            PolygonSoup soup;
            Status st = read_mesh(path, soup);
            INFO(st.message());
            REQUIRE(st);
            CHECK(soup.num_vertices() == e.vertices);
            REQUIRE(soup.num_faces() == e.faces);
            uint32_t tris = 0, quads = 0;
            for (size_t f = 0; f < soup.num_faces(); ++f) {
                tris += soup.face_size(f) == 3;
                quads += soup.face_size(f) == 4;
            }
            CHECK(tris == e.tris);
            CHECK(quads == e.quads);

            PolygonSoup split;
            const PolygonSoup* in = &soup;
            if (quads != soup.num_faces()) {
                REQUIRE(catmull_clark_split(soup, split));
                CHECK(split.num_faces() == soup.num_corners());
                in = &split;
            }
            QuadStore s;
            BuildReport r;
            st = build_store(*in, s, r);
            INFO(st.message());
            REQUIRE(st);
            st = validate(s);
            INFO(st.message());
            REQUIRE(st);
            CHECK(s.live_faces + r.degenerate_faces + r.duplicate_faces == in->num_faces());
            if (std::string(e.path) == "tri/dragon_vrip_res2.ply") {
                // 2534 edges shared by more than two triangles; each becomes two split-edge halves.
                CHECK(r.nonmanifold_edges == 2 * 2534);
                CHECK(r.nonmanifold_vertices > 0);
            } else if (std::string(e.path).rfind("quad/", 0) == 0) {
                CHECK(r.nonmanifold_edges == 0);
                CHECK(r.degenerate_faces == 0);
            }
        }
    }
}
