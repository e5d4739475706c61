// SPDX-License-Identifier: MIT
// The viewer of the HTML report (tools/view/viewer.js with three.js), bundled by esbuild when qlod is
// built (tools/view/viewer.cmake) and compiled in as one string. Empty when node or esbuild were not
// found at configure time.
#pragma once

namespace qlod {

const char* viewer_bundle_js();

}  // namespace qlod
