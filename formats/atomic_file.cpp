// SPDX-License-Identifier: MIT
// AtomicFile: temporary file + fsync + rename. See atomic_file.h.
#include "atomic_file.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <atomic>
#include <chrono>
#include <cstdio>

namespace qlod {

namespace {

// Directory part of path ("." when there is none) and the file name.
void split_path(const std::string& path, std::string& dir, std::string& name) {
    size_t slash = path.find_last_of('/');
    if (slash == std::string::npos) {
        dir = ".";
        name = path;
    } else {
        dir = slash == 0 ? "/" : path.substr(0, slash);
        name = path.substr(slash + 1);
    }
}

// A name for the temporary that no other writer uses: pid, a counter and the clock.
std::string temp_name(const std::string& dir, const std::string& name, unsigned attempt) {
    static std::atomic<unsigned> counter{0};
    unsigned long long salt = (unsigned long long)std::chrono::steady_clock::now().time_since_epoch().count();
    char tag[64];
    std::snprintf(tag, sizeof(tag), ".%ld.%u.%llx.tmp", long(::getpid()), counter++ + attempt, salt & 0xffffff);
    return (dir == "/" ? std::string() : dir) + "/." + name + tag;
}

}  // namespace

AtomicFile::~AtomicFile() { discard(); }

Status AtomicFile::open(const std::string& path) {
    discard();
    path_ = path;
    status_ = Status::ok();
    std::string dir, name;
    split_path(path, dir, name);
    if (name.empty()) return status_ = Status::io(path + ": cannot write: the path names a directory");
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
        return status_ = Status::io(path + ": cannot write: is a directory");
    // O_EXCL with a fresh name; mode 0666 lets the umask decide, as for any new file.
    for (unsigned attempt = 0; fd_ < 0; ++attempt) {
        temp_ = temp_name(dir, name, attempt);
        fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd_ < 0 && (errno != EEXIST || attempt > 100)) {
            int err = errno;
            temp_.clear();
            return status_ = Status::io(path + ": cannot create a file in " + dir + ": " + std::strerror(err));
        }
    }
    buf_.reserve(kBufferBytes);
    return Status::ok();
}

void AtomicFile::fail(const char* what) {
    if (status_) status_ = Status::io(path_ + ": " + what + ": " + std::strerror(errno));
}

bool AtomicFile::flush() {
    if (!status_ || fd_ < 0) return false;
    const char* p = buf_.data();
    size_t left = buf_.size();
    while (left > 0) {
        ssize_t put = ::write(fd_, p, left);
        if (put < 0) {
            if (errno == EINTR) continue;
            fail("cannot write");
            return false;
        }
        p += put;
        left -= size_t(put);
    }
    buf_.clear();
    return true;
}

void AtomicFile::write(const void* data, size_t n) {
    if (!status_ || fd_ < 0) return;
    const char* p = static_cast<const char*>(data);
    while (n > 0) {
        size_t room = kBufferBytes - buf_.size();
        size_t k = n < room ? n : room;
        buf_.append(p, k);
        p += k;
        n -= k;
        if (buf_.size() == kBufferBytes && !flush()) return;
    }
}

Status AtomicFile::commit() {
    if (fd_ < 0 && status_) status_ = Status::io(path_ + ": cannot write: the file was not opened");
    if (status_ && flush() && ::fsync(fd_) != 0) fail("cannot write (fsync)");
    if (status_) {
        int fd = fd_;
        fd_ = -1;
        if (::close(fd) != 0) fail("cannot write (close)");
    }
    if (status_ && ::rename(temp_.c_str(), path_.c_str()) != 0) fail("cannot rename the finished file into place");
    if (!status_) {
        discard();
        return status_;
    }
    temp_.clear();
    std::string dir, name;
    split_path(path_, dir, name);
    int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
    return Status::ok();
}

void AtomicFile::discard() {
    if (fd_ >= 0) {
        ::close(fd_);
        fd_ = -1;
    }
    if (!temp_.empty()) {
        ::unlink(temp_.c_str());
        temp_.clear();
    }
    buf_.clear();
}

}  // namespace qlod
