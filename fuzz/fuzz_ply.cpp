// SPDX-License-Identifier: MIT
// libFuzzer target: both PLY readers on arbitrary bytes, the in-core one (formats/ply.h) and the
// out-of-core stream into file-backed columns (src/ply_stream.h). The input is written to a file
// (fuzz_file.h) and read by each; any Status is fine, a crash, hang, leak or sanitizer report is not.
// In-core: see check_read(). Stream: a failure is a one-line message naming the file and leaves no
// scratch directory; a success implies the in-core reader's, with the same positions and quads.
#include <cstdlib>
#include <cstring>
#include <sys/stat.h>

#include "fuzz_file.h"
#include "ply.h"
#include "ply_stream.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = qlod::fuzz::FuzzDir::get().write("in.ply", data, size);
    qlod::PolygonSoup soup;
    qlod::ReadSettings settings;
    settings.allow_no_faces = size > 0 && (data[0] & 1);
    const qlod::Status st = qlod::read_ply(path, soup, settings);
    qlod::fuzz::check_read(path, st, soup);

    std::string scratch;
    {
        qlod::ScratchDir dir;
        const std::string parent = path.substr(0, path.rfind('/'));
        if (!dir.create(parent)) std::abort();
        scratch = dir.path();
        qlod::StreamedQuads q;
        const qlod::Status ss = qlod::stream_read_ply_quads(path, dir, q);
        if (!ss) {
            if (ss.message().rfind(path, 0) != 0 || ss.message().find('\n') != std::string::npos) std::abort();
        } else {
            if (!st || soup.num_vertices() != q.positions.size() || 4 * soup.num_faces() != q.quads.size()) std::abort();
            if (std::memcmp(soup.positions.data(), q.positions.data(), q.positions.size() * sizeof(qlod::Vec3f)) != 0)
                std::abort();
            for (size_t f = 0; f < soup.num_faces(); ++f) {
                if (soup.face_size(f) != 4) std::abort();
                for (uint32_t k = 0; k < 4; ++k)
                    if (soup.corner_vert[soup.face_start[f] + k] != q.quads[4 * f + k]) std::abort();
            }
        }
    }
    struct stat sb;
    if (::stat(scratch.c_str(), &sb) == 0) std::abort();  // the scratch directory went with the object
    return 0;
}
