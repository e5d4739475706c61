// SPDX-License-Identifier: MIT
// File-backed soups for the readers. See scratch_soup.h.
#include "scratch_soup.h"

namespace qlod {

namespace {

template <class T>
Status make(Column<T>& c, ScratchDir& dir, const std::string& name) {
    return c.create_file(dir.file(name + ".col"), 0, name.c_str());
}

}  // namespace

Status make_file_backed_soup(PolygonSoup& soup, ScratchDir& dir, const std::string& prefix) {
    Status s = make(soup.positions, dir, prefix + ".pos");
    if (s) s = make(soup.corner_vert, dir, prefix + ".quad");
    if (s) s = make(soup.face_start, dir, prefix + ".face_start");
    if (s) s = make(soup.corner_uv, dir, prefix + ".corner_uv");
    if (s) s = make(soup.corner_nrm, dir, prefix + ".corner_nrm");
    if (s) s = make(soup.uvs, dir, prefix + ".uv");
    if (s) s = make(soup.normals, dir, prefix + ".nrm");
    if (s) s = make(soup.face_material, dir, prefix + ".material");
    if (!s) soup = PolygonSoup();
    return s;
}

Status soup_space_error(const ScratchDir& dir, const std::string& path, const ColumnSpaceError& e) {
    if (e.on_disk()) return dir.write_error(e.error(), "the columns read from " + path);
    return Status::error(ErrorKind::budget, path + ": " + e.what());
}

}  // namespace qlod
