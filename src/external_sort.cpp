// SPDX-License-Identifier: MIT
// The untyped run files of ExternalSorter (external_sort.h): append with write(2), read with
// pread(2), unlinked when closed. A full scratch disk comes back as ScratchDir::write_error.
#include "external_sort.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

namespace qlod::detail {

Status RunFile::create(ScratchDir& dir, const std::string& name) {
    close();
    dir_ = &dir;
    path_ = dir.file(name);
    what_ = "sort run file " + name;
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd_ < 0) return dir.write_error(errno, what_);
    size_ = 0;
    return Status::ok();
}

Status RunFile::append(const void* data, size_t bytes) {
    const char* p = static_cast<const char*>(data);
    while (bytes > 0) {
        ssize_t n = ::write(fd_, p, bytes);
        if (n < 0) {
            if (errno == EINTR) continue;
            return dir_->write_error(errno, what_);
        }
        if (n == 0) return dir_->write_error(ENOSPC, what_);
        p += n;
        bytes -= size_t(n);
        size_ += uint64_t(n);
    }
    return Status::ok();
}

Status RunFile::read(uint64_t offset, void* data, size_t bytes) const {
    char* p = static_cast<char*>(data);
    while (bytes > 0) {
        ssize_t n = ::pread(fd_, p, bytes, off_t(offset));
        if (n < 0) {
            if (errno == EINTR) continue;
            return Status::io(path_ + ": cannot read back: " + std::strerror(errno));
        }
        if (n == 0) return Status::io(path_ + ": cannot read back: file shorter than written");
        p += n;
        bytes -= size_t(n);
        offset += uint64_t(n);
    }
    return Status::ok();
}

void RunFile::close() {
    if (fd_ >= 0) {
        ::close(fd_);
        ::unlink(path_.c_str());
    }
    fd_ = -1;
    size_ = 0;
}

}  // namespace qlod::detail
