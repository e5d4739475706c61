// SPDX-License-Identifier: MIT
// Column<T>: one fixed-width array of plain data, backed either by anonymous memory or by a
// memory-mapped file, so that the same store runs in core and out of core (STYLE.md rule 4).
//
// Method: the bytes live in one mmap. Anonymous columns grow with mremap; file columns grow with
// ftruncate + posix_fallocate + mremap (blocks allocated as the file grows, so a full disk is an error
// at the growth, never a SIGBUS at a later store). A file column starts with a 4096-byte versioned header (magic, version,
// element size, count, a tag naming the column); the elements follow, page-aligned, so a column
// reopened after a crash or by a later phase is checked before it is trusted. Capacity grows
// geometrically, so push_back is amortised O(1). New elements are zero-filled (fresh pages).
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "status.h"

namespace qlod {

constexpr uint32_t kInvalid = ~0u;

// The untyped part: one mapping, its backing and its header.
class ColumnBuffer {
public:
    static constexpr uint32_t kVersion = 1;
    static constexpr size_t kHeaderBytes = 4096;

    ColumnBuffer() = default;
    ~ColumnBuffer();
    ColumnBuffer(ColumnBuffer&& o) noexcept { swap(o); }
    ColumnBuffer& operator=(ColumnBuffer&& o) noexcept {
        if (this != &o) { release(); swap(o); }
        return *this;
    }
    ColumnBuffer(const ColumnBuffer&) = delete;
    ColumnBuffer& operator=(const ColumnBuffer&) = delete;

    // Creates a file-backed buffer at path (truncating it) holding count zeroed elements.
    Status create_file(const std::string& path, size_t elem_size, size_t count, const char* tag);
    // Reopens a file written by create_file; checks magic, version, element size and length.
    Status open_file(const std::string& path, size_t elem_size, const char* tag);
    // Grows (or shrinks) to count elements; new ones are zero. Returns false when out of memory/disk.
    bool resize(size_t count);
    bool reserve(size_t count);
    // Gives back the capacity beyond size() (one page at least stays mapped). False when remapping fails.
    bool shrink_to_fit();
    // Writes the header's count and msyncs a file-backed buffer.
    Status sync();
    // Unmaps; a file-backed buffer keeps its file (remove it yourself if it was scratch).
    void release();
    // File-backed: asks the kernel to read the pages of elements [i0, i1) in the background
    // (MADV_WILLNEED), so that a sweep over a column advised MADV_RANDOM does not fault page by page.
    // In memory: nothing.
    void willneed(size_t i0, size_t i1) const;

    void* data() const { return data_; }
    size_t size() const { return count_; }
    size_t capacity() const { return capacity_; }
    size_t elem_size() const { return elem_size_; }
    bool file_backed() const { return fd_ >= 0; }
    const std::string& path() const { return path_; }
    // Bytes mapped (header included): what the column costs in memory or on disk.
    size_t mapped_bytes() const { return mapped_; }

    void set_elem_size(size_t s) { assert(mapped_ == 0 || s == elem_size_); elem_size_ = s; }

private:
    void swap(ColumnBuffer& o) noexcept {
        std::swap(base_, o.base_); std::swap(data_, o.data_); std::swap(count_, o.count_);
        std::swap(capacity_, o.capacity_); std::swap(elem_size_, o.elem_size_);
        std::swap(mapped_, o.mapped_); std::swap(fd_, o.fd_); std::swap(path_, o.path_);
        std::swap(written_, o.written_);
    }
    bool remap(size_t capacity);
    void write_header();

    char* base_ = nullptr;   // start of the mapping (the header for files)
    void* data_ = nullptr;   // first element
    size_t count_ = 0;
    size_t capacity_ = 0;
    size_t elem_size_ = 1;
    size_t mapped_ = 0;
    size_t written_ = 0;     // elements at and above this were never in use since they were mapped: still zero
    int fd_ = -1;
    std::string path_;
};

template <class T>
class Column {
    static_assert(std::is_trivially_copyable_v<T>, "columns hold plain data only");

public:
    Column() { buf_.set_elem_size(sizeof(T)); }
    explicit Column(size_t n) : Column() { resize(n); }
    Column(size_t n, const T& value) : Column() { assign(n, value); }

    Status create_file(const std::string& path, size_t count, const char* tag) {
        return buf_.create_file(path, sizeof(T), count, tag);
    }
    Status open_file(const std::string& path, const char* tag) { return buf_.open_file(path, sizeof(T), tag); }
    Status sync() { return buf_.sync(); }
    void release() { buf_.release(); }
    void willneed(size_t i0, size_t i1) const { buf_.willneed(i0, i1); }

    T* data() { return static_cast<T*>(buf_.data()); }
    const T* data() const { return static_cast<const T*>(buf_.data()); }
    size_t size() const { return buf_.size(); }
    bool empty() const { return buf_.size() == 0; }
    size_t capacity() const { return buf_.capacity(); }
    bool file_backed() const { return buf_.file_backed(); }
    size_t mapped_bytes() const { return buf_.mapped_bytes(); }

    T& operator[](size_t i) { assert(i < size()); return data()[i]; }
    const T& operator[](size_t i) const { assert(i < size()); return data()[i]; }
    T* begin() { return data(); }
    T* end() { return data() + size(); }
    const T* begin() const { return data(); }
    const T* end() const { return data() + size(); }
    T& back() { assert(!empty()); return data()[size() - 1]; }

    // Throw ColumnSpaceError when memory or disk runs out; use try_resize to handle it in place.
    void resize(size_t n) { check(buf_.resize(n)); }
    bool try_resize(size_t n) { return buf_.resize(n); }
    void reserve(size_t n) { check(buf_.reserve(n)); }
    void shrink_to_fit() { check(buf_.shrink_to_fit()); }
    void clear() { buf_.resize(0); }
    void assign(size_t n, const T& value) {
        resize(n);
        for (size_t i = 0; i < n; ++i) data()[i] = value;
    }
    // `value` may be an element of this column (c.push_back(c[i])): it is copied before the column grows,
    // which can move the data (as std::vector guarantees; block_simplify's fan split relies on it).
    void push_back(const T& value) {
        const T copy = value;
        size_t n = size();
        if (n == capacity()) reserve(n < 16 ? 16 : n + n / 2);
        check(buf_.resize(n + 1));
        data()[n] = copy;
    }

private:
    void check(bool ok) const;
    ColumnBuffer buf_;
};

// Thrown when a column cannot grow: anonymous memory exhausted, or a file column's disk full. Callers
// that can report it (the readers filling file-backed soups, the command line) catch it and turn it into
// a Status or an exit code; the message names the column file and the system's reason.
class ColumnSpaceError : public std::runtime_error {
public:
    ColumnSpaceError(const std::string& what, bool on_disk, int err)
        : std::runtime_error(what), on_disk_(on_disk), err_(err) {}
    bool on_disk() const { return on_disk_; }  // a file column (disk full), not anonymous memory
    int error() const { return err_; }         // the errno value

private:
    bool on_disk_;
    int err_;
};

// Throws ColumnSpaceError for the column at path ("" for anonymous memory) with errno value err.
[[noreturn]] void column_out_of_memory(const std::string& path, int err);

template <class T>
void Column<T>::check(bool ok) const {
    if (!ok) column_out_of_memory(buf_.path(), errno);
}

}  // namespace qlod
