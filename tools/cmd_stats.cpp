// SPDX-License-Identifier: MIT
#include "commands.h"
namespace qlod::cli {
void add_stats_command(CLI::App& app, Runner& run) {}
}
