// SPDX-License-Identifier: MIT
// See progress.h. The bar goes straight to stderr (it is redrawn with a carriage return, which a log
// record cannot do); plain lines go through spdlog like every other message.
#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include <spdlog/spdlog.h>

#include "logging.h"
#include "memory_budget.h"

namespace qlod::cli {

Progress::Progress(std::string phase, std::string unit) : phase_(std::move(phase)), unit_(std::move(unit)) {
    const LogSettings& ls = log_settings();
    enabled_ = !ls.quiet;
    bar_ = enabled_ && ls.format == LogFormat::text && isatty(STDERR_FILENO);
    // QLOD_PROGRESS_SECONDS: the interval of the plain lines, and of the bar's redraws when below 0.1 s
    // (tests set it small).
    if (const char* e = std::getenv("QLOD_PROGRESS_SECONDS")) {
        interval_ = std::max(0.0, std::atof(e));
        bar_interval_ = std::min(bar_interval_, interval_);
    }
    start_ = last_ = Clock::now();
}

Progress::~Progress() { finish(); }

uint64_t Progress::resident_bytes() {
    FILE* f = std::fopen("/proc/self/statm", "r");
    if (!f) return 0;
    unsigned long long size = 0, resident = 0;
    const int n = std::fscanf(f, "%llu %llu", &size, &resident);
    std::fclose(f);
    return n == 2 ? uint64_t(resident) * uint64_t(sysconf(_SC_PAGESIZE)) : 0;
}

static std::string rate_text(double per_second) {
    char buf[32];
    if (per_second >= 1e6) std::snprintf(buf, sizeof buf, "%.2fM", per_second / 1e6);
    else if (per_second >= 1e3) std::snprintf(buf, sizeof buf, "%.1fk", per_second / 1e3);
    else if (per_second >= 10) std::snprintf(buf, sizeof buf, "%.0f", per_second);
    else std::snprintf(buf, sizeof buf, "%.2f", per_second);  // slow phases (levels a second): not "0"
    return buf;
}

void Progress::update(double fraction, uint64_t done) {
    if (!enabled_) return;
    const Clock::time_point now = Clock::now();
    const double since_last = std::chrono::duration<double>(now - last_).count();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (since_last < (bar_ ? bar_interval_ : interval_)) return;
    last_ = now;
    fraction = std::clamp(fraction, 0.0, 1.0);
    const std::string rate = rate_text(elapsed > 0 ? double(done) / elapsed : 0);
    const std::string mem = format_size(resident_bytes());
    if (bar_) {
        constexpr int kWidth = 30;
        const int filled = int(fraction * kWidth + 0.5);
        std::string bar(size_t(filled), '#');
        bar.append(size_t(kWidth - filled), '.');
        std::fprintf(stderr, "\rqlod: %s [%s] %3.0f %%  %s %s/s  %s\033[K", phase_.c_str(), bar.c_str(), fraction * 100,
                     rate.c_str(), unit_.c_str(), mem.c_str());
        std::fflush(stderr);
        drawn_ = true;
    } else {
        spdlog::info("{}: {:.0f} % done, {} {}/s, memory {}", phase_, fraction * 100, rate, unit_, mem);
    }
}

void Progress::finish() {
    if (drawn_) {
        std::fprintf(stderr, "\r\033[K");
        std::fflush(stderr);
        drawn_ = false;
    }
}

}  // namespace qlod::cli
