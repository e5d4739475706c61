// SPDX-License-Identifier: MIT
// IndexedHeap: a 4-ary min-heap of (float key, 32-bit id) with a position column per id, so that a
// candidate's key can be raised, lowered or removed in O(log n) (STYLE.md rule 5).
//
// Why this design: QMS updates only the candidates a collapse touched (about a dozen quads per
// quad collapse), with keys that can go up or down, so it needs decrease/increase-key, which lazy
// deletion (stale entries piling up) and per-pass sorting (meshoptimizer) do not give cheaply. The
// entries keep the key beside the id so sifting never leaves the heap array; ids index one
// position column (kInvalid: not queued). Memory: 8 B per queued entry + 4 B per id, in Columns
// (no node per element, no allocation per operation once built). build() heapifies in O(n). Four
// children per node instead of two: half the depth, and the four children share a cache line (a pop
// plus nine random updates over 600k entries, the pattern of a quad collapse: 0.87 s against 1.1 s for
// the binary heap, 400k rounds).
// Ties are broken by the smaller id, so the order is deterministic.
#pragma once

#include <cstdint>

#include "column.h"

namespace qlod {

class IndexedHeap {
public:
    struct Entry {
        float key;
        uint32_t id;
    };

    // Empties the heap and sizes the position column for ids in [0, id_count).
    void reset(uint32_t id_count);
    // Adds more ids (the new ones are not queued).
    void grow_ids(uint32_t id_count);

    uint32_t id_count() const { return uint32_t(pos_.size()); }
    uint32_t size() const { return uint32_t(heap_.size()); }
    bool empty() const { return heap_.empty(); }
    bool contains(uint32_t id) const { return pos_[id] != kInvalid; }
    float key(uint32_t id) const { return heap_[pos_[id]].key; }  // id must be queued

    const Entry& top() const { return heap_[0]; }  // heap must not be empty
    Entry pop();                                   // removes and returns the smallest
    void push_or_update(uint32_t id, float key);   // inserts id, or moves it to its new key
    void remove(uint32_t id);                      // no-op when id is not queued

    // Fast initial fill: appends without ordering; call build() once before any other operation.
    void append_unordered(uint32_t id, float key);
    void build();

    // Full invariant check (heap order, position column consistent both ways); for tests.
    bool check() const;

    // Bytes held by the two columns.
    size_t bytes() const { return heap_.mapped_bytes() + pos_.mapped_bytes(); }

private:
    static constexpr uint32_t kArity = 4;
    static bool less(const Entry& a, const Entry& b) { return a.key < b.key || (a.key == b.key && a.id < b.id); }
    void sift_up(uint32_t i);
    void sift_down(uint32_t i);
    void place(uint32_t i, const Entry& e) {
        heap_[i] = e;
        pos_[e.id] = i;
    }

    Column<Entry> heap_;
    Column<uint32_t> pos_;  // heap index of each id; kInvalid when the id is not queued
};

}  // namespace qlod
