// SPDX-License-Identifier: MIT
// Small plain vectors for columns (trivially copyable, no padding) and the arithmetic the
// algorithms need. Heavy linear algebra uses Eigen; these stay POD so they can live in mapped files.
#pragma once

#include <cmath>

namespace qlod {

struct Vec2f {
    float x, y;
};

struct Vec3f {
    float x, y, z;
};

struct Vec3d {
    double x, y, z;
};

inline Vec3d to_d(Vec3f a) { return {a.x, a.y, a.z}; }
inline Vec3f to_f(Vec3d a) { return {float(a.x), float(a.y), float(a.z)}; }
// Squared distance in float: the glTF writer's quad diagonal rule (gltf_level_mesh.h) and the measures
// of the surface it writes (hausdorff.h) use this one expression, so they pick the same diagonal.
inline float dist2(Vec3f a, Vec3f b) {
    const float x = a.x - b.x, y = a.y - b.y, z = a.z - b.z;
    return x * x + y * y + z * z;
}
// That rule for a quad of corners p0 .. p3: split along 1-3 only when 1-3 is strictly shorter than 0-2, so
// a square splits from its first corner. Every triangulation of a level uses it (soup.h splits_along_13;
// the streamed levels of formats/gltf_store_level.cpp).
inline bool splits_along_13(Vec3f p0, Vec3f p1, Vec3f p2, Vec3f p3) { return dist2(p1, p3) < dist2(p0, p2); }

inline Vec3d operator+(Vec3d a, Vec3d b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3d operator-(Vec3d a, Vec3d b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3d operator*(Vec3d a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline Vec3d operator*(double s, Vec3d a) { return {a.x * s, a.y * s, a.z * s}; }
inline Vec3d& operator+=(Vec3d& a, Vec3d b) { a.x += b.x; a.y += b.y; a.z += b.z; return a; }
inline double dot(Vec3d a, Vec3d b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3d cross(Vec3d a, Vec3d b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(Vec3d a) { return std::sqrt(dot(a, a)); }
inline Vec3d normalized(Vec3d a) {
    double n = norm(a);
    return n > 0 ? a * (1.0 / n) : Vec3d{0, 0, 0};
}

inline Vec2f operator+(Vec2f a, Vec2f b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2f operator-(Vec2f a, Vec2f b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2f operator*(Vec2f a, float s) { return {a.x * s, a.y * s}; }

}  // namespace qlod
