// SPDX-License-Identifier: MIT
// read_mesh / write_mesh: dispatch by extension, and the soup check every writer runs first.
// See mesh_io.h.
#include "mesh_io.h"

#include <cerrno>
#include <cstring>
#include <sys/stat.h>

#include "obj.h"
#include "off.h"
#include "ply.h"

#if __has_include("gltf.h")
#include "gltf.h"
#define QLOD_HAVE_GLTF 1
#endif

namespace qlod {

std::string mesh_extension(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    const size_t dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string ext = path.substr(dot);
    for (char& c : ext)
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    return ext;
}

Status read_mesh(const std::string& path, PolygonSoup& out, const ReadSettings& settings) {
    out = PolygonSoup();
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return Status::io(path + ": cannot open: " + std::strerror(errno));
    if (S_ISDIR(st.st_mode)) return Status::io(path + ": is a directory, not a mesh file");
    const std::string ext = mesh_extension(path);
    Status s;
    if (ext == ".obj") {
        s = read_obj(path, out, settings);
    } else if (ext == ".ply") {
        s = read_ply(path, out, settings);
    } else if (ext == ".off") {
        s = read_off(path, out, settings);
    } else if (ext == ".gltf" || ext == ".glb") {
#ifdef QLOD_HAVE_GLTF
        if (st.st_size == 0) return Status::bad_input(path + ": byte 0: file is empty");
        s = read_gltf(path, out);
#else
        return Status::bad_input(path + ": glTF input is not built into this qlod");
#endif
    } else {
        return Status::bad_input(path + ": unknown mesh file extension '" + ext +
                                 "' (expected .obj, .ply, .off, .gltf or .glb)");
    }
    if (!s) {
        out = PolygonSoup();
        return s;
    }
    if (out.num_faces() == 0 && !settings.allow_no_faces) {
        out = PolygonSoup();
        return Status::bad_input(path + ": the file holds no faces (" + std::to_string(st.st_size) + " bytes read)");
    }
    return Status::ok();
}

Status write_mesh(const std::string& path, const PolygonSoup& soup) {
    const std::string ext = mesh_extension(path);
    if (ext == ".obj") return write_obj(path, soup);
    if (ext == ".ply") return write_ply(path, soup);
    return Status::error(ErrorKind::usage, path + ": cannot write meshes with extension '" + ext + "' (use .obj or .ply)");
}

Status check_soup(const PolygonSoup& s, const std::string& path) {
    auto bad = [&](const std::string& what) { return Status::error(ErrorKind::internal, path + ": cannot write: " + what); };
    const size_t nf = s.num_faces(), nc = s.num_corners(), nv = s.num_vertices();
    if (nf == 0 && nc != 0) return bad(std::to_string(nc) + " corners but no face offsets");
    if (nf > 0 && (s.face_start[0] != 0 || s.face_start[nf] != nc))
        return bad("face offsets do not span the " + std::to_string(nc) + " corners");
    for (size_t f = 0; f < nf; ++f)
        if (s.face_start[f + 1] <= s.face_start[f]) return bad("face " + std::to_string(f) + " has no corners");
    for (size_t c = 0; c < nc; ++c)
        if (s.corner_vert[c] >= nv)
            return bad("corner " + std::to_string(c) + " refers to vertex " + std::to_string(s.corner_vert[c]) + " of " +
                       std::to_string(nv));
    auto check_attr = [&](const Column<uint32_t>& col, size_t count, const char* what) -> Status {
        if (col.empty()) return Status::ok();
        if (col.size() != nc) return bad(std::string(what) + " column has " + std::to_string(col.size()) + " entries for " + std::to_string(nc) + " corners");
        for (size_t c = 0; c < nc; ++c)
            if (col[c] != kInvalid && col[c] >= count)
                return bad("corner " + std::to_string(c) + " refers to " + what + " " + std::to_string(col[c]) + " of " + std::to_string(count));
        return Status::ok();
    };
    Status st = check_attr(s.corner_uv, s.uvs.size(), "uv");
    if (st) st = check_attr(s.corner_nrm, s.normals.size(), "normal");
    if (!st) return st;
    if (!s.face_material.empty()) {
        if (s.face_material.size() != nf) return bad("material column does not have one entry per face");
        for (size_t f = 0; f < nf; ++f)
            if (s.face_material[f] >= s.materials.size())
                return bad("face " + std::to_string(f) + " refers to material " + std::to_string(s.face_material[f]) + " of " + std::to_string(s.materials.size()));
    }
    if (s.feature_edges.size() % 2) return bad("odd number of feature edge endpoints");
    for (uint32_t v : s.feature_edges)
        if (v >= nv) return bad("feature edge refers to vertex " + std::to_string(v) + " of " + std::to_string(nv));
    return Status::ok();
}

}  // namespace qlod
