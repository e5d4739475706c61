// SPDX-License-Identifier: MIT
// Running the qlod binary from the tests (test_malformed, test_faults, test_determinism): fork + exec
// with stdout and stderr into files, an optional time limit (SIGKILL when it passes), an optional
// kill at a chosen moment, and the child's exit code or signal and peak RSS (wait4's rusage).
// Header-only, test code only: it allocates and throws freely.
#pragma once

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support.h"

namespace qlod::test {

struct CliResult {
    bool exited = false;     // ended by exit(); else by a signal (or the time limit's SIGKILL)
    int code = -1;           // exit code when exited
    int signal = 0;          // the signal when !exited
    bool timed_out = false;  // killed because the time limit passed
    long max_rss_kb = 0;     // peak resident set of the child
    std::string out, err;    // what it wrote to stdout and stderr

    // The lines of stderr.
    std::vector<std::string> err_lines() const {
        std::vector<std::string> lines;
        std::istringstream in(err);
        for (std::string l; std::getline(in, l);) lines.push_back(l);
        return lines;
    }
};

struct CliOptions {
    double timeout_seconds = 120;   // SIGKILL after this
    bool drop_privileges = false;   // run as nobody (65534) when we are root, so file modes apply
    int cpus = 0;                   // > 0: pin the child to this many CPUs (TBB sizes its pool by the mask)
    uint64_t address_space = 0;     // > 0: the child's RLIMIT_AS in bytes (allocations past it fail)
    // Called repeatedly (every millisecond) while the child runs; returning true kills it with SIGKILL.
    std::function<bool(pid_t)> kill_when;
};

// Options with only a time limit.
inline CliOptions within(double seconds) {
    CliOptions o;
    o.timeout_seconds = seconds;
    return o;
}

inline std::string slurp_file(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

// Runs `qlod args...` (the built binary) and waits for it.
inline CliResult run_qlod(const std::vector<std::string>& args, const CliOptions& opt = {}) {
    static int serial = 0;
    const std::string base = std::filesystem::temp_directory_path().string() + "/qlod-cli-" +
                             std::to_string(::getpid()) + "-" + std::to_string(serial++);
    const std::string out_path = base + ".out", err_path = base + ".err";
    std::vector<std::string> argv_s{qlod_binary()};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);

    const pid_t pid = ::fork();
    if (pid == 0) {
        int o = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
        int e = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
        int n = ::open("/dev/null", O_RDONLY);
        if (o < 0 || e < 0 || n < 0) ::_exit(126);
        ::dup2(n, 0), ::dup2(o, 1), ::dup2(e, 2);
        if (opt.cpus > 0) {
            cpu_set_t set;
            CPU_ZERO(&set);
            for (int c = 0; c < opt.cpus; ++c) CPU_SET(c, &set);
            if (::sched_setaffinity(0, sizeof(set), &set) != 0) ::_exit(124);
        }
        if (opt.address_space > 0) {
            const struct rlimit lim = {rlim_t(opt.address_space), rlim_t(opt.address_space)};
            if (::setrlimit(RLIMIT_AS, &lim) != 0) ::_exit(123);
        }
        if (opt.drop_privileges && ::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(125);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    CliResult r;
    REQUIRE(pid > 0);
    const auto start = std::chrono::steady_clock::now();
    int status = 0;
    struct rusage ru {};
    for (;;) {
        pid_t w = ::wait4(pid, &status, WNOHANG, &ru);
        if (w == pid) break;
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (t > opt.timeout_seconds) {
            r.timed_out = true;
            ::kill(pid, SIGKILL);
        } else if (opt.kill_when && opt.kill_when(pid)) {
            ::kill(pid, SIGKILL);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    r.exited = WIFEXITED(status);
    r.code = r.exited ? WEXITSTATUS(status) : -1;
    r.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    r.max_rss_kb = ru.ru_maxrss;
    r.out = slurp_file(out_path);
    r.err = slurp_file(err_path);
    ::unlink(out_path.c_str());
    ::unlink(err_path.c_str());
    return r;
}

// Whether this test binary (and so the qlod binary of the same build tree) runs under AddressSanitizer.
inline bool under_asan() {
#if defined(__SANITIZE_ADDRESS__)
    return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
    return true;
#else
    return false;
#endif
#else
    return false;
#endif
}

}  // namespace qlod::test
