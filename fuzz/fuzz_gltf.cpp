// SPDX-License-Identifier: MIT
// libFuzzer target: the glTF/GLB reader (formats/gltf.h) on arbitrary bytes. An input that starts
// with the GLB magic "glTF" is written as in.glb, anything else as in.gltf (JSON), next to the 4 KiB
// "b.bin" that external buffer URIs may name (fuzz_file.h). The first byte's low bits pick the
// reader settings. Any Status is fine; a crash, hang, leak or sanitizer report is not. A soup that
// reads must be consistent (check_soup); a failure leaves it empty with a one-line message.
#include <cstdlib>
#include <cstring>

#include "fuzz_file.h"
#include "gltf.h"
#include "mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    const std::string path = qlod::fuzz::FuzzDir::get().write(glb ? "in.glb" : "in.gltf", data, size);
    const uint8_t knobs = size > 0 ? data[size - 1] : 0;
    qlod::GltfReadSettings settings;
    settings.rebuild_ngons = !(knobs & 1);
    settings.assume_ngons = knobs & 2;
    settings.weld = !(knobs & 4);
    settings.allow_no_faces = knobs & 8;
    qlod::PolygonSoup soup;
    const qlod::Status st = qlod::read_gltf(path, soup, settings);
    if (st) {
        if (!qlod::check_soup(soup, path)) std::abort();
    } else {
        if (soup.num_vertices() != 0 || soup.num_faces() != 0) std::abort();
        if (st.message().find('\n') != std::string::npos) std::abort();
    }
    return 0;
}
