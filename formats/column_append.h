// SPDX-License-Identifier: MIT
// Appender<T>: fast appends to a Column<T> for the readers, written through data(); finish() trims
// the column to the elements appended. Internal to formats/.
// Method: the column's size runs ahead of the appended count by at most kStep elements (by as many
// as it holds while smaller; its capacity grows geometrically inside Column), so only pages about
// to be written are touched (Column zero-fills what resize() adds).
#pragma once

#include <cstddef>

#include "column.h"

namespace qlod {

template <class T>
class Appender {
public:
    explicit Appender(Column<T>& column) : c_(column), n_(column.size()) {}
    void push(const T& v) {
        if (n_ == c_.size()) grow(n_ + 1);
        c_.data()[n_++] = v;
    }
    // Makes room for at least k more elements without changing size().
    void reserve_more(size_t k) {
        if (n_ + k > c_.size()) grow(n_ + k);
    }
    // Counts k elements written directly through data() after reserve_more(k).
    void advance(size_t k) { n_ += k; }
    size_t size() const { return n_; }
    T* data() { return c_.data(); }
    void finish() { c_.resize(n_); }

private:
    static constexpr size_t kStep = size_t(1) << 16;
    void grow(size_t need) {
        const size_t step = n_ < 1024 ? 1024 : n_ < kStep ? n_ : kStep;  // small files stay small
        c_.resize(need > n_ + step ? need : n_ + step);
    }
    Column<T>& c_;
    size_t n_;
};

}  // namespace qlod
