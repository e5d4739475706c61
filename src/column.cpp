// SPDX-License-Identifier: MIT
// Column backings: anonymous mmap or a mapped file with a versioned header. See column.h.
#include "column.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

namespace qlod {

namespace {

constexpr char kMagic[8] = {'Q', 'L', 'O', 'D', 'C', 'O', 'L', '\0'};

struct FileHeader {
    char magic[8];
    uint32_t version;
    uint32_t elem_size;
    uint64_t count;
    char tag[32];
};
static_assert(sizeof(FileHeader) <= ColumnBuffer::kHeaderBytes);

size_t page_round(size_t bytes) {
    const size_t page = 4096;
    return (bytes + page - 1) / page * page;
}

std::string errno_text() { return std::strerror(errno); }

}  // namespace

[[noreturn]] void column_out_of_memory(const std::string& path, int err) {
    throw ColumnSpaceError(path.empty() ? "out of memory while growing a column (" + std::string(std::strerror(err)) + ")"
                                        : path + ": cannot grow the column file: " + std::strerror(err),
                           !path.empty(), err);
}

ColumnBuffer::~ColumnBuffer() { release(); }

void ColumnBuffer::release() {
    if (base_) {
        if (fd_ >= 0) write_header();
        munmap(base_, mapped_);
    }
    if (fd_ >= 0) close(fd_);
    base_ = nullptr;
    data_ = nullptr;
    count_ = capacity_ = mapped_ = written_ = 0;
    fd_ = -1;
    path_.clear();
}

void ColumnBuffer::write_header() {
    auto* h = reinterpret_cast<FileHeader*>(base_);
    std::memcpy(h->magic, kMagic, sizeof(kMagic));
    h->version = kVersion;
    h->elem_size = uint32_t(elem_size_);
    h->count = count_;
}

bool ColumnBuffer::remap(size_t capacity) {
    const size_t header = fd_ >= 0 ? kHeaderBytes : 0;
    size_t bytes = page_round(header + capacity * elem_size_);
    if (bytes == 0) bytes = 4096;
    if (fd_ >= 0) {
        // The new blocks are allocated now: a full disk fails here, not as a SIGBUS on a later store.
        const size_t old = base_ ? mapped_ : 0;
        if (ftruncate(fd_, off_t(bytes)) != 0) return false;
        if (bytes > old) {
            const int rc = posix_fallocate(fd_, off_t(old), off_t(bytes - old));
            if (rc != 0 && rc != EOPNOTSUPP && rc != EINVAL) {
                if (ftruncate(fd_, off_t(old)) != 0) {}  // give the blocks back; the error is rc
                errno = rc;
                return false;
            }
        }
    }
    void* p;
    if (!base_) {
        p = fd_ >= 0 ? mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, 0)
                     : mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    } else {
        p = mremap(base_, mapped_, bytes, MREMAP_MAYMOVE);
    }
    if (p == MAP_FAILED) return false;
    base_ = static_cast<char*>(p);
    mapped_ = bytes;
    data_ = base_ + header;
    capacity_ = (bytes - header) / elem_size_;
    written_ = std::min(written_, capacity_);  // what a shrink cut off comes back as fresh zero pages
    return true;
}

bool ColumnBuffer::reserve(size_t count) {
    if (count <= capacity_ && base_) return true;
    return remap(count);
}

bool ColumnBuffer::shrink_to_fit() {
    if (!base_ || count_ >= capacity_) return true;
    return remap(count_);
}

bool ColumnBuffer::resize(size_t count) {
    if (count > capacity_ || !base_) {
        size_t want = count > capacity_ ? std::max(count, capacity_ + capacity_ / 2) : count;
        if (!reserve(want)) return false;
    }
    // Elements between the old and new count may hold data from before a shrink: zero them. Those never
    // used since they were mapped are fresh zero pages: left untouched, so growing a large column does not
    // dirty (or, for a file, write back) pages nobody wrote.
    const size_t stale = std::min(count, written_);
    if (stale > count_) std::memset(static_cast<char*>(data_) + count_ * elem_size_, 0, (stale - count_) * elem_size_);
    count_ = count;
    written_ = std::max(written_, count);
    return true;
}

Status ColumnBuffer::create_file(const std::string& path, size_t elem_size, size_t count, const char* tag) {
    release();
    elem_size_ = elem_size;
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) return Status::io(path + ": cannot create column file: " + errno_text());
    path_ = path;
    if (!remap(count)) {
        std::string why = errno_text();
        release();
        return Status::io(path + ": cannot size column file: " + why);
    }
    auto* h = reinterpret_cast<FileHeader*>(base_);
    std::memset(h, 0, sizeof(FileHeader));
    std::snprintf(h->tag, sizeof(h->tag), "%s", tag ? tag : "");
    count_ = written_ = count;
    write_header();
    return Status::ok();
}

Status ColumnBuffer::open_file(const std::string& path, size_t elem_size, const char* tag) {
    release();
    elem_size_ = elem_size;
    int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) return Status::io(path + ": cannot open column file: " + errno_text());
    struct stat st {};
    if (fstat(fd, &st) != 0 || size_t(st.st_size) < kHeaderBytes) {
        close(fd);
        return Status::bad_input(path + ": byte 0: column file shorter than its header");
    }
    FileHeader h{};
    if (pread(fd, &h, sizeof(h), 0) != ssize_t(sizeof(h))) {
        close(fd);
        return Status::io(path + ": cannot read column header: " + errno_text());
    }
    std::string why;
    if (std::memcmp(h.magic, kMagic, sizeof(kMagic)) != 0) why = "not a qlod column file (bad magic)";
    else if (h.version != kVersion) why = "column version " + std::to_string(h.version) + ", expected " + std::to_string(kVersion);
    else if (h.elem_size != elem_size) why = "element size " + std::to_string(h.elem_size) + ", expected " + std::to_string(elem_size);
    else if (tag && std::strncmp(h.tag, tag, sizeof(h.tag)) != 0) why = std::string("column tag '") + h.tag + "', expected '" + tag + "'";
    else if (kHeaderBytes + h.count * elem_size > size_t(st.st_size)) why = "count " + std::to_string(h.count) + " runs past the end of the file";
    if (!why.empty()) {
        close(fd);
        return Status::bad_input(path + ": byte 0: " + why);
    }
    void* p = mmap(nullptr, size_t(st.st_size), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED) {
        close(fd);
        return Status::io(path + ": cannot map column file: " + errno_text());
    }
    fd_ = fd;
    path_ = path;
    base_ = static_cast<char*>(p);
    mapped_ = size_t(st.st_size);
    data_ = base_ + kHeaderBytes;
    capacity_ = (mapped_ - kHeaderBytes) / elem_size_;
    count_ = h.count;
    written_ = capacity_;  // the file may hold anything beyond its count
    return Status::ok();
}

void ColumnBuffer::willneed(size_t i0, size_t i1) const {
    i1 = std::min(i1, count_);
    if (fd_ < 0 || i0 >= i1) return;
    const uintptr_t page = 4096;
    const uintptr_t a = reinterpret_cast<uintptr_t>(static_cast<const char*>(data_) + i0 * elem_size_) & ~(page - 1);
    const uintptr_t b = reinterpret_cast<uintptr_t>(static_cast<const char*>(data_) + i1 * elem_size_);
    madvise(reinterpret_cast<void*>(a), size_t(b - a), MADV_WILLNEED);  // advice: a failure changes nothing
}

Status ColumnBuffer::sync() {
    if (fd_ < 0 || !base_) return Status::ok();
    write_header();
    if (msync(base_, mapped_, MS_SYNC) != 0) return Status::io(path_ + ": cannot sync column file: " + errno_text());
    return Status::ok();
}

}  // namespace qlod
