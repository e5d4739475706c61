// SPDX-License-Identifier: MIT
// Progress of a long phase on the command line: phase, % done, items per second, current memory.
// On a terminal (stderr is a tty, text logs, not --quiet) one bar redrawn in place at most 10 times a
// second; otherwise (a pipe, a CI log, `--log-format json`) one plain info line through spdlog every few
// seconds. Nothing at all with --quiet, and nothing for phases shorter than the first interval.
// QLOD_PROGRESS_SECONDS=S sets the plain lines' interval (and the bar's when S < 0.1).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace qlod::cli {

class Progress {
public:
    // phase: "simplify"; unit: what the rate counts ("quads").
    Progress(std::string phase, std::string unit);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    // fraction in [0, 1]; done: items handled so far (for the rate).
    void update(double fraction, uint64_t done);
    // Clears the bar (a terminal) so that the next log line starts clean.
    void finish();

    // Resident set size of this process, bytes (0 if /proc is not there).
    static uint64_t resident_bytes();

private:
    using Clock = std::chrono::steady_clock;
    std::string phase_, unit_;
    Clock::time_point start_, last_;
    bool bar_ = false, enabled_ = false, drawn_ = false;
    double interval_ = 5.0;      // seconds between plain lines
    double bar_interval_ = 0.1;  // seconds between redraws of the bar
};

}  // namespace qlod::cli
