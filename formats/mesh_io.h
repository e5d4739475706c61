// SPDX-License-Identifier: MIT
// read_mesh / write_mesh: the one entry point to every mesh reader and writer, chosen by the file
// extension (case-insensitive): .obj (obj.h), .ply (ply.h), .off (off.h), .gltf/.glb (gltf.h).
//
// Readers stream the file through a fixed-size buffer and return bad input as one Status line,
// "PATH:LINE: problem" for text or "PATH: byte OFFSET: problem" for binary data; the soup is left
// empty on error. Writers write OBJ or binary little-endian PLY atomically (atomic_file.h): on any
// error nothing is left at the path and an existing file there is untouched.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "soup.h"
#include "status.h"

namespace qlod {

class ScratchDir;

struct ReadSettings {
    bool allow_no_faces = false;  // accept a file that holds no faces (points, lines only)
    // OBJ, OFF and PLY: called after each chunk read (4 MiB) with the bytes read so far and the file's
    // size (a progress display; cheap).
    std::function<void(uint64_t done, uint64_t total)> progress;
    // OBJ and OFF: when set, the soup's columns are files in this scratch directory, named
    // SCRATCH_PREFIX.pos.col and so on (scratch_soup.h), so an input larger than RAM is read without being
    // held in anonymous memory. A full scratch disk is an io Status naming the directory. Other formats
    // ignore it and read in core.
    ScratchDir* scratch = nullptr;
    std::string scratch_prefix = "in";
};

// Reads PATH into out (replacing its contents). io: missing, unreadable, a directory; bad_input:
// empty, unknown extension, malformed, or (unless settings.allow_no_faces) no faces.
Status read_mesh(const std::string& path, PolygonSoup& out, const ReadSettings& settings = {});

// Writes soup to PATH: ".obj" (ASCII, with vt/vn, usemtl/mtllib and `l` feature edges) or ".ply"
// (binary little-endian). usage: another extension; io: the file cannot be written (with the
// path and the system's reason); internal: the soup refers to elements it does not have.
Status write_mesh(const std::string& path, const PolygonSoup& soup);

// What the writers need of a soup: offsets that rise, every index in range, attribute columns
// empty or of the right length. internal (a bug upstream) naming path and the first bad element.
Status check_soup(const PolygonSoup& soup, const std::string& path);

// The lower-case extension of path with its dot (".obj"), or "" when there is none.
std::string mesh_extension(const std::string& path);

}  // namespace qlod
