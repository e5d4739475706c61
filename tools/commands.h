// SPDX-License-Identifier: MIT
// The qlod subcommands. Each lives in its own file (tools/cmd_<name>.cpp) and registers itself on the
// CLI11 app: it adds its subcommand, its options, and sets `run` to the function that does the work
// and returns the process exit code (0, or the ErrorKind of a Status, see status.h).
#pragma once

#include <functional>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "status.h"

namespace qlod::cli {

using Runner = std::function<int()>;

// Prints one error line (through spdlog, to stderr) and returns the exit code for its class.
int fail(const Status& s);
// The end of a command: with `json`, `summary` gets ok, exit and (on failure) error and is printed on
// stdout as one indented object; then fail(s)'s exit code (0 on success).
int finish(const Status& s, bool json, nlohmann::json& summary);

void add_stats_command(CLI::App& app, Runner& run);
void add_demo_command(CLI::App& app, Runner& run);
void add_build_command(CLI::App& app, Runner& run);
void add_remesh_command(CLI::App& app, Runner& run);
void add_view_command(CLI::App& app, Runner& run);

}  // namespace qlod::cli
