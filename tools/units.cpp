// SPDX-License-Identifier: MIT
// See units.h.
#include "units.h"

#include <cmath>
#include <cstdlib>

namespace qlod::cli {

Status parse_ratio(const std::string& text, const std::string& what, double& out) {
    const auto bad = [&] {
        return Status::error(ErrorKind::usage, what + ": '" + text + "' is not a ratio between 0 and 1 (e.g. 0.25 or 25%)");
    };
    const char* s = text.c_str();
    char* end = nullptr;
    double v = std::strtod(s, &end);
    if (end == s) return bad();
    while (*end == ' ') ++end;
    if (*end == '%') {
        v /= 100;
        ++end;
    }
    if (*end != '\0' || !std::isfinite(v) || !(v > 0 && v < 1)) return bad();
    out = v;
    return Status::ok();
}

}  // namespace qlod::cli
