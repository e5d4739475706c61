// SPDX-License-Identifier: MIT
// write_html_report(): the chain's table, Fig. 7 histograms as SVG, and the inlined three.js viewer
// with its per-level buffers (layout and hooks in html_report.h). Stages: figures per level, the
// viewer buffers (triangles: quads split along the shorter diagonal, other faces as fans; edges: the
// faces' sides, sorted and deduplicated), then the page text, then the atomic write.
#include "html_report.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include <nlohmann/json.hpp>

#include "atomic_file.h"
#include "vec.h"
#include "viewer_bundle.h"

namespace qlod {

namespace {

std::string escape_html(const std::string& s) {
    std::string r;
    for (char c : s) {
        switch (c) {
            case '&': r += "&amp;"; break;
            case '<': r += "&lt;"; break;
            case '>': r += "&gt;"; break;
            case '"': r += "&quot;"; break;
            default: r.push_back(c);
        }
    }
    return r;
}

std::string fmt(const char* f, double v) {
    if (!std::isfinite(v)) return "&ndash;";
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

// A table cell of a level's error: the value, marked "≈" when it is the simplifier's estimate, "–" when
// unknown.
std::string error_cell(const HtmlReportLevel& L, double value, const char* format, double scale) {
    if (!std::isfinite(value)) return "<td>&ndash;</td>";
    char buf[64];
    std::snprintf(buf, sizeof buf, format, value * scale);
    if (L.error_estimated) return "<td class=\"estimate\" title=\"estimate, not measured\">&asymp; " + std::string(buf) + "</td>";
    return "<td>" + std::string(buf) + "</td>";
}

std::string num(uint64_t v) { return std::to_string(v); }

std::string base64(const std::vector<uint8_t>& d) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string r;
    r.reserve((d.size() + 2) / 3 * 4);
    size_t i = 0;
    for (; i + 2 < d.size(); i += 3) {
        const uint32_t v = uint32_t(d[i]) << 16 | uint32_t(d[i + 1]) << 8 | d[i + 2];
        r += t[v >> 18], r += t[(v >> 12) & 63], r += t[(v >> 6) & 63], r += t[v & 63];
    }
    if (i + 1 == d.size()) {
        const uint32_t v = uint32_t(d[i]) << 16;
        r += t[v >> 18], r += t[(v >> 12) & 63], r += "==";
    } else if (i + 2 == d.size()) {
        const uint32_t v = uint32_t(d[i]) << 16 | uint32_t(d[i + 1]) << 8;
        r += t[v >> 18], r += t[(v >> 12) & 63], r += t[(v >> 6) & 63], r += '=';
    }
    return r;
}

// One level's viewer buffer: float32 positions, uint32 triangles, uint32 edge pairs (little endian,
// as the page's typed arrays read them on every platform that runs WebGL).
struct ViewerBuffer {
    std::vector<uint8_t> bytes;
    uint64_t vertices = 0, triangles = 0, edges = 0;
};

ViewerBuffer viewer_buffer(const PolygonSoup& soup) {
    std::vector<uint32_t> tris;
    std::vector<uint64_t> edges;
    for (size_t f = 0; f < soup.num_faces(); ++f) {
        const uint32_t n = soup.face_size(f);
        const uint32_t* v = soup.face(f);
        if (n < 3) continue;
        if (n == 4 && splits_along_13(soup, f)) {
            tris.insert(tris.end(), {v[0], v[1], v[3], v[1], v[2], v[3]});
        } else {
            for (uint32_t k = 1; k + 1 < n; ++k) tris.insert(tris.end(), {v[0], v[k], v[k + 1]});
        }
        for (uint32_t k = 0; k < n; ++k) {
            uint32_t a = v[k], b = v[(k + 1) % n];
            if (a == b) continue;
            if (a > b) std::swap(a, b);
            edges.push_back(uint64_t(a) << 32 | b);
        }
    }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    ViewerBuffer out;
    out.vertices = soup.num_vertices();
    out.triangles = tris.size() / 3;
    out.edges = edges.size();
    out.bytes.resize(out.vertices * 12 + tris.size() * 4 + edges.size() * 8);
    uint8_t* p = out.bytes.data();
    for (size_t i = 0; i < soup.num_vertices(); ++i, p += 12) std::memcpy(p, &soup.positions[i], 12);
    if (!tris.empty()) std::memcpy(p, tris.data(), tris.size() * 4);
    p += tris.size() * 4;
    for (uint64_t e : edges) {
        const uint32_t ab[2] = {uint32_t(e >> 32), uint32_t(e)};
        std::memcpy(p, ab, 8);
        p += 8;
    }
    return out;
}

// One histogram as an SVG bar chart: bars give count / total on a y-axis up to y_max (a share).
// ref (may be null): the input's histogram, drawn over the bars as a step outline (Fig. 7 compares the
// original and the simplified distributions).
std::string histogram_svg(const Histogram& h, const Histogram* ref, const char* measure, size_t level, double y_max,
                          const char* x_label, const char* color) {
    const double W = 260, H = 150, left = 34, right = 8, top = 10, bottom = 30;
    const double pw = W - left - right, ph = H - top - bottom;
    uint64_t total = 0;
    for (uint64_t c : h.counts) total += c;
    std::string s = "<svg class=\"hist\" data-measure=\"" + std::string(measure) + "\" data-level=\"" +
                    std::to_string(level) + "\" data-total=\"" + num(total) + "\" width=\"" + fmt("%.0f", W) +
                    "\" height=\"" + fmt("%.0f", H) + "\" viewBox=\"0 0 " + fmt("%.0f", W) + " " + fmt("%.0f", H) +
                    "\" role=\"img\">";
    s += "<rect x=\"" + fmt("%.1f", left) + "\" y=\"" + fmt("%.1f", top) + "\" width=\"" + fmt("%.1f", pw) +
         "\" height=\"" + fmt("%.1f", ph) + "\" class=\"frame\"/>";
    const size_t n = h.counts.size();
    for (size_t i = 0; i < n; ++i) {
        const double share = total ? double(h.counts[i]) / double(total) : 0;
        const double bh = y_max > 0 ? ph * std::min(1.0, share / y_max) : 0;
        const double x = left + pw * double(i) / double(n), w = pw / double(n);
        s += "<rect class=\"bar\" data-count=\"" + num(h.counts[i]) + "\" x=\"" + fmt("%.2f", x + 0.5) + "\" y=\"" +
             fmt("%.2f", top + ph - bh) + "\" width=\"" + fmt("%.2f", std::max(0.0, w - 1)) + "\" height=\"" +
             fmt("%.2f", bh) + "\" fill=\"" + color + "\"><title>[" + fmt("%g", h.edges[i]) + ", " +
             fmt("%g", h.edges[i + 1]) + "): " + num(h.counts[i]) + " (" + fmt("%.1f", 100 * share) +
             " %)</title></rect>";
    }
    if (ref && ref->counts.size() == n && n > 0) {
        uint64_t rt = 0;
        for (uint64_t c : ref->counts) rt += c;
        std::string d;
        for (size_t i = 0; i < n && rt > 0; ++i) {
            const double share = double(ref->counts[i]) / double(rt);
            const double y = top + ph - (y_max > 0 ? ph * std::min(1.0, share / y_max) : 0);
            d += (i == 0 ? "M" : "L") + fmt("%.2f", left + pw * double(i) / double(n)) + " " + fmt("%.2f", y) + "H" +
                 fmt("%.2f", left + pw * double(i + 1) / double(n));
        }
        if (!d.empty())
            s += "<path class=\"ref\" d=\"" + d + "\"><title>the input's distribution</title></path>";
    }
    // Axes: the bins' ends and middle below, the scale's top at the left.
    if (!h.edges.empty()) {
        const double lo = h.edges.front(), hi = h.edges.back();
        for (double t : {0.0, 0.5, 1.0})
            s += "<text x=\"" + fmt("%.1f", left + pw * t) + "\" y=\"" + fmt("%.1f", top + ph + 12) +
                 "\" text-anchor=\"middle\">" + fmt("%g", lo + (hi - lo) * t) + "</text>";
    }
    s += "<text x=\"" + fmt("%.1f", left + pw / 2) + "\" y=\"" + fmt("%.1f", H - 3) + "\" text-anchor=\"middle\">" +
         x_label + "</text>";
    s += "<text x=\"" + fmt("%.1f", left - 3) + "\" y=\"" + fmt("%.1f", top + 8) + "\" text-anchor=\"end\">" +
         fmt("%.0f", 100 * y_max) + "%</text>";
    s += "<text x=\"" + fmt("%.1f", left - 3) + "\" y=\"" + fmt("%.1f", top + ph) + "\" text-anchor=\"end\">0</text>";
    s += "</svg>";
    return s;
}

// The largest bin share over all levels, rounded up to a 5 % step (one scale per measure).
double shared_scale(const std::vector<const Histogram*>& hs) {
    double m = 0;
    for (const Histogram* h : hs) {
        uint64_t total = 0, top = 0;
        for (uint64_t c : h->counts) total += c, top = std::max(top, c);
        if (total) m = std::max(m, double(top) / double(total));
    }
    return m > 0 ? std::min(1.0, std::ceil(m * 20 - 1e-9) / 20) : 1.0;
}

const char* kStyle = R"(
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222;background:#fafafa}
h1{font-size:1.4em;margin:0 0 .2em}h2{font-size:1.15em;margin:1.4em 0 .5em}
.source{color:#666;margin:0 0 1em;font-family:monospace}
table{border-collapse:collapse;background:#fff}th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}
th{background:#eee}td:first-child,th:first-child{text-align:left}
.charts{display:flex;flex-wrap:wrap;gap:10px}.chart{background:#fff;border:1px solid #ddd;padding:4px}
.chart h3{font-size:.9em;margin:0 0 2px;font-weight:normal}
svg.hist text{font-size:10px;fill:#444}svg.hist .frame{fill:none;stroke:#bbb}
svg.hist .ref{fill:none;stroke:#222;stroke-width:1.2;stroke-dasharray:3 2}
#viewer{display:flex;flex-direction:column;gap:6px;max-width:720px}
#view-canvas{width:720px;height:480px;background:#20222c;display:block}
#viewer .controls{display:flex;gap:16px;align-items:center}
#viewer-unavailable{padding:1em;background:#fee;border:1px solid #d99}
.note{color:#666;font-size:.9em}
)";

}  // namespace

bool html_viewer_available() { return viewer_bundle_js()[0] != '\0'; }

Status html_report(const HtmlReportInput& in, std::string& page) {
    page.clear();
    if (in.levels.empty()) return Status::error(ErrorKind::usage, "html report: no levels");
    for (size_t l = 0; l < in.levels.size(); ++l)
        if (!in.levels[l].soup)
            return Status::error(ErrorKind::usage, "html report: level " + std::to_string(l) + " has no mesh");

    // Figures per level.
    const size_t n = in.levels.size();
    std::vector<std::unique_ptr<MeshStats>> own(n);
    std::vector<const MeshStats*> st(n);
    std::vector<std::string> names(n);
    for (size_t l = 0; l < n; ++l) {
        const HtmlReportLevel& L = in.levels[l];
        if (!L.stats) own[l] = std::make_unique<MeshStats>(compute_stats(*L.soup));
        st[l] = L.stats ? L.stats : own[l].get();
        names[l] = !L.name.empty() ? L.name : l == 0 ? "input" : "level " + std::to_string(l);
    }

    std::string& h = page;
    h += "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" + escape_html(in.title) +
         "</title>\n<style>" + kStyle + "</style></head>\n<body>\n";
    h += "<h1>" + escape_html(in.title) + "</h1>\n";
    if (!in.source.empty()) h += "<p class=\"source\">" + escape_html(in.source) + "</p>\n";

    // Table.
    h += "<h2>Levels</h2>\n<table id=\"levels\"><thead><tr><th>Level</th><th>Quads</th><th>Other faces</th>"
         "<th>Vertices</th><th>% ideal</th><th>Worst valence</th><th>Mean SJ</th><th>Min SJ</th>"
         "<th>Hausdorff</th><th>Hausdorff / diag</th><th>Bytes</th></tr></thead>\n<tbody>\n";
    for (size_t l = 0; l < n; ++l) {
        const MeshStats& s = *st[l];
        const HtmlReportLevel& L = in.levels[l];
        h += "<tr data-level=\"" + std::to_string(l) + "\" data-quads=\"" + num(s.quads) + "\"><td>" +
             escape_html(names[l]) + "</td><td>" + num(s.quads) + "</td><td>" + num(s.triangles + s.polygons) +
             "</td><td>" + num(s.vertices - s.unreferenced_vertices) + "</td><td>" + fmt("%.1f", s.ideal_pct) +
             "</td><td>" + num(s.worst_valence) + "</td><td>" + fmt("%.3f", s.sj_mean) + "</td><td>" +
             fmt("%.3f", s.sj_min) + "</td>" + error_cell(L, L.error_abs, "%.4g", 1) +
             error_cell(L, L.error_rel, "%.3f %%", 100) + "<td>" + (L.bytes >= 0 ? num(uint64_t(L.bytes)) : std::string("&ndash;")) + "</td></tr>\n";
    }
    h += "</tbody></table>\n";
    bool estimated = false;
    for (const HtmlReportLevel& L : in.levels) estimated = estimated || (L.error_estimated && std::isfinite(L.error_rel));
    if (estimated)
        h += "<p class=\"note\" id=\"estimate-note\">&asymp;: not measured (the chain was built out of core or with "
             "--no-hausdorff): the simplifier's estimate, the largest RMS quadric distance of its collapses, which can "
             "be several times below the Hausdorff distance (qlod stats LEVEL --hausdorff INPUT measures it).</p>\n";
    if (!in.figures_note.empty()) h += "<p class=\"note\" id=\"figures-note\">" + escape_html(in.figures_note) + "</p>\n";
    h += "<p class=\"note\">% ideal: " + std::string(kIdealRule) +
         ". SJ: scaled Jacobian per quad (1 for a rectangle, negative when not convex). Hausdorff: sampled distance "
         "to the input, as measured when the chain was built.</p>\n";

    // Histograms (Fig. 7).
    std::vector<const Histogram*> ah(n), sh(n);
    for (size_t l = 0; l < n; ++l) ah[l] = &st[l]->angle_hist, sh[l] = &st[l]->sj_hist;
    const double a_scale = shared_scale(ah), s_scale = shared_scale(sh);
    h += "<h2>Corner angles</h2>\n<p class=\"note\">Share of the level's quad corners per bin, on one scale for "
         "all levels; the dashed outline is the input's distribution (Daniels et al. 2008, Fig. 7).</p>\n"
         "<div class=\"charts\" id=\"angle-charts\">\n";
    for (size_t l = 0; l < n; ++l)
        h += "<div class=\"chart\"><h3>" + escape_html(names[l]) + " (" + num(st[l]->quads) + " quads)</h3>" +
             histogram_svg(st[l]->angle_hist, l > 0 ? &st[0]->angle_hist : nullptr, "angle", l, a_scale,
                           "corner angle (degrees)", "#3a78c2") +
             "</div>\n";
    h += "</div>\n<h2>Scaled Jacobians</h2>\n<p class=\"note\">Share of the level's quads per bin; "
         "dashed: the input.</p>\n<div class=\"charts\" id=\"sj-charts\">\n";
    for (size_t l = 0; l < n; ++l)
        h += "<div class=\"chart\"><h3>" + escape_html(names[l]) + " (" + num(st[l]->quads) + " quads)</h3>" +
             histogram_svg(st[l]->sj_hist, l > 0 ? &st[0]->sj_hist : nullptr, "sj", l, s_scale, "scaled Jacobian",
                           "#c2623a") +
             "</div>\n";
    h += "</div>\n";

    // Viewer: the levels small enough for the page.
    std::vector<size_t> shown;
    std::string left_out;
    for (size_t l = 0; l < n; ++l) {
        if (in.viewer_max_quads == 0 || st[l]->quads <= in.viewer_max_quads) {
            shown.push_back(l);
            continue;
        }
        left_out += (left_out.empty() ? "" : ", ") + escape_html(names[l]) + " (" + num(st[l]->quads) + " quads)";
    }
    h += "<h2>Viewer</h2>\n<div id=\"viewer\">\n";
    const bool viewer = html_viewer_available() && !shown.empty();
    if (!left_out.empty())
        h += "<p class=\"note\" id=\"viewer-left-out\">Left out of the viewer, above " + num(in.viewer_max_quads) +
             " quads (<code>--viewer-max-quads</code>): " + left_out + ".</p>\n";
    if (viewer) {
        h += "<canvas id=\"view-canvas\" width=\"720\" height=\"480\"></canvas>\n<div class=\"controls\">"
             "<label>Level <input type=\"range\" id=\"level\" min=\"0\" max=\"" + std::to_string(shown.size() - 1) +
             "\" step=\"1\" value=\"0\"> <span id=\"level-name\"></span></label>"
             "<label><input type=\"checkbox\" id=\"wireframe\" checked> Quad wireframe</label></div>\n"
             "<p class=\"note\">Drag to turn, wheel to zoom. The wireframe draws the faces' own edges.</p>\n";
    } else if (html_viewer_available()) {
        h += "<p id=\"viewer-unavailable\">No level is small enough for the viewer.</p>\n";
    } else {
        h += "<p id=\"viewer-unavailable\">Viewer unavailable: this qlod was built without the viewer bundle "
             "(QLOD_VIEWER off, or no esbuild and three in node_modules: scripts/setup.sh installs them); the "
             "table and charts above are complete.</p>\n";
    }
    h += "</div>\n";
    if (viewer) {
        nlohmann::json meta = nlohmann::json::array();
        for (size_t l : shown) {
            const ViewerBuffer b = viewer_buffer(*in.levels[l].soup);
            meta.push_back({{"name", names[l]},
                            {"quads", st[l]->quads},
                            {"vertices", b.vertices},
                            {"triangles", b.triangles},
                            {"edges", b.edges},
                            {"data", base64(b.bytes)}});
        }
        std::string js = meta.dump();
        // A JSON script block ends at "</": escape it (JSON allows "\/").
        for (size_t at = js.find("</"); at != std::string::npos; at = js.find("</", at + 3)) js.replace(at, 2, "<\\/");
        h += "<script type=\"application/json\" id=\"qlod-levels\">" + js + "</script>\n<script>\n";
        std::string bundle = viewer_bundle_js();
        for (size_t at = bundle.find("</script"); at != std::string::npos; at = bundle.find("</script", at + 9))
            bundle.replace(at, 2, "<\\/");
        h += bundle;
        h += "\n</script>\n";
    }
    h += "</body></html>\n";
    return Status::ok();
}

Status write_html_report(const HtmlReportInput& in, const std::string& path) {
    std::string page;
    if (Status s = html_report(in, page); !s) return s;
    AtomicFile f;
    if (Status s = f.open(path); !s) return s;
    f.write(page);
    return f.commit();
}

}  // namespace qlod
