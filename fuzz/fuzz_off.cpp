// SPDX-License-Identifier: MIT
// libFuzzer target: the OFF reader (formats/off.h) on arbitrary bytes. The input is written to a file
// (fuzz_file.h) and read; any Status is fine, a crash, hang, leak or sanitizer report is not. A soup
// that reads must be consistent (check_soup), and a failure must leave it empty with a one-line
// message naming the file.
#include <cstdlib>

#include "off.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = qlod::fuzz::FuzzDir::get().write("in.off", data, size);
    qlod::PolygonSoup soup;
    qlod::ReadSettings settings;
    settings.allow_no_faces = size > 0 && (data[0] & 1);
    const qlod::Status st = qlod::read_off(path, soup, settings);
    qlod::fuzz::check_read(path, st, soup);
    return 0;
}
