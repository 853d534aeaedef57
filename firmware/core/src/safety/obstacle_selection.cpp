// SPDX-License-Identifier: MIT
#include "earshot/safety/obstacle_selection.hpp"

#include "earshot/math/scalar.hpp"

namespace earshot::safety {
namespace {

// Criticality key: smaller is more critical. Bad data sorts first, so it cannot be dropped.
float criticality(const Obstacle& o, const Vec2f& p, float risk) {
    const float radius = o.radiusM + o.dBaseM * risk;
    if (!math::isFinite(o.center) || !math::isFinite(radius) || !(radius > 0.0f)) {
        return -3.0e38f;
    }
    const float h1 = (p - o.center).squaredNorm() / (radius * radius) - 1.0f;
    return math::isFinite(h1) ? h1 : -3.0e38f;
}

}  // namespace

int selectMostCritical(const Obstacle* all, int count, const Vec2f& position, float risk,
                       Vector<Obstacle, kMaxObstacles>& selected) {
    selected.clear();
    if (all == nullptr || count <= 0) {
        return 0;
    }
    const Vec2f& p = position;
    if (count <= kMaxObstacles) {
        for (int i = 0; i < count; ++i) {
            (void)selected.push(all[i]);
        }
        return 0;
    }
    // Insertion into a sorted list of the best kMaxObstacles seen so far.
    float keys[kMaxObstacles];
    int kept = 0;
    for (int i = 0; i < count; ++i) {
        const float key = criticality(all[i], p, risk);
        if (kept == kMaxObstacles && !(key < keys[kMaxObstacles - 1])) {
            continue;
        }
        int k = kept < kMaxObstacles ? kept++ : kMaxObstacles - 1;
        while (k > 0 && keys[k - 1] > key) {
            keys[k] = keys[k - 1];
            selected[k] = selected[k - 1];
            --k;
        }
        keys[k] = key;
        selected[k] = all[i];
    }
    selected.resize(kept);
    return count - kept;
}

}  // namespace earshot::safety
