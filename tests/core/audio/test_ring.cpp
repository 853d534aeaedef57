// SPDX-License-Identifier: MIT
// Ring<T, N> against a std::deque oracle: random pushes, windows and clears.
#include <doctest/doctest.h>

#include <cstdint>
#include <deque>

#include "earshot/container/ring.hpp"
#include "lcg.hpp"

namespace {
using support::Lcg;
// The last `window` values pushed, oldest at the front.
struct DequeRing {
    int window;
    std::deque<int> values;
    void push(int v) {
        values.push_back(v);
        if (static_cast<int>(values.size()) > window) {
            values.pop_front();
        }
    }
};

template <int N>
void checkSame(const earshot::Ring<int, N>& ring, const DequeRing& oracle) {
    const int n = static_cast<int>(oracle.values.size());
    REQUIRE(ring.size() == n);
    CHECK(ring.window() == oracle.window);
    CHECK(ring.empty() == (n == 0));
    CHECK(ring.full() == (n == oracle.window));
    for (int i = 0; i < n; ++i) {
        CHECK(ring[i] == oracle.values[static_cast<std::size_t>(i)]);
        CHECK(ring.fromNewest(i) == oracle.values[static_cast<std::size_t>(n - 1 - i)]);
    }
    // The storage slots hold the same values (as a multiset).
    long long slotSum = 0;
    long long oracleSum = 0;
    for (int i = 0; i < n; ++i) {
        slotSum += ring.slot(i);
        oracleSum += oracle.values[static_cast<std::size_t>(i)];
    }
    CHECK(slotSum == oracleSum);
}
}  // namespace

TEST_CASE("Ring: a full-capacity ring keeps the last N values, oldest first") {
    earshot::Ring<int, 5> ring;
    DequeRing oracle{5, {}};
    CHECK(earshot::Ring<int, 5>::capacity() == 5);
    checkSame(ring, oracle);
    for (int v = 0; v < 23; ++v) {
        ring.push(v);
        oracle.push(v);
        checkSame(ring, oracle);
    }
    CHECK(ring[0] == 18);
    CHECK(ring.fromNewest(0) == 22);
}

TEST_CASE("Ring: runtime windows are clamped to [1, N]") {
    earshot::Ring<int, 8> ring(0);
    CHECK(ring.window() == 1);
    ring.setWindow(99);
    CHECK(ring.window() == 8);
    ring.setWindow(-3);
    CHECK(ring.window() == 1);
    ring.push(4);
    ring.push(7);
    CHECK(ring.size() == 1);
    CHECK(ring[0] == 7);
}

TEST_CASE("Ring: random pushes, windows and clears against a deque") {
    Lcg rng{12345};
    earshot::Ring<int, 37> ring;
    DequeRing oracle{37, {}};
    for (int step = 0; step < 20000; ++step) {
        const int action = rng.below(100);
        if (action == 0) {
            const int w = 1 + rng.below(37);
            ring.setWindow(w);
            oracle = DequeRing{w, {}};
        } else if (action == 1) {
            ring.clear();
            oracle.values.clear();
        } else {
            const int v = rng.below(1000000) - 500000;
            ring.push(v);
            oracle.push(v);
        }
        checkSame(ring, oracle);
    }
}

TEST_CASE("Ring: slots are oldest first until the first overwrite") {
    earshot::Ring<int, 6> ring(4);
    for (int v = 1; v <= 4; ++v) {
        ring.push(v);
        for (int i = 0; i < ring.size(); ++i) {
            CHECK(ring.slot(i) == ring[i]);
        }
    }
    ring.push(5);  // overwrites slot 0
    CHECK(ring.slot(0) == 5);
    CHECK(ring[0] == 2);
}
