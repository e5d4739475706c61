// SPDX-License-Identifier: MIT
#include "commands.h"
namespace qlod::cli {
void add_demo_command(CLI::App& app, Runner& run) {}
}
