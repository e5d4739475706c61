// SPDX-License-Identifier: MIT
// ScratchBuffer<T>: a growable array of plain data for the readers' own buffers (the LineReader
// chunk, per-part face lists). Internal to formats/.
//
// Method: anonymous mmap; from 1 MiB up in whole 2 MiB units, 2 MiB aligned and advised
// MADV_HUGEPAGE. Growing maps a larger one and copies size() elements (rare: buffers are reused). First
// touches of fresh 4 KiB pages cost a page fault each, which on virtual machines is slower than
// parsing the bytes; transparent huge pages (when the kernel offers them) take 512 times fewer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>

#include <sys/mman.h>

#include "column.h"

namespace qlod {

template <class T>
class ScratchBuffer {
    static_assert(std::is_trivially_copyable_v<T>, "scratch buffers hold plain data only");

public:
    ScratchBuffer() = default;
    ~ScratchBuffer() { release(); }
    ScratchBuffer(const ScratchBuffer&) = delete;
    ScratchBuffer& operator=(const ScratchBuffer&) = delete;
    ScratchBuffer(ScratchBuffer&& o) noexcept { swap(o); }
    ScratchBuffer& operator=(ScratchBuffer&& o) noexcept {
        if (this != &o) {
            release();
            swap(o);
        }
        return *this;
    }

    T* data() { return data_; }
    const T* data() const { return data_; }
    size_t size() const { return size_; }
    size_t capacity() const { return cap_; }
    bool empty() const { return size_ == 0; }
    void clear() { size_ = 0; }
    T& operator[](size_t i) { return data_[i]; }
    const T& operator[](size_t i) const { return data_[i]; }

    // Room for n more elements; returns where they go (size() grows by n). Aborts when memory runs out, as Column does.
    T* extend(size_t n) {
        if (size_ + n > cap_) reserve(size_ + n);
        T* p = data_ + size_;
        size_ += n;
        return p;
    }
    void push_back(const T& v) { *extend(1) = v; }
    // Shrinks size() (after extend() took more than was used).
    void resize_down(size_t n) { size_ = n < size_ ? n : size_; }

    void reserve(size_t n) {
        if (n <= cap_) return;
        size_t want = cap_ * 2 > n ? cap_ * 2 : n;
        // Small buffers: plain pages (a huge page would be zeroed whole for a few bytes).
        const bool huge = want * sizeof(T) >= kHuge / 2;
        const size_t unit = huge ? kHuge : 4096;
        const size_t bytes = (want * sizeof(T) + unit - 1) / unit * unit;
        // Large ones: a fresh 2 MiB aligned mapping (over-allocate, trim both ends).
        const size_t raw = huge ? bytes + kHuge : bytes;
        void* m = ::mmap(nullptr, raw, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (m == MAP_FAILED) column_out_of_memory("", errno);
        void* p = m;
        if (huge) {
            const uintptr_t a = (reinterpret_cast<uintptr_t>(m) + kHuge - 1) & ~uintptr_t(kHuge - 1);
            const size_t head = a - reinterpret_cast<uintptr_t>(m);
            if (head) ::munmap(m, head);
            if (raw - head > bytes) ::munmap(reinterpret_cast<char*>(a) + bytes, raw - head - bytes);
            p = reinterpret_cast<void*>(a);
            ::madvise(p, bytes, MADV_HUGEPAGE);
        }
        // The old contents (size() elements) move over.
        if (base_) {
            std::memcpy(p, base_, size_ * sizeof(T));
            ::munmap(base_, mapped_);
        }
        base_ = p;
        mapped_ = bytes;
        data_ = static_cast<T*>(p);
        cap_ = bytes / sizeof(T);
    }

    void release() {
        if (base_) ::munmap(base_, mapped_);
        base_ = nullptr;
        data_ = nullptr;
        size_ = cap_ = mapped_ = 0;
    }

private:
    void swap(ScratchBuffer& o) noexcept {
        std::swap(base_, o.base_);
        std::swap(data_, o.data_);
        std::swap(size_, o.size_);
        std::swap(cap_, o.cap_);
        std::swap(mapped_, o.mapped_);
    }
    static constexpr size_t kHuge = size_t(2) << 20;
    void* base_ = nullptr;
    T* data_ = nullptr;
    size_t size_ = 0, cap_ = 0, mapped_ = 0;
};

}  // namespace qlod
