// SPDX-License-Identifier: MIT
// stats_to_json(), stats_to_text(): MeshStats and HausdorffResult for machines and for people
// (stats_json.h). Method: one field per MeshStats member under the same name; rule strings written
// next to the figures they govern; non-finite numbers as null.
#include "stats_json.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace qlod {
namespace {

using nlohmann::json;

constexpr const char* kGenusRule =
    "sum over edge-connected components of (2 - chi - boundary_loops) / 2, chi = V - E + F with each "
    "non-manifold vertex counted once per face fan; null if an edge has more than two faces, the mesh "
    "is not orientable, or a component gives an odd or negative value";
constexpr const char* kSjRule =
    "per quad: min over corners of dot(n, e_in x e_out) / (|e_in| |e_out|), n the unit normal of the "
    "diagonals' cross product; 1 rectangle, 0 three collinear corners, < 0 not convex";
constexpr const char* kAngleRule = "unsigned angle between the two edges at every quad corner, degrees";

json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json histogram(const Histogram& h) { return {{"bins", h.edges}, {"counts", h.counts}}; }

std::string format(const char* fmt, double x) {
    if (!std::isfinite(x)) return std::isnan(x) ? "-" : "inf";
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, x);
    return buf;
}

void line(std::string& out, const char* label, const std::string& value) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "  %-22s ", label);
    out += buf;
    out += value;
    out += '\n';
}

void text_histogram(std::string& out, const char* title, const Histogram& h, const char* fmt) {
    out += title;
    out += '\n';
    const uint64_t top = h.counts.empty() ? 0 : *std::max_element(h.counts.begin(), h.counts.end());
    for (size_t i = 0; i < h.counts.size(); ++i) {
        const char* close = i + 1 == h.counts.size() ? "]" : ")";
        const int bar = top ? int((h.counts[i] * 40 + top - 1) / top) : 0;
        char buf[96];
        std::snprintf(buf, sizeof buf, "  [%s, %s%s %10llu ", format(fmt, h.edges[i]).c_str(),
                      format(fmt, h.edges[i + 1]).c_str(), close, (unsigned long long)h.counts[i]);
        out += buf;
        out.append(size_t(bar), '#');
        out += '\n';
    }
}

}  // namespace

json stats_to_json(const MeshStats& s) {
    json j;
    j["vertices"] = s.vertices;
    j["unreferenced_vertices"] = s.unreferenced_vertices;
    j["faces"] = s.faces;
    j["quads"] = s.quads;
    j["triangles"] = s.triangles;
    j["polygons"] = s.polygons;
    j["degenerate_faces"] = s.degenerate_faces;
    j["edges"] = s.edges;
    j["boundary_edges"] = s.boundary_edges;
    j["nonmanifold_edges"] = s.nonmanifold_edges;
    j["nonmanifold_vertices"] = s.nonmanifold_vertices;
    j["orientation_conflicts"] = s.orientation_conflicts;
    j["orientable"] = s.orientable;
    j["boundary_loops"] = s.boundary_loops;
    j["components"] = s.components;
    j["euler"] = s.euler;
    j["genus"] = s.genus >= 0 ? json(s.genus) : json(nullptr);
    j["genus_rule"] = kGenusRule;
    j["ideal_pct"] = s.ideal_pct;
    j["ideal_rule"] = kIdealRule;
    j["critical"] = s.critical;
    j["worst_valence"] = s.worst_valence;
    j["max_valence"] = s.max_valence;
    j["boundary_vertices"] = s.boundary_vertices;
    j["interior_irregular"] = s.interior_irregular;
    j["sj_min"] = number(s.sj_min);
    j["sj_mean"] = number(s.sj_mean);
    j["sj_p5"] = number(s.sj_p5);
    j["sj_below_0_3_pct"] = number(s.sj_below_0_3_pct);
    j["sj_rule"] = kSjRule;
    j["degenerate_quads"] = s.degenerate_quads;
    j["sj_hist"] = histogram(s.sj_hist);
    j["angle_min"] = number(s.angle_min);
    j["angle_max"] = number(s.angle_max);
    j["angle_rule"] = kAngleRule;
    j["angle_hist"] = histogram(s.angle_hist);
    j["bbox_min"] = {s.bbox_min.x, s.bbox_min.y, s.bbox_min.z};
    j["bbox_max"] = {s.bbox_max.x, s.bbox_max.y, s.bbox_max.z};
    j["bbox_diagonal"] = s.bbox_diagonal;
    return j;
}

json hausdorff_to_json(const HausdorffResult& h) {
    return {{"max", number(h.max)},
            {"mean", number(h.mean)},
            {"max_rel", number(h.max_rel)},
            {"mean_rel", number(h.mean_rel)},
            {"a_to_b_max", number(h.a_to_b_max)},
            {"a_to_b_mean", number(h.a_to_b_mean)},
            {"b_to_a_max", number(h.b_to_a_max)},
            {"b_to_a_mean", number(h.b_to_a_mean)},
            {"a_samples", h.a_samples},
            {"b_samples", h.b_samples},
            {"diagonal", number(h.diagonal)}};
}

std::string stats_to_text(const MeshStats& s) {
    auto u = [](uint64_t x) { return std::to_string(x); };
    std::string out = "mesh\n";
    line(out, "vertices", u(s.vertices) + (s.unreferenced_vertices ? " (" + u(s.unreferenced_vertices) + " unreferenced)" : ""));
    line(out, "faces", u(s.faces));
    line(out, "  quads", u(s.quads));
    line(out, "  triangles", u(s.triangles));
    line(out, "  polygons (5+ sides)", u(s.polygons));
    if (s.degenerate_faces) line(out, "  degenerate", u(s.degenerate_faces));
    line(out, "edges", u(s.edges) + " (" + u(s.boundary_edges) + " boundary, " + u(s.nonmanifold_edges) + " non-manifold)");
    line(out, "non-manifold vertices", u(s.nonmanifold_vertices));
    line(out, "orientable", std::string(s.orientable ? "yes" : "no") +
                                (s.orientation_conflicts ? " (" + u(s.orientation_conflicts) + " edges disagree)" : ""));
    out += "topology\n";
    line(out, "components", u(s.components));
    line(out, "boundary loops", u(s.boundary_loops));
    line(out, "euler characteristic", std::to_string(s.euler));
    line(out, "genus", s.genus >= 0 ? std::to_string(s.genus) : "undefined (non-manifold or non-orientable)");
    out += std::string("valence (ideal: ") + kIdealRule + ")\n";
    line(out, "ideal", format("%.2f%%", s.ideal_pct));
    line(out, "critical", u(s.critical));
    line(out, "worst valence", u(s.worst_valence));
    line(out, "max valence", u(s.max_valence));
    line(out, "boundary vertices", u(s.boundary_vertices));
    line(out, "interior irregular", u(s.interior_irregular) + " (interior valence other than 4)");
    out += "quad quality\n";
    line(out, "scaled jacobian min", format("%.4f", s.sj_min));
    line(out, "scaled jacobian mean", format("%.4f", s.sj_mean));
    line(out, "scaled jacobian p5", format("%.4f", s.sj_p5));
    line(out, "quads with sj < 0.3", format("%.2f%%", s.sj_below_0_3_pct));
    if (s.degenerate_quads) line(out, "degenerate quads", u(s.degenerate_quads));
    line(out, "corner angle min..max", format("%.2f", s.angle_min) + " .. " + format("%.2f", s.angle_max));
    line(out, "bbox diagonal", format("%.6g", s.bbox_diagonal));
    text_histogram(out, "corner angles (degrees)", s.angle_hist, "%3.0f");
    text_histogram(out, "scaled jacobian", s.sj_hist, "%+.1f");
    return out;
}

std::string hausdorff_to_text(const HausdorffResult& h) {
    std::string out = "hausdorff (relative to the first mesh's bbox diagonal " + format("%.6g", h.diagonal) + ")\n";
    line(out, "max", format("%.6g", h.max) + "  (" + format("%.6g", h.max_rel) + " rel)");
    line(out, "mean", format("%.6g", h.mean) + "  (" + format("%.6g", h.mean_rel) + " rel)");
    line(out, "this -> other max/mean", format("%.6g", h.a_to_b_max) + " / " + format("%.6g", h.a_to_b_mean));
    line(out, "other -> this max/mean", format("%.6g", h.b_to_a_max) + " / " + format("%.6g", h.b_to_a_mean));
    line(out, "samples", std::to_string(h.a_samples) + " + " + std::to_string(h.b_samples));
    return out;
}

}  // namespace qlod
