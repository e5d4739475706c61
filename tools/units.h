// SPDX-License-Identifier: MIT
// Human forms of command-line numbers: ratios as "0.25" or "25%" (sizes are parse_size in memory_budget.h).
#pragma once

#include <string>

#include "status.h"

namespace qlod::cli {

// "0.25", "25%", "12.5 %" -> 0.25, 0.25, 0.125. Status usage naming `what` unless strictly between 0 and 1.
Status parse_ratio(const std::string& text, const std::string& what, double& out);

}  // namespace qlod::cli
