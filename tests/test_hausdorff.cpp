// SPDX-License-Identifier: MIT
// hausdorff(): identical meshes, a square and its copy shifted along the normal, a sphere and a scaled
// copy (exact at the vertices), an asymmetric pair (and where its maximum lies), the BVH against brute
// force, determinism.
#include <cmath>
#include <random>
#include <vector>

#include <tbb/global_control.h>

#include "hausdorff.h"
#include "support.h"

using namespace qlod;

namespace {

PolygonSoup make_soup(const std::vector<Vec3f>& pos, const std::vector<std::vector<uint32_t>>& faces) {
    PolygonSoup s;
    for (Vec3f p : pos) s.positions.push_back(p);
    for (const auto& f : faces) s.add_face(f.data(), uint32_t(f.size()));
    return s;
}

// Latitude-longitude quad sphere (triangles at the poles) of the given radius.
PolygonSoup uv_sphere(uint32_t rings, uint32_t segs, double radius) {
    std::vector<Vec3f> pos;
    std::vector<std::vector<uint32_t>> faces;
    pos.push_back({0, 0, float(radius)});
    for (uint32_t i = 1; i < rings; ++i)
        for (uint32_t j = 0; j < segs; ++j) {
            const double t = M_PI * i / rings, p = 2 * M_PI * j / segs;
            pos.push_back({float(radius * std::sin(t) * std::cos(p)), float(radius * std::sin(t) * std::sin(p)),
                           float(radius * std::cos(t))});
        }
    pos.push_back({0, 0, float(-radius)});
    const uint32_t south = uint32_t(pos.size() - 1);
    auto id = [&](uint32_t i, uint32_t j) { return 1 + (i - 1) * segs + j % segs; };
    for (uint32_t j = 0; j < segs; ++j) faces.push_back({0, id(1, j), id(1, j + 1)});
    for (uint32_t i = 1; i + 1 < rings; ++i)
        for (uint32_t j = 0; j < segs; ++j) faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    for (uint32_t j = 0; j < segs; ++j) faces.push_back({id(rings - 1, j), south, id(rings - 1, j + 1)});
    return make_soup(pos, faces);
}

PolygonSoup scaled(const PolygonSoup& m, float s) {
    PolygonSoup out;
    for (Vec3f p : m.positions) out.positions.push_back({p.x * s, p.y * s, p.z * s});
    for (size_t f = 0; f < m.num_faces(); ++f) out.add_face(m.face(f), m.face_size(f));
    return out;
}

// Point-triangle distance by another route than the library's: the plane when the projection is
// inside (barycentric signs), else the nearest of the three sides.
double brute_point_triangle(Vec3d p, Vec3d a, Vec3d b, Vec3d c) {
    auto seg = [&](Vec3d s, Vec3d t) {
        const Vec3d st = t - s;
        const double u = std::max(0.0, std::min(1.0, dot(p - s, st) / dot(st, st)));
        return norm(s + st * u - p);
    };
    const Vec3d n = cross(b - a, c - a);
    const double nn = dot(n, n);
    const Vec3d q = p - n * (dot(p - a, n) / nn);
    const bool inside = dot(cross(b - a, q - a), n) >= 0 && dot(cross(c - b, q - b), n) >= 0 &&
                        dot(cross(a - c, q - c), n) >= 0;
    if (inside) return norm(p - q);
    return std::min(seg(a, b), std::min(seg(b, c), seg(c, a)));
}

}  // namespace

TEST_CASE("identical meshes: distance 0", "[hausdorff]") {
    PolygonSoup a = uv_sphere(12, 16, 1.0), b = uv_sphere(12, 16, 1.0);
    HausdorffSettings hs;
    hs.face_samples = 20000;
    HausdorffResult r = hausdorff(a, b, hs);
    CHECK(r.max < 1e-12);
    CHECK(r.mean < 1e-12);
    CHECK(r.a_samples == a.num_vertices() + 20000);
    CHECK(r.b_samples == b.num_vertices() + 20000);
    CHECK(r.diagonal == Approx(2 * std::sqrt(3.0)).epsilon(1e-6));
}

TEST_CASE("unit square vs the same square shifted 0.1 along its normal: exactly 0.1", "[hausdorff]") {
    PolygonSoup a = make_soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2, 3}});
    PolygonSoup b = make_soup({{0, 0, 0.1f}, {1, 0, 0.1f}, {1, 1, 0.1f}, {0, 1, 0.1f}}, {{0, 1, 2, 3}});
    HausdorffSettings hs;
    hs.face_samples = 1000;
    HausdorffResult r = hausdorff(a, b, hs);
    const double d = double(0.1f);  // the shift as stored in float positions
    CHECK(r.max == Approx(d).epsilon(1e-12));
    CHECK(r.mean == Approx(d).epsilon(1e-12));
    CHECK(r.a_to_b_max == Approx(d).epsilon(1e-12));
    CHECK(r.a_to_b_where.z == 0.0);  // on a, the first mesh
    CHECK(r.b_to_a_where.z == Approx(d).epsilon(1e-12));
    CHECK(r.b_to_a_mean == Approx(d).epsilon(1e-12));
    CHECK(r.max_rel == Approx(d / std::sqrt(2.0)).epsilon(1e-12));
    CHECK(r.a_samples == 1004);
}

TEST_CASE("sphere vs a copy scaled by 1.1: 0.1 at the outer vertices", "[hausdorff]") {
    // The inner mesh is convex and inscribed in the unit sphere, so the outer vertex 1.1 v has v as
    // its nearest point: b_to_a = 0.1 exactly there and less elsewhere. From the inner mesh every point
    // is within 0.1 of the outer one (its face planes are 0.1 h further out, h <= 1).
    PolygonSoup a = uv_sphere(24, 32, 1.0), b = scaled(a, 1.1f);
    HausdorffSettings hs;
    hs.face_samples = 50000;
    HausdorffResult r = hausdorff(a, b, hs);
    CHECK(r.b_to_a_max == Approx(0.1).epsilon(1e-5));
    CHECK(r.max == Approx(0.1).epsilon(1e-5));
    CHECK(r.a_to_b_max < 0.1);
    CHECK(r.a_to_b_max > 0.098);  // h is close to 1 for a fine sphere
    CHECK(r.a_to_b_mean > 0.095);
    CHECK(r.b_to_a_mean < 0.1);
    CHECK(r.b_to_a_mean > 0.095);
    CHECK(r.diagonal == Approx(2 * std::sqrt(3.0)).epsilon(1e-6));
    CHECK(r.max_rel == Approx(0.1 / (2 * std::sqrt(3.0))).epsilon(1e-5));
}

TEST_CASE("asymmetric pair: a square inside a larger rectangle", "[hausdorff]") {
    // a = [0,1]^2, b = [0,2]x[0,1] as two unit squares: a_to_b = 0; b_to_a is 1 at x = 2, and over b's
    // area its mean is 0.25 (half the area at 0, half uniform in [0, 1]).
    PolygonSoup a = make_soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2, 3}});
    PolygonSoup b = make_soup({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}}, {{0, 1, 4, 3}, {1, 2, 5, 4}});
    HausdorffSettings hs;
    hs.face_samples = 100000;
    HausdorffResult r = hausdorff(a, b, hs);
    CHECK(r.a_to_b_max < 1e-12);
    CHECK(r.b_to_a_max == Approx(1.0).epsilon(1e-12));
    CHECK(r.max == Approx(1.0).epsilon(1e-12));
    CHECK(r.b_to_a_mean == Approx(0.25).margin(0.002));
    // Where the maximum was measured: b's vertex (2, 0, 0), the first of the two at distance 1 in the
    // sample order (vertices first, by index); a_to_b's maximum is 0 everywhere, so no point is kept.
    CHECK(r.b_to_a_where.x == 2.0);
    CHECK(r.b_to_a_where.y == 0.0);
    CHECK(r.b_to_a_where.z == 0.0);
    // Swapping the arguments swaps the sides; the relative figures then use b's diagonal.
    HausdorffResult s = hausdorff(b, a, hs);
    CHECK(s.a_to_b_max == r.b_to_a_max);
    CHECK(s.b_to_a_max == r.a_to_b_max);
    CHECK(s.max_rel == Approx(1.0 / std::sqrt(5.0)).epsilon(1e-9));
}

TEST_CASE("BVH nearest distance equals brute force", "[hausdorff]") {
    // b: a noisy sphere of ~2000 triangles; a: tiny triangles scattered inside and around it, so that
    // a_to_b_max with vertex samples only is the max over a's vertices of the brute-force distance.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    PolygonSoup b = uv_sphere(24, 40, 1.0);
    for (auto& p : b.positions) {
        const float k = float(1 + 0.2 * u(rng));
        p = {p.x * k, p.y * k, p.z * k};
    }
    PolygonSoup a;
    for (uint32_t i = 0; i < 300; ++i) {
        const Vec3f c{float(1.5 * u(rng)), float(1.5 * u(rng)), float(1.5 * u(rng))};
        a.positions.push_back(c);
        a.positions.push_back({c.x + 1e-3f, c.y, c.z});
        a.positions.push_back({c.x, c.y + 1e-3f, c.z});
        const uint32_t f[3] = {3 * i, 3 * i + 1, 3 * i + 2};
        a.add_face(f, 3);
    }
    // Triangles of b, fanned like the library does.
    std::vector<std::array<Vec3d, 3>> tris;
    for (size_t f = 0; f < b.num_faces(); ++f)
        for (uint32_t k = 1; k + 1 < b.face_size(f); ++k)
            tris.push_back({to_d(b.positions[b.face(f)[0]]), to_d(b.positions[b.face(f)[k]]), to_d(b.positions[b.face(f)[k + 1]])});
    double want_max = 0, want_sum = 0;
    for (const Vec3f& p : a.positions) {
        double d = 1e300;
        for (const auto& t : tris) d = std::min(d, brute_point_triangle(to_d(p), t[0], t[1], t[2]));
        want_max = std::max(want_max, d);
        want_sum += d;
    }
    HausdorffSettings hs;
    hs.face_samples = 0;
    HausdorffResult r = hausdorff(a, b, hs);
    REQUIRE(r.a_samples == 900);
    CHECK(r.a_to_b_max == Approx(want_max).epsilon(1e-9));
    CHECK(r.a_to_b_mean == Approx(want_sum / 900).epsilon(1e-9));
}

TEST_CASE("hausdorff is identical with one thread and with many", "[hausdorff]") {
    PolygonSoup a = uv_sphere(40, 60, 1.0), b = uv_sphere(31, 47, 1.05);
    HausdorffSettings hs;
    hs.face_samples = 50000;
    hs.quantile = 0.99;
    HausdorffResult many = hausdorff(a, b, hs), one;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        one = hausdorff(a, b, hs);
    }
    CHECK(one.max == many.max);
    CHECK(one.mean == many.mean);
    CHECK(one.a_to_b_mean == many.a_to_b_mean);
    CHECK(one.b_to_a_mean == many.b_to_a_mean);
    CHECK(one.quantile == many.quantile);
    CHECK(one.quantile > 0);
}

TEST_CASE("HausdorffReference: one prepared mesh against several equals hausdorff() for each", "[hausdorff]") {
    const PolygonSoup a = uv_sphere(40, 60, 1.0);
    const PolygonSoup b0 = uv_sphere(31, 47, 1.05), b1 = uv_sphere(12, 20, 0.9),
                      b3 = make_soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, {{0, 1, 2}}), empty;
    const PolygonSoup* others[] = {&b0, &b1, &a, &b3, &empty};
    HausdorffSettings hs;
    hs.face_samples = 20000;
    hs.quantile = 0.99;
    const HausdorffReference reference(a);
    for (const PolygonSoup* pb : others) {
        const PolygonSoup& b = *pb;
        const HausdorffResult want = hausdorff(a, b, hs), got = reference.measure(b, hs);
        CHECK(got.max == want.max);
        CHECK(got.mean == want.mean);
        CHECK(got.a_to_b_max == want.a_to_b_max);
        CHECK(got.b_to_a_max == want.b_to_a_max);
        CHECK(got.a_to_b_mean == want.a_to_b_mean);
        CHECK(got.b_to_a_mean == want.b_to_a_mean);
        CHECK(got.quantile == want.quantile);
        CHECK(got.a_samples == want.a_samples);
        CHECK(got.b_samples == want.b_samples);
        CHECK(got.diagonal == want.diagonal);
        CHECK(got.a_to_b_where.x == want.a_to_b_where.x);
        CHECK(got.b_to_a_where.y == want.b_to_a_where.y);
    }
    // Not a constant: the sphere against its own copy is 0, against the larger sphere about 0.05.
    CHECK(reference.measure(a, hs).max < 1e-6);
    CHECK(reference.measure(b0, hs).max == Approx(0.05).margin(0.01));
}

TEST_CASE("a mesh without faces is infinitely far", "[hausdorff]") {
    PolygonSoup a = make_soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, {{0, 1, 2}}), empty;
    HausdorffSettings hs;
    hs.face_samples = 100;
    HausdorffResult r = hausdorff(a, empty, hs);
    CHECK(std::isinf(r.a_to_b_max));
    CHECK(r.b_samples == 0);
    HausdorffResult e = hausdorff(empty, empty);
    CHECK(e.max == 0);
}

TEST_CASE("quantile of the sample distances: a square inside a larger rectangle", "[hausdorff]") {
    // b_to_a over b = [0,2]x[0,1]: half of b's area at distance 0, half uniform in [0, 1], so a share q of
    // it is within 2 q - 1 (q >= 1/2); a_to_b is 0 everywhere. The maximum is 1 whatever the share.
    PolygonSoup a = make_soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2, 3}});
    PolygonSoup b = make_soup({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}}, {{0, 1, 4, 3}, {1, 2, 5, 4}});
    HausdorffSettings hs;
    hs.face_samples = 100000;
    for (double q : {0.6, 0.9, 0.999}) {
        hs.quantile = q;
        HausdorffResult r = hausdorff(a, b, hs);
        CHECK(r.b_to_a_quantile == Approx(2 * q - 1).margin(0.002));
        CHECK(r.a_to_b_quantile < 1e-12);
        CHECK(r.quantile == r.b_to_a_quantile);
        CHECK(r.quantile_rel == Approx(r.quantile / std::sqrt(2.0)).epsilon(1e-12));
        CHECK(r.max == Approx(1.0).epsilon(1e-12));  // unchanged by the quantile
        CHECK(r.b_samples == 100006);
    }
    hs.quantile = 0;  // not asked: not computed
    HausdorffResult r = hausdorff(a, b, hs);
    CHECK(r.quantile == 0);
    CHECK(r.b_to_a_quantile == 0);
}

TEST_CASE("quad_cut: a bent quad against its own rotation, split from the first corner or along the shorter diagonal", "[hausdorff]") {
    // Corners (-1, 0, 0), (0, -0.5, 0.5), (1, 0, 0), (0, 0.5, 0.5): the diagonal 1-3 (length 1) is shorter
    // than 0-2 (length 2). Listed from corner 1, the fan of `a` splits along 1-3 (a ridge at z = 0.5), the
    // fan of `b` along 0-2 (a valley at z = 0): the valley's middle (0, 0, 0) is 0.5 / sqrt(1.25) from the
    // ridge's triangle (1, 2, 3) (its plane 0.5 (x - 1) + z = 0), the farthest apart the two surfaces are.
    // Split along the shorter diagonal, both are the same two triangles.
    const std::vector<Vec3f> c = {{-1, 0, 0}, {0, -0.5f, 0.5f}, {1, 0, 0}, {0, 0.5f, 0.5f}};
    const PolygonSoup a = make_soup(c, {{1, 2, 3, 0}});
    const PolygonSoup b = make_soup(c, {{0, 1, 2, 3}});
    HausdorffSettings hs;
    hs.face_samples = 20000;
    const HausdorffResult fan = hausdorff(a, b, hs);
    CHECK(fan.max <= 0.5 / std::sqrt(1.25) + 1e-9);
    CHECK(fan.max > 0.44);  // the samples come within 0.002 of the valley's middle
    hs.quad_cut = HausdorffSettings::QuadCut::shorter_diagonal;
    const HausdorffResult cut = hausdorff(a, b, hs);
    CHECK(cut.max < 1e-6);
    // The prepared reference cuts its own mesh as it is told, the measured one by the settings.
    const HausdorffReference ref(a, HausdorffSettings::QuadCut::shorter_diagonal);
    CHECK(ref.measure(b, hs).max < 1e-6);
    hs.quad_cut = HausdorffSettings::QuadCut::fan;
    CHECK(ref.measure(b, hs).max > 0.44);
}
