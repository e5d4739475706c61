// SPDX-License-Identifier: MIT
// The command line's logging: one spdlog logger named "qlod" on stderr, as text ("qlod: warning: ...",
// coloured on a terminal) or as JSON lines for pipelines (`--log-format json`: one object per line,
// {"time": ISO 8601 UTC with milliseconds, "level", "msg"}); `-v` adds debug lines, `--quiet` keeps errors
// only. Progress (progress.h) follows the same choices.
#pragma once

#include <string>

#include "status.h"

namespace qlod::cli {

enum class LogFormat { text, json };

struct LogSettings {
    LogFormat format = LogFormat::text;
    bool verbose = false;
    bool quiet = false;
};

// Installs the default logger. Called once before the command line is parsed (text, info) and again
// after it with the user's choices.
void configure_logging(const LogSettings& s);

// The settings configure_logging() last installed.
const LogSettings& log_settings();

// "text" or "json"; Status usage otherwise.
Status parse_log_format(const std::string& text, LogFormat& out);

}  // namespace qlod::cli
