// SPDX-License-Identifier: MIT
// make_file_backed_soup(): every column of an empty PolygonSoup made a file in a scratch directory, so
// that a reader (OBJ, OFF: ReadSettings::scratch) fills it without holding the mesh in anonymous
// memory. This is how the out-of-core ingest (stream_ingest.h) reads formats without counts in a
// header: the text readers append through the columns as usual, and the file columns allocate their
// disk blocks as they grow (column.h), so a full scratch disk is an error, never a SIGBUS.
#pragma once

#include <string>

#include "column.h"
#include "scratch_dir.h"
#include "soup.h"
#include "status.h"

namespace qlod {

// soup's columns become empty files PREFIX.pos.col (positions), PREFIX.quad.col (corner_vert),
// PREFIX.face_start.col, PREFIX.corner_uv.col, PREFIX.corner_nrm.col, PREFIX.uv.col, PREFIX.nrm.col and
// PREFIX.material.col in dir. io: a column file cannot be made (with its path and the reason).
Status make_file_backed_soup(PolygonSoup& soup, ScratchDir& dir, const std::string& prefix);

// The Status of a ColumnSpaceError caught while filling such a soup from PATH: the scratch directory's
// "no space left" line for a full disk, else the error's own message.
Status soup_space_error(const ScratchDir& dir, const std::string& path, const ColumnSpaceError& e);

// What a reader does with ReadSettings::scratch: with a directory, soup's columns are made file-backed
// there and a column that cannot grow while read() fills them becomes soup_space_error's Status; without
// one, read() runs as it is (in memory, a column that cannot grow ends the program).
template <class Read>
Status fill_soup(ScratchDir* dir, const std::string& prefix, const std::string& path, PolygonSoup& soup, Read&& read) {
    if (!dir) return read();
    if (Status s = make_file_backed_soup(soup, *dir, prefix); !s) return s;
    try {
        return read();
    } catch (const ColumnSpaceError& e) {
        return soup_space_error(*dir, path, e);
    }
}

}  // namespace qlod
