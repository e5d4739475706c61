// SPDX-License-Identifier: MIT
// IdMap: a map from 32-bit ids to 32-bit values that only grows (insert-or-get), for renumbering the
// elements a block copies out of the whole store (block_simplify.cpp run_block: global vertex, UV and
// normal ids to the sub-store's local ones, in first-use order).
//
// Method: open addressing with linear probing over an array of (key, value) pairs, the key kInvalid
// marking an empty slot, a multiplicative (Fibonacci) hash of the key picking the first slot; reserve(n)
// makes exactly 2 n slots and the array doubles when it would pass half full. 8 bytes a slot: 16 bytes an
// entry when reserved right, where std::unordered_map takes about 48 (a node per entry and a bucket
// pointer). The memory budget sizes the blocks from these bytes (block_bytes_per_quad), so a leaner map
// gives larger blocks at the same --memory. References: Knuth, TAOCP vol. 3, 6.4 (linear probing,
// multiplicative hashing); Lemire 2019, "Fast random integer generation in an interval" (the range map).
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "column.h"  // kInvalid

namespace qlod {

class IdMap {
public:
    // Room for n entries without growing: exactly 2 n slots (any size, not a power of two).
    void reserve(size_t n) {
        if (2 * n > slots_.size()) rehash(std::max<size_t>(16, 2 * n));
    }
    // The value of key, inserting `value` first when key is absent; second: whether it was inserted.
    // key must not be kInvalid.
    std::pair<uint32_t, bool> emplace(uint32_t key, uint32_t value) {
        if (2 * (count_ + 1) > slots_.size()) rehash(slots_.empty() ? 16 : 2 * slots_.size());
        const size_t cap = slots_.size();
        for (size_t i = slot_of(key);; i = i + 1 == cap ? 0 : i + 1) {
            Slot& s = slots_[i];
            if (s.key == key) return {s.value, false};
            if (s.key == kInvalid) {
                s = {key, value};
                ++count_;
                return {value, true};
            }
        }
    }
    // Empty again; keeps up to 2^16 slots for the next use, frees a larger array.
    void clear() {
        if (slots_.size() > (size_t(1) << 16)) {
            std::vector<Slot>().swap(slots_);
        } else {
            std::fill(slots_.begin(), slots_.end(), Slot{});
        }
        count_ = 0;
    }
    size_t size() const { return count_; }
    size_t bytes() const { return slots_.capacity() * sizeof(Slot); }

private:
    struct Slot {
        uint32_t key = kInvalid, value = 0;
    };
    // The hash (Fibonacci: the key times 2^32 / golden ratio) scaled onto [0, slots) by a multiply-shift
    // (Lemire's fast range), so the array need not be a power of two.
    size_t slot_of(uint32_t key) const { return size_t((uint64_t(key * 0x9E3779B1u) * slots_.size()) >> 32); }
    void rehash(size_t cap) {
        std::vector<Slot> old;
        old.swap(slots_);
        slots_.assign(cap, Slot{});
        count_ = 0;
        for (const Slot& s : old)
            if (s.key != kInvalid) emplace(s.key, s.value);
    }
    std::vector<Slot> slots_;
    size_t count_ = 0;
};

}  // namespace qlod
