// SPDX-License-Identifier: MIT
// write_html_report(): one self-contained HTML page about a LOD chain (`qlod view`, `qlod build --html`).
//
// The page: a table with one row per level (quads, % ideal vertices, worst valence, mean and minimum
// scaled Jacobian, Hausdorff distance to the input absolute and relative to the input's bounding-box
// diagonal, bytes of the level's mesh data in the file); the histograms of Daniels et al. 2008,
// Fig. 7 (corner angles and scaled Jacobians, metrics.h) for every level, the input being level 0, as
// SVG drawn here, the bars giving each bin's share of the level's corners or quads on one scale per
// measure, with the input's distribution as a dashed outline over every coarser level's bars; and an interactive three.js viewer of the chain (tools/view/viewer.js, bundled by esbuild at
// build time and inlined, viewer_bundle.h) with a level slider and a wireframe toggle that draws the
// faces' own edges (the quads', never the triangle diagonals). The viewer's data is in the page: per
// level one base64 buffer of float32 positions, uint32 triangle indices and uint32 edge index pairs.
// Nothing is fetched, so the page works from file:// and offline. Without the bundle (QLOD_VIEWER off,
// or no esbuild and three at configure time) the page says the viewer is unavailable; the table and
// charts stay.
//
// Machine-readable hooks for tests and scripts: table#levels > tbody > tr[data-level] with data-quads;
// svg.hist[data-measure=angle|sj][data-level][data-total] with one rect.bar[data-count] per bin (and
// path.ref, the input's outline, on levels > 0);
// script#qlod-levels (application/json) holds the viewer data.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "metrics.h"
#include "soup.h"
#include "status.h"

namespace qlod {

struct HtmlReportLevel {
    const PolygonSoup* soup = nullptr;  // the level (required): what the viewer draws
    const MeshStats* stats = nullptr;   // its figures; null: compute_stats(*soup) here
    double error_abs = std::numeric_limits<double>::quiet_NaN();  // Hausdorff to the input; NaN: unknown
    double error_rel = std::numeric_limits<double>::quiet_NaN();  // the same / input bbox diagonal
    // error_abs / error_rel are the simplifier's estimate (the largest RMS quadric distance of its
    // collapses: out of core, --no-hausdorff), not a measured distance: shown marked as such.
    bool error_estimated = false;
    int64_t bytes = -1;                 // bytes of the level's mesh data in the file; < 0: unknown
    std::string name;                   // row label; "" gives "input" for level 0, "level k" otherwise
};

struct HtmlReportInput {
    std::string title = "qlod report";  // page title and heading (e.g. the file name)
    std::string source;                 // one line under the heading (e.g. the path and the command)
    std::string figures_note;           // one line under the table: where the figures come from
    std::vector<HtmlReportLevel> levels;  // finest (the input) first
    // Levels with more quads than this are left out of the viewer (about 70 bytes of page per quad); their
    // table rows and charts stay, and a line under the viewer names them. 0: every level goes in.
    uint64_t viewer_max_quads = 1000000;
};

// The page's text. Status::usage when a level has no soup.
Status html_report(const HtmlReportInput& in, std::string& page);

// Writes the page atomically (atomic_file.h): an error leaves no file and keeps an existing one.
Status write_html_report(const HtmlReportInput& in, const std::string& path);

// Whether this build carries the viewer bundle (false: the page says the viewer is unavailable).
bool html_viewer_available();

}  // namespace qlod
