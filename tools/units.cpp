// SPDX-License-Identifier: MIT
// See units.h.
#include "units.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace qlod::cli {
namespace {

// A number with an optional trailing '%' (divided by 100); false when there is anything else.
bool parse_share(const std::string& text, double& out) {
    const char* s = text.c_str();
    char* end = nullptr;
    double v = std::strtod(s, &end);
    if (end == s) return false;
    while (*end == ' ') ++end;
    if (*end == '%') {
        v /= 100;
        ++end;
    }
    if (*end != '\0' || !std::isfinite(v)) return false;
    out = v;
    return true;
}

}  // namespace

Status parse_ratio(const std::string& text, const std::string& what, double& out) {
    double v = 0;
    if (!parse_share(text, v) || !(v > 0 && v < 1))
        return Status::error(ErrorKind::usage, what + ": '" + text + "' is not a ratio between 0 and 1 (e.g. 0.25 or 25%)");
    out = v;
    return Status::ok();
}

Status parse_fraction(const std::string& text, const std::string& what, double& out) {
    double v = 0;
    if (!parse_share(text, v) || !(v >= 0))
        return Status::error(ErrorKind::usage, what + ": '" + text + "' is not a fraction >= 0 (e.g. 0.002 or 0.2%)");
    out = v;
    return Status::ok();
}

CLI::Validator fraction_or_percent() {
    return CLI::Validator(
        [](std::string& text) {
            double v = 0;
            if (Status s = parse_fraction(text, "", v); !s) return "'" + text + "' is not a fraction >= 0 (e.g. 0.002 or 0.2%)";
            char buf[40];
            std::snprintf(buf, sizeof buf, "%.17g", v);
            text = buf;
            return std::string();
        },
        "FRACTION or PERCENT");
}

}  // namespace qlod::cli
