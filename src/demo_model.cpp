// SPDX-License-Identifier: MIT
// The generated demo model: a bumpy torus (see demo_model.h).
//
// Method: sample the torus on a major_segments x minor_segments grid of angles (u, v), push each
// point along the tube normal by the bump function, and cut every grid cell into two triangles
// along the same diagonal. UVs live on the (major+1) x (minor+1) grid so the wrap-around is a seam.
#include "demo_model.h"

#include <cassert>
#include <cmath>

namespace qlod {

void make_bumpy_torus(PolygonSoup& out, const DemoSettings& s) {
    assert(s.major_segments >= 3 && s.minor_segments >= 3);
    const uint32_t nu = s.major_segments, nv = s.minor_segments;
    const double two_pi = 6.283185307179586476925;
    out = PolygonSoup{};

    // Vertices, (i, j) at index i * nv + j.
    out.positions.resize(size_t(nu) * nv);
    for (uint32_t i = 0; i < nu; ++i) {
        const double u = two_pi * i / nu, cu = std::cos(u), su = std::sin(u);
        for (uint32_t j = 0; j < nv; ++j) {
            const double v = two_pi * j / nv, cv = std::cos(v), sv = std::sin(v);
            const double bump = 0.7 * std::sin(s.bumps_major * u) * std::sin(s.bumps_minor * v) +
                                0.3 * std::sin(2.0 * s.bumps_major * u + s.bumps_minor * v);
            const double r = s.minor_radius * (1.0 + s.bump_height * bump);
            const double ring = s.major_radius + r * cv;
            out.positions[size_t(i) * nv + j] = to_f(Vec3d{ring * cu, ring * su, r * sv});
        }
    }
    if (s.uvs) {
        out.uvs.resize(size_t(nu + 1) * (nv + 1));
        for (uint32_t i = 0; i <= nu; ++i)
            for (uint32_t j = 0; j <= nv; ++j)
                out.uvs[size_t(i) * (nv + 1) + j] = Vec2f{float(double(i) / nu), float(double(j) / nv)};
    }

    // Two triangles per cell, (a, b, c) and (a, c, d): d/du x d/dv points out of the tube, so the
    // order a (i, j) -> b (i+1, j) -> c (i+1, j+1) is counter-clockwise seen from outside.
    out.face_start.reserve(2 * size_t(nu) * nv + 1);
    out.corner_vert.reserve(6 * size_t(nu) * nv);
    if (s.uvs) out.corner_uv.reserve(6 * size_t(nu) * nv);
    for (uint32_t i = 0; i < nu; ++i) {
        const uint32_t i1 = (i + 1) % nu;
        for (uint32_t j = 0; j < nv; ++j) {
            const uint32_t j1 = (j + 1) % nv;
            const uint32_t a = i * nv + j, b = i1 * nv + j, c = i1 * nv + j1, d = i * nv + j1;
            const uint32_t ta = i * (nv + 1) + j, tb = (i + 1) * (nv + 1) + j;
            const uint32_t tc = (i + 1) * (nv + 1) + j + 1, td = i * (nv + 1) + j + 1;
            const uint32_t t0[3] = {a, b, c}, t1[3] = {a, c, d};
            const uint32_t uv0[3] = {ta, tb, tc}, uv1[3] = {ta, tc, td};
            out.add_face(t0, 3, s.uvs ? uv0 : nullptr);
            out.add_face(t1, 3, s.uvs ? uv1 : nullptr);
        }
    }
}

}  // namespace qlod
