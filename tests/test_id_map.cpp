// SPDX-License-Identifier: MIT
// IdMap (id_map.h): insert-or-get in first-use order, growth past its reservation, against
// std::unordered_map on many keys.
#include <cstdint>
#include <random>
#include <unordered_map>

#include "id_map.h"
#include "support.h"

using namespace qlod;

TEST_CASE("IdMap: emplace inserts once and then returns the first value", "[id_map]") {
    IdMap m;
    CHECK(m.size() == 0);
    auto a = m.emplace(7, 0);
    CHECK(a.first == 0);
    CHECK(a.second);
    auto b = m.emplace(0, 1);  // key 0 is a key like any other (only kInvalid marks an empty slot)
    CHECK(b.first == 1);
    CHECK(b.second);
    auto c = m.emplace(7, 2);
    CHECK(c.first == 0);
    CHECK_FALSE(c.second);
    CHECK(m.size() == 2);
    CHECK(m.emplace(kInvalid - 1, 3).first == 3);
    CHECK(m.emplace(kInvalid - 1, 4).first == 3);
}

TEST_CASE("IdMap: exactly two slots an entry when reserved, and it grows past the reservation", "[id_map]") {
    IdMap m;
    m.reserve(1000);
    CHECK(m.bytes() == 2000 * 8);
    for (uint32_t k = 0; k < 1000; ++k) REQUIRE(m.emplace(3 * k, k).second);
    CHECK(m.bytes() == 2000 * 8);  // no growth within the reservation
    for (uint32_t k = 1000; k < 5000; ++k) REQUIRE(m.emplace(3 * k, k).second);
    CHECK(m.size() == 5000);
    CHECK(m.bytes() >= 2 * 5000 * 8);
    for (uint32_t k = 0; k < 5000; ++k) {
        const auto r = m.emplace(3 * k, 99999);
        REQUIRE_FALSE(r.second);
        REQUIRE(r.first == k);
    }
}

TEST_CASE("IdMap: the same answers as std::unordered_map on random ids", "[id_map]") {
    std::mt19937 rng(12345);
    std::uniform_int_distribution<uint32_t> id(0, 200000);  // many repeats
    IdMap m;
    m.reserve(64);
    std::unordered_map<uint32_t, uint32_t> ref;
    for (uint32_t i = 0; i < 300000; ++i) {
        const uint32_t k = id(rng);
        const auto r = m.emplace(k, uint32_t(ref.size()));
        const auto e = ref.emplace(k, uint32_t(ref.size()));
        REQUIRE(r.second == e.second);
        REQUIRE(r.first == e.first->second);
    }
    CHECK(m.size() == ref.size());
}
