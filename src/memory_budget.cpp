// SPDX-License-Identifier: MIT
// Human sizes and the in-core working set of a build (memory_budget.h has the method).
#include "memory_budget.h"

#include <cctype>
#include <cmath>
#include <cstdio>

#include "store.h"
#include "vec.h"

namespace qlod {

Status parse_size(const std::string& text, uint64_t& bytes) {
    const Status bad = Status::error(ErrorKind::usage, "'" + text + "' is not a size (e.g. 512M, 2G, 1.5T)");
    size_t i = 0;
    double value = 0;
    bool digits = false, dot = false;
    double scale = 1;
    for (; i < text.size(); ++i) {
        const char c = text[i];
        if (std::isdigit(static_cast<unsigned char>(c))) {
            digits = true;
            if (dot) {
                scale /= 10;
                value += scale * (c - '0');
            } else {
                value = value * 10 + (c - '0');
            }
        } else if (c == '.' && !dot) {
            dot = true;
        } else {
            break;
        }
    }
    if (!digits) return bad;
    std::string unit;
    for (; i < text.size(); ++i) unit += char(std::toupper(static_cast<unsigned char>(text[i])));
    double mult = 1;
    if (!unit.empty()) {
        const std::string prefixes = "KMGT";
        size_t p = prefixes.find(unit[0]);
        std::string rest = unit;
        if (p != std::string::npos) {
            mult = std::pow(1024.0, double(p + 1));
            rest = unit.substr(1);
            if (rest != "" && rest != "B" && rest != "IB") return bad;
        } else if (unit != "B") {
            return bad;
        }
    }
    const double b = std::floor(value * mult);
    if (!(b >= 1) || b > 1.8e19) return bad;
    bytes = uint64_t(b);
    return Status::ok();
}

std::string format_size(uint64_t bytes) {
    const char* units = "BKMGT";
    double v = double(bytes);
    int u = 0;
    while (v >= 1024 && u < 4) {
        v /= 1024;
        ++u;
    }
    char buf[32];
    if (u == 0) std::snprintf(buf, sizeof buf, "%lluB", static_cast<unsigned long long>(bytes));
    else if (v < 10) std::snprintf(buf, sizeof buf, "%.1f%c", v, units[u]);
    else std::snprintf(buf, sizeof buf, "%.0f%c", v, units[u]);
    return buf;
}

WorkingSet in_core_working_set(const WorkingSetInput& in) {
    const uint64_t q = in.quads, v = in.vertices, corners = 4 * q;
    WorkingSet w;
    // Store: he_vert, he_twin (4 per quad), he_flags; v_pos, v_out, v_flags; he_uv / he_nrm per corner.
    w.store = corners * (sizeof(uint32_t) * 2 + sizeof(uint8_t)) + v * (sizeof(Vec3f) + sizeof(uint32_t) + sizeof(uint8_t));
    if (in.uvs) w.store += corners * sizeof(uint32_t);
    if (in.normals) w.store += corners * sizeof(uint32_t);
    w.quadrics = v * sizeof(Quadric);
    // Quad queue (TournamentQueue: 4 B of key and 8 B of tree per 16 quads), a state byte per quad, the
    // poly-chord heap (1 B per quad allowed: an 8-byte entry per chord, chords of 16 quads or more on
    // average), a valence byte per vertex.
    w.queues = q * sizeof(float) + q / 2 + q * sizeof(uint8_t) + q + v * sizeof(uint8_t);
    // OpScratch: ScratchMaps sized to one operation, not to the mesh (counted in the process allowance).
    w.scratch = 0;
    // A level soup: positions, face offsets, corner vertices (and corner attribute indices).
    const uint64_t soup = v * sizeof(Vec3f) + q * sizeof(uint32_t) + corners * sizeof(uint32_t) +
                          (in.uvs ? corners * sizeof(uint32_t) : 0) + (in.normals ? corners * sizeof(uint32_t) : 0);
    const double r = in.ratio > 0 && in.ratio < 1 ? in.ratio : 0.25;
    w.snapshots = soup + uint64_t(double(soup) * r / (1 - r));
    w.process = kProcessBytes;
    return w;
}

Status check_memory_budget(uint64_t budget, const WorkingSet& need, uint64_t quads, const std::string& what) {
    if (budget >= need.total()) return Status::ok();
    return Status::error(ErrorKind::budget,
                         what + ": --memory " + format_size(budget) + " is below the minimum working set of " +
                             format_size(need.total()) + " for " + std::to_string(quads) + " quads (store " +
                             format_size(need.store) + ", quadrics " + format_size(need.quadrics) + ", queues " +
                             format_size(need.queues) + ", scratch " + format_size(need.scratch) +
                             ", level snapshots " + format_size(need.snapshots) +
                             ", process " + format_size(need.process) + ")");
}

}  // namespace qlod
