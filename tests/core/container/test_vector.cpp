// SPDX-License-Identifier: MIT
// earshot::Vector<T, N> against std::vector as the oracle: random push, resize, clear and element
// writes, with the documented edges (push refused when full, resize clamped to [0, N], growing
// exposes the previous contents).
#include <doctest/doctest.h>

#include <algorithm>
#include <cstddef>
#include <random>
#include <vector>

#include "earshot/container/vector.hpp"

namespace {

/// The oracle: every slot of the storage (value-initialised once) and the visible prefix.
template <class T, int N>
struct Model {
    std::vector<T> store = std::vector<T>(static_cast<std::size_t>(N), T{});
    std::size_t size = 0;

    bool push(const T& v) {
        if (size == store.size()) {
            return false;
        }
        store[size++] = v;
        return true;
    }
    void resize(int n) { size = static_cast<std::size_t>(std::clamp(n, 0, N)); }
    [[nodiscard]] std::vector<T> visible() const {
        return std::vector<T>(store.begin(), store.begin() + static_cast<std::ptrdiff_t>(size));
    }
};

template <class T, int N>
void checkSame(const earshot::Vector<T, N>& v, const Model<T, N>& m) {
    REQUIRE(v.size() == static_cast<int>(m.size));
    CHECK(v.empty() == (m.size == 0));
    CHECK(v.full() == (m.size == static_cast<std::size_t>(N)));
    CHECK(v.end() - v.begin() == v.size());
    CHECK(v.data() == v.begin());
    const std::vector<T> seen(v.begin(), v.end());
    CHECK(seen == m.visible());
    // Unchecked access covers the whole capacity: the slots beyond size() hold their old values.
    for (int i = 0; i < N; ++i) {
        CHECK(v[i] == m.store[static_cast<std::size_t>(i)]);
    }
}

struct Item {
    int a = 7;
    float b = 0.5f;
    bool operator==(const Item& o) const { return a == o.a && b == o.b; }
};

}  // namespace

TEST_CASE("Vector: random push, resize, clear and writes equal the std::vector oracle") {
    constexpr int kN = 8;
    std::mt19937 rng(17);
    std::uniform_int_distribution<int> op(0, 9);
    std::uniform_int_distribution<int> value(-1000, 1000);
    std::uniform_int_distribution<int> length(-3, kN + 3);
    earshot::Vector<int, kN> v;
    Model<int, kN> m;
    checkSame(v, m);
    for (int k = 0; k < 20000; ++k) {
        const int o = op(rng);
        if (o <= 4) {
            const int x = value(rng);
            CHECK(v.push(x) == m.push(x));
        } else if (o <= 6) {
            const int n = length(rng);
            v.resize(n);
            m.resize(n);
        } else if (o == 7) {
            v.clear();
            m.size = 0;
        } else if (!v.empty()) {
            const int i = std::uniform_int_distribution<int>(0, v.size() - 1)(rng);
            const int x = value(rng);
            v[i] = x;
            m.store[static_cast<std::size_t>(i)] = x;
        }
        checkSame(v, m);
    }
}

TEST_CASE("Vector: push is refused when full and changes nothing, resize clamps to [0, N]") {
    earshot::Vector<int, 3> v;
    CHECK(v.capacity() == 3);
    CHECK(earshot::Vector<int, 3>::capacity() == 3);
    CHECK(v.empty());
    CHECK(v.push(1));
    CHECK(v.push(2));
    CHECK(v.push(3));
    CHECK(v.full());
    CHECK_FALSE(v.push(4));
    CHECK(v.size() == 3);
    CHECK(v[2] == 3);
    v.resize(10);
    CHECK(v.size() == 3);
    v.resize(-1);
    CHECK(v.size() == 0);
    CHECK(v.empty());
    v.resize(2);  // growing exposes the previous contents
    CHECK(v.size() == 2);
    CHECK(v[0] == 1);
    CHECK(v[1] == 2);
    v.clear();
    CHECK(v.size() == 0);
    CHECK(v.begin() == v.end());
}

TEST_CASE("Vector: elements start value-initialised, iteration and const access see the same items") {
    earshot::Vector<Item, 4> v;
    v.resize(4);
    for (const Item& it : v) {
        CHECK(it == Item{});
    }
    v.clear();
    REQUIRE(v.push(Item{1, 1.5f}));
    REQUIRE(v.push(Item{2, 2.5f}));
    for (Item& it : v) {
        it.a *= 10;
    }
    const earshot::Vector<Item, 4>& c = v;
    CHECK(c[0] == Item{10, 1.5f});
    CHECK(c[1] == Item{20, 2.5f});
    int n = 0;
    for (const Item& it : c) {
        CHECK(&it == c.data() + n);
        ++n;
    }
    CHECK(n == 2);
    // Copies are values: changing the copy leaves the original alone.
    earshot::Vector<Item, 4> copy = v;
    copy[0].a = -1;
    CHECK(v[0].a == 10);
    CHECK(copy.size() == 2);
}
