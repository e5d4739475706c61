// SPDX-License-Identifier: MIT
// ProgressLog: "phase: N% (done of total), R/s, rss M MiB" at info level every few seconds on long
// runs (rss: resident set of the process, mapped file pages included, from /proc/self/statm). Cheap
// enough for an inner loop: tick() reads the clock only every 65536 calls.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>
#include <utility>

#include <spdlog/spdlog.h>

namespace qlod {

class ProgressLog {
public:
    ProgressLog(std::string phase, uint64_t total, double every_seconds = 3.0)
        : phase_(std::move(phase)), total_(total), every_(every_seconds), start_(Clock::now()), last_(start_) {}

    void tick(uint64_t done) {
        if ((++calls_ & 0xffff) == 0) report(done);
    }
    void report(uint64_t done) {
        const auto now = Clock::now();
        if (std::chrono::duration<double>(now - last_).count() < every_) return;
        last_ = now;
        const double secs = std::chrono::duration<double>(now - start_).count();
        spdlog::info("{}: {:.0f}% ({} of {}), {:.0f}/s, rss {} MiB", phase_,
                     total_ ? 100.0 * double(done) / double(total_) : 100.0, done, total_,
                     secs > 0 ? double(done) / secs : 0.0, rss_bytes() >> 20);
    }
    // Resident bytes of this process (0 when /proc is not there).
    static size_t rss_bytes() {
        size_t pages = 0, resident = 0;
        if (FILE* f = std::fopen("/proc/self/statm", "r")) {
            if (std::fscanf(f, "%zu %zu", &pages, &resident) != 2) resident = 0;
            std::fclose(f);
        }
        return resident * size_t(::sysconf(_SC_PAGESIZE));
    }
    // Seconds since the phase began.
    double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

private:
    using Clock = std::chrono::steady_clock;
    std::string phase_;
    uint64_t total_;
    double every_;
    Clock::time_point start_, last_;
    uint64_t calls_ = 0;
};

}  // namespace qlod
