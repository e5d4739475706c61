// SPDX-License-Identifier: MIT
// Human forms of command-line numbers: ratios as "0.25" or "25%" (sizes are parse_size in memory_budget.h).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "status.h"

namespace qlod::cli {

// "0.25", "25%", "12.5 %" -> 0.25, 0.25, 0.125. Status usage naming `what` unless strictly between 0 and 1.
Status parse_ratio(const std::string& text, const std::string& what, double& out);

// "0.002", "0.2%", "0.2 %" -> 0.002. Status usage naming `what` unless a finite number >= 0.
Status parse_fraction(const std::string& text, const std::string& what, double& out);

// A CLI11 transform for options that are a share of something (--max-error, --error-gate): rewrites
// "0.2%" to "0.002" before CLI11 parses the number; anything parse_fraction refuses is a usage error.
CLI::Validator fraction_or_percent();

}  // namespace qlod::cli
