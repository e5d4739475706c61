// SPDX-License-Identifier: MIT
// ProgressLog: "phase: N% (done of total)" at info level every few seconds on long runs, once at
// the end of a phase that took longer than that. Cheap enough for an inner loop: tick() reads the
// clock only every 65536 calls.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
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
        spdlog::info("{}: {:.0f}% ({} of {})", phase_, total_ ? 100.0 * double(done) / double(total_) : 100.0, done, total_);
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
