// SPDX-License-Identifier: MIT
// ScratchDir: unique scratch directories removed on destruction, error and SIGINT/SIGTERM. See
// scratch_dir.h. The process-wide table below is what the signal handler reads: fixed slots of
// preallocated paths, each published by an atomic state only once its bytes are written.
#include "scratch_dir.h"

#include <atomic>
#include <cassert>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <sys/file.h>
#include <sys/stat.h>
#include <ctime>
#include <unistd.h>

#include <spdlog/spdlog.h>

namespace qlod {

namespace {

constexpr int kDirs = 64;
constexpr int kFiles = 1024;
constexpr size_t kPathBytes = 512;

struct Slot {
    std::atomic<int> state{0};  // 0 free, 1 being written, 2 published
    int dir = -1;               // for a file: the index of its directory slot
    char path[kPathBytes];
};

Slot g_dirs[kDirs];
Slot g_files[kFiles];

int claim(Slot* table, int n, const std::string& path, int dir) {
    if (path.size() + 1 > kPathBytes) return -1;
    for (int i = 0; i < n; ++i) {
        int expected = 0;
        if (!table[i].state.compare_exchange_strong(expected, 1)) continue;
        std::memcpy(table[i].path, path.c_str(), path.size() + 1);
        table[i].dir = dir;
        table[i].state.store(2);
        return i;
    }
    return -1;
}

// Async-signal-safe: unlink and rmdir over published paths, then the default action again. A file named
// in a subdirectory ("pass4/he_vert.col", block_simplify's passes) takes its directory with it: rmdir of
// each file's parent, walking up the path but never to its scratch directory or above, before the
// scratch directories themselves.
extern "C" void on_fatal_signal(int sig) {
    for (Slot& f : g_files)
        if (f.state.load() == 2) ::unlink(f.path);
    for (Slot& f : g_files) {
        if (f.state.load() != 2 || f.dir < 0 || f.dir >= kDirs || g_dirs[f.dir].state.load() != 2) continue;
        const size_t root = std::strlen(g_dirs[f.dir].path);
        char parent[kPathBytes];
        std::memcpy(parent, f.path, kPathBytes);
        for (;;) {
            char* slash = std::strrchr(parent, '/');
            if (!slash || size_t(slash - parent) <= root) break;  // the scratch directory: left to the loop below
            *slash = '\0';
            if (::rmdir(parent) != 0) break;  // not empty: stop
        }
    }
    for (Slot& d : g_dirs)
        if (d.state.load() == 2) ::rmdir(d.path);
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

void install_handlers() {
    for (int sig : {SIGINT, SIGTERM}) {
        struct sigaction old {};
        if (sigaction(sig, nullptr, &old) != 0) continue;
        if (old.sa_handler != SIG_DFL) continue;  // ignored or handled by the program: leave it so
        struct sigaction sa {};
        sa.sa_handler = on_fatal_signal;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = 0;
        sigaction(sig, &sa, nullptr);
    }
}

}  // namespace

int ScratchDir::remove_stale(const std::string& parent, int min_age_seconds) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::directory_iterator it(parent.empty() ? fs::path(".") : fs::path(parent), ec), end;
    int removed = 0;
    const time_t now = ::time(nullptr);
    for (; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.rfind("qlod-scratch-", 0) != 0) continue;
        const std::string lock = (it->path() / ".lock").string();
        struct stat st {};
        if (::stat(lock.c_str(), &st) != 0 || now - st.st_mtime < min_age_seconds) continue;
        const int fd = ::open(lock.c_str(), O_RDWR | O_CLOEXEC);
        if (fd < 0) continue;  // not ours to remove
        if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {  // its owner is dead
            std::error_code rec;
            fs::remove_all(it->path(), rec);
            if (rec) {
                spdlog::warn("{}: stale scratch directory not removed: {}", it->path().string(), rec.message());
            } else {
                spdlog::info("{}: removed the scratch directory of a process that was killed", it->path().string());
                ++removed;
            }
        }
        ::close(fd);
    }
    return removed;
}

Status ScratchDir::create(const std::string& parent) {
    remove();
    std::string base = parent.empty() ? std::string(".") : parent;
    while (base.size() > 1 && base.back() == '/') base.pop_back();
    remove_stale(base, 60);
    std::string templ = base + "/qlod-scratch-XXXXXX";
    std::string buf = templ;
    if (!::mkdtemp(buf.data()))
        return Status::io(base + ": cannot make a scratch directory: " + std::strerror(errno));
    path_ = buf;
    install_handlers();  // each time: a handler the program set since is left alone
    slot_base_ = claim(g_dirs, kDirs, path_, -1);
    if (slot_base_ < 0) spdlog::warn("{}: too many scratch directories to clean up on a signal", path_);
    const std::string lock = file(".lock");
    lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    if (lock_fd_ < 0 || ::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
        const Status st = write_error(errno, "its lock file");
        remove();
        return st;
    }
    return Status::ok();
}

std::string ScratchDir::file(const std::string& name) {
    assert(exists());
    std::string p = path_ + "/" + name;
    // A name recorded twice keeps one slot.
    for (Slot& f : g_files)
        if (f.state.load() == 2 && f.dir == slot_base_ && std::strcmp(f.path, p.c_str()) == 0) return p;
    if (claim(g_files, kFiles, p, slot_base_) < 0)
        spdlog::warn("{}: not recorded for cleanup on a signal (table full or path too long)", p);
    return p;
}

void ScratchDir::remove() {
    if (path_.empty()) return;
    // Unpublish first, so a signal arriving now does not race the removal below.
    for (Slot& f : g_files)
        if (f.state.load() == 2 && f.dir == slot_base_ && std::strncmp(f.path, path_.c_str(), path_.size()) == 0)
            f.state.store(0);
    if (slot_base_ >= 0) g_dirs[slot_base_].state.store(0);
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
    if (ec) spdlog::warn("{}: scratch directory not removed: {}", path_, ec.message());
    if (lock_fd_ >= 0) ::close(lock_fd_);
    lock_fd_ = -1;
    path_.clear();
    slot_base_ = -1;
}

Status ScratchDir::write_error(int err, const std::string& what) const {
    if (err == ENOSPC || err == EDQUOT)
        return Status::io(path_ + ": no space left on device (scratch directory) while writing " + what);
    return Status::io(path_ + ": cannot write " + what + " in the scratch directory: " + std::strerror(err));
}

Status ScratchDir::reserve_on_disk(const std::string& path, const std::string& what) const {
    int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) return write_error(errno, what);
    struct stat st {};
    int err = 0;
    if (fstat(fd, &st) != 0) err = errno;
    else if (st.st_size > 0) err = posix_fallocate(fd, 0, st.st_size);
    ::close(fd);
    if (err) return write_error(err, what + " (" + std::to_string(uint64_t(st.st_size)) + " bytes)");
    return Status::ok();
}

std::string ScratchDir::default_parent(const std::string& output) {
    std::filesystem::path p(output);
    std::filesystem::path dir = p.parent_path();
    return dir.empty() ? std::string(".") : dir.string();
}

}  // namespace qlod
