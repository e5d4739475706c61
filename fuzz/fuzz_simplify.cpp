// SPDX-License-Identifier: MIT
// libFuzzer target: build_store + the QMS simplifier (simplify.h, lod.h) on small quad meshes made
// from the fuzz bytes, with random settings. The mesh is valid by construction as a soup: a grid,
// cylinder or torus of up to 9 x 9 quads, vertices jittered (possibly folded or coincident), some
// quads dropped or flipped; build_store cleans what that breaks. The pass runs with validate_local
// after each operation and validate() on the final store (per-level validate() is left out for speed:
// the local checks cover every change); any Status that is not ok, a level that is not all quads or an
// inconsistent soup aborts, as does a crash or sanitizer report.
//
// Bytes: [0] shape and flags, [1] [2] sizes, [3..10] settings, then per-vertex jitter (3 bytes) and
// per-quad drop/flip bits; missing bytes read as 0.
#include <cmath>
#include <cstdlib>
#include <vector>

#include <spdlog/spdlog.h>

#include "build_store.h"
#include "lod.h"
#include "mesh_io.h"
#include "validate.h"

using namespace qlod;

namespace {

struct Bytes {
    const uint8_t* p;
    size_t n, i = 0;
    uint8_t next() { return i < n ? p[i++] : 0; }
};

// The soup: vertex (i, j) of an (n + 1 - wrap_i) x (m + 1 - wrap_j) lattice; quad (i, j) its cell.
PolygonSoup make_soup(Bytes& in, uint32_t shape, uint32_t n, uint32_t m, bool drop, bool flip) {
    const bool wrap_i = shape >= 1, wrap_j = shape == 2;
    const uint32_t ni = wrap_i ? n : n + 1, nj = wrap_j ? m : m + 1;
    PolygonSoup soup;
    const double two_pi = 6.283185307179586;
    for (uint32_t j = 0; j < nj; ++j)
        for (uint32_t i = 0; i < ni; ++i) {
            const double jx = int8_t(in.next()) / 300.0, jy = int8_t(in.next()) / 300.0, jz = int8_t(in.next()) / 300.0;
            double x, y, z;
            if (shape == 0) {  // grid in the plane
                x = i, y = j, z = 0;
            } else if (shape == 1) {  // open cylinder
                const double a = two_pi * i / n;
                x = std::cos(a) * n / two_pi, y = std::sin(a) * n / two_pi, z = j;
            } else {  // torus
                const double a = two_pi * i / n, b = two_pi * j / m;
                const double R = n / two_pi + m / two_pi, r = m / two_pi;
                x = (R + r * std::cos(b)) * std::cos(a), y = (R + r * std::cos(b)) * std::sin(a), z = r * std::sin(b);
            }
            soup.positions.push_back({float(x + jx), float(y + jy), float(z + jz)});
        }
    uint8_t bits = 0;
    for (uint32_t j = 0; j < m; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            const uint32_t k = j * n + i;
            if (k % 4 == 0) bits = in.next();
            const uint8_t b = uint8_t(bits >> (2 * (k % 4)));
            if (drop && (b & 1)) continue;
            auto v = [&](uint32_t a, uint32_t c) { return (c % nj) * ni + a % ni; };
            uint32_t q[4] = {v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)};
            if (flip && (b & 2)) std::swap(q[1], q[3]);
            soup.add_face(q, 4);
        }
    return soup;
}

SimplifySettings make_settings(Bytes& in) {
    SimplifySettings s;
    const uint8_t t = in.next();
    if (t & 1) {
        for (int k = 0; k < 1 + (t >> 1) % 3; ++k) s.target_quads.push_back(in.next() % 90);
    } else {
        s.target_ratio = 0.05 + 0.9 * in.next() / 255.0;
        s.levels = 1 + in.next() % 5;
    }
    s.weights.alpha_q = in.next() / 255.0;
    s.weights.alpha_d = in.next() / 255.0;
    s.weights.alpha_v = in.next() / 255.0;
    const uint8_t f = in.next();
    s.weights.rule = (f & 1) ? ValenceRule::signed_change : ValenceRule::paper;
    s.placement = (f & 2) ? Placement::midpoint : Placement::quadric;
    s.polychords = !(f & 4);
    s.quad_collapses = !(f & 8);
    if (f & 16) s.max_error = in.next() / 1024.0;
    if (f & 32) s.error_gate = 0;
    if (f & 64) s.polychord_max_worst = in.next() / 64.0;
    if (f & 128) s.polychord_max_priority = in.next() / 255.0;
    s.check_each_op = true;
    return s;
}

}  // namespace

// The library's info lines (cleaning counts, level summaries) would be most of the run's time.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
    spdlog::set_level(spdlog::level::err);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    Bytes in{data, size};
    const uint8_t head = in.next();
    const uint32_t shape = (head & 3) % 3;
    const uint32_t lo = shape == 0 ? 1 : 3;
    const uint32_t n = lo + in.next() % (10 - lo), m = (shape == 2 ? 3 : 1) + in.next() % (shape == 2 ? 7 : 9);
    SimplifySettings settings = make_settings(in);
    if (!settings.weights.normalize()) std::abort();
    const PolygonSoup soup = make_soup(in, shape, n, m, head & 4, head & 8);

    QuadStore store;
    if (!store.init()) std::abort();
    BuildReport report;
    const Status built = build_store(soup, store, report);
    if (!built) {
        // Only an empty result (everything dropped or degenerate) may be refused, and as bad input.
        if (built.kind() != ErrorKind::bad_input) std::abort();
        return 0;
    }
    if (!validate(store)) std::abort();

    LodChain chain;
    const Status st = build_lod_chain(store, settings, chain);
    if (!st) std::abort();
    if (!validate(store)) std::abort();
    for (const LodLevel& level : chain.levels) {
        if (!check_soup(level.mesh, "level")) std::abort();
        for (size_t f = 0; f < level.mesh.num_faces(); ++f)
            if (level.mesh.face_size(f) != 4) std::abort();
    }
    return 0;
}
