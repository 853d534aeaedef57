// SPDX-License-Identifier: MIT
#include "earshot/nav/planning_map.hpp"

#include <bit>
#include <cmath>

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace earshot::nav {
namespace {

/// How far inside a shape a start (or goal) is left when its shape shrinks around it [m].
constexpr float kPointGapM = 1e-3f;
/// Geometric slack of the free-space tests [m]: a route may touch a shape's boundary.
constexpr float kTouchM = 1e-4f;
/// Samples per disc circle for the coverage test (unit vectors every 15 deg, float literals so
/// host and MCU agree), and per radian of arc for the capsule test.
constexpr int kCoverageSamples = 24;
constexpr float kCoverageDirections[kCoverageSamples][2] = {
    {1.0f, 0.0f},
    {0.965925813f, 0.258819044f},
    {0.866025388f, 0.5f},
    {0.707106769f, 0.707106769f},
    {0.5f, 0.866025388f},
    {0.258819044f, 0.965925813f},
    {6.12323426e-17f, 1.0f},
    {-0.258819044f, 0.965925813f},
    {-0.5f, 0.866025388f},
    {-0.707106769f, 0.707106769f},
    {-0.866025388f, 0.5f},
    {-0.965925813f, 0.258819044f},
    {-1.0f, 1.22464685e-16f},
    {-0.965925813f, -0.258819044f},
    {-0.866025388f, -0.5f},
    {-0.707106769f, -0.707106769f},
    {-0.5f, -0.866025388f},
    {-0.258819044f, -0.965925813f},
    {-1.83697015e-16f, -1.0f},
    {0.258819044f, -0.965925813f},
    {0.5f, -0.866025388f},
    {0.707106769f, -0.707106769f},
    {0.866025388f, -0.5f},
    {0.965925813f, -0.258819044f},
};
constexpr float kArcSamplesPerRad = 6.0f;
/// The shape index's boxes are widened by this [m], far above the rounding of the box tests
/// for coordinates within kIndexedM; beyond that every shape is a candidate.
constexpr float kIndexMarginM = 1e-3f;
constexpr float kIndexedM = 1000.0f;

/// Bit k of a set, none for k < 0 (no disc).
[[gnu::always_inline]] inline std::uint32_t bitOf(int k) {
    return k >= 0 && k < 32 ? std::uint32_t{1} << static_cast<unsigned>(k) : 0u;
}
/// The lowest index in a non-empty set.
[[gnu::always_inline]] inline int lowest(std::uint32_t set) { return std::countr_zero(set); }

using detail::cross;

// The small geometry helpers are inlined: the map's tests call them about a thousand times a plan.
[[gnu::always_inline]] inline Vec2f closestOnSegment(const Vec2f& p, const Vec2f& a, const Vec2f& b) {
    const Vec2f ab = b - a;
    const float len2 = ab.squaredNorm();
    float t = len2 > 0.0f ? (p - a).dot(ab) / len2 : 0.0f;
    t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
    return a + ab * t;
}

using detail::segmentsIntersect;

/// Closest points of two segments (their crossing point when they cross).
void closestPoints(const Vec2f& p, const Vec2f& q, const Vec2f& a, const Vec2f& b, Vec2f& onPq, Vec2f& onAb) {
    if (segmentsIntersect(p, q, a, b)) {
        const float t = cross(a - p, b - a) / cross(q - p, b - a);
        onPq = p + (q - p) * t;
        onAb = onPq;
        return;
    }
    const Vec2f candidates[4][2] = {{p, closestOnSegment(p, a, b)},
                                    {q, closestOnSegment(q, a, b)},
                                    {closestOnSegment(a, p, q), a},
                                    {closestOnSegment(b, p, q), b}};
    float best = 1e30f;
    for (const auto& c : candidates) {
        const float d = (c[0] - c[1]).squaredNorm();
        if (d < best) {
            best = d;
            onPq = c[0];
            onAb = c[1];
        }
    }
}

[[gnu::always_inline]] inline float squaredDistanceToSegment(const Vec2f& p, const Vec2f& a, const Vec2f& b) {
    return (p - closestOnSegment(p, a, b)).squaredNorm();
}

/// True when segments p-q and a-b come closer than `reach` (segmentSegmentDistance < reach,
/// without square roots and with early exits: the planner's most frequent wall test).
bool segmentsWithin(const Vec2f& p, const Vec2f& q, const Vec2f& a, const Vec2f& b, float reach) {
    if (!(reach > 0.0f)) return false;
    // A crossing first: most segments within reach of a wall cross it (the same answer in any order).
    const float r2 = reach * reach;
    return segmentsIntersect(p, q, a, b) || squaredDistanceToSegment(p, a, b) < r2 ||
           squaredDistanceToSegment(q, a, b) < r2 || squaredDistanceToSegment(a, p, q) < r2 ||
           squaredDistanceToSegment(b, p, q) < r2;
}

/// segmentsWithin(p, q, c.a, c.b, reach), with first a test that needs no division: both ends
/// at least `reach` on one side of the wall's line means not within reach of the wall.
bool nearCapsule(const Capsule& c, const Vec2f& p, const Vec2f& q, float reach) {
    const float dp = c.normal.dot(p - c.a);
    const float dq = c.normal.dot(q - c.a);
    if ((dp >= reach && dq >= reach) || (dp <= -reach && dq <= -reach)) return false;
    return segmentsWithin(p, q, c.a, c.b, reach);
}

/// The free-space tests of one segment p-q against discs and capsules (segmentFree,
/// segmentBlockers, segmentFreeNear): bounding boxes first, squared distances, no square roots.
class SegmentTest {
public:
    SegmentTest(const Vec2f& p, const Vec2f& q)
        : p_(p),
          q_(q),
          pq_(q - p),
          len2_(pq_.squaredNorm()),
          loX_(p.x() < q.x() ? p.x() : q.x()),
          hiX_(p.x() < q.x() ? q.x() : p.x()),
          loY_(p.y() < q.y() ? p.y() : q.y()),
          hiY_(p.y() < q.y() ? q.y() : p.y()) {}

    [[nodiscard]] float loX() const { return loX_; }
    [[nodiscard]] float hiX() const { return hiX_; }
    [[nodiscard]] float loY() const { return loY_; }
    [[nodiscard]] float hiY() const { return hiY_; }
    /// The segment enters disc d (touching its boundary does not count).
    [[nodiscard]] bool hits(const Disc& d) const {
        const float r = d.radiusM - kTouchM;
        const Vec2f& c = d.center;
        if (!(r > 0.0f) || c.x() < loX_ - r || c.x() > hiX_ + r || c.y() < loY_ - r || c.y() > hiY_ + r) return false;
        const Vec2f pc = c - p_;
        float t = len2_ > 0.0f ? pc.dot(pq_) / len2_ : 0.0f;
        t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
        return (pc - pq_ * t).squaredNorm() < r * r;
    }
    /// The segment enters capsule c.
    [[nodiscard]] bool hits(const Capsule& c) const {
        const float r = c.radiusM;
        // Both ends beyond one side of the widened box (as their pairs of comparisons).
        if ((c.a.x() < c.b.x() ? c.b.x() : c.a.x()) < loX_ - r || (c.a.x() < c.b.x() ? c.a.x() : c.b.x()) > hiX_ + r ||
            (c.a.y() < c.b.y() ? c.b.y() : c.a.y()) < loY_ - r || (c.a.y() < c.b.y() ? c.a.y() : c.b.y()) > hiY_ + r) {
            return false;  // most walls are nowhere near a given tangent
        }
        return nearCapsule(c, p_, q_, r - kTouchM);
    }

private:
    Vec2f p_;
    Vec2f q_;
    Vec2f pq_;
    float len2_;
    float loX_, hiX_, loY_, hiY_;
};

/// Point p inside or on the boundary of a shape (within kTouchM), for the coverage test.
[[gnu::always_inline]] inline bool onOrInside(const Disc& d, const Vec2f& p) {
    const float reach = d.radiusM + kTouchM;
    return (p - d.center).squaredNorm() < reach * reach;
}
[[gnu::always_inline]] inline bool onOrInside(const Capsule& c, const Vec2f& p) {
    const float reach = c.radiusM + kTouchM;
    const float side = c.normal.dot(p - c.a);
    return side < reach && side > -reach && (p - closestOnSegment(p, c.a, c.b)).squaredNorm() < reach * reach;
}
/// (r - kTouchM)^2 for a disc of radius r, -1 when r <= kTouchM (no squared distance is below):
/// a point is inside by more than kTouchM when its squared distance is below it.
[[gnu::always_inline]] inline float insideReach2(float r) {
    const float reach = r - kTouchM;
    return reach > 0.0f ? reach * reach : -1.0f;
}
/// The set of indices 0 .. n-1.
[[gnu::always_inline]] inline std::uint32_t setOf(int n) { return n >= 32 ? ~0u : (std::uint32_t{1} << n) - 1u; }

/// Signed depth of p inside a disc (> 0 inside).
[[gnu::always_inline]] inline float depthIn(const Disc& d, const Vec2f& p) { return d.radiusM - (p - d.center).norm(); }
[[gnu::always_inline]] inline float depthIn(const Capsule& c, const Vec2f& p) {
    return c.radiusM - (p - closestOnSegment(p, c.a, c.b)).norm();
}

}  // namespace

void PlanningMap::ParityForest::reset(int n) {
    n_ = n;
    for (int i = 0; i < n_; ++i) {
        parent_[i] = static_cast<std::uint8_t>(i);
        parity_[i] = 0;
        size_[i] = 1;
    }
}

bool PlanningMap::ParityForest::join(int u, int v, bool odd) {
    int pu = 0;
    int pv = 0;
    const int ru = find(u, pu);
    const int rv = find(v, pv);
    const int cycle = pu ^ pv ^ (odd ? 1 : 0);
    if (ru == rv) {
        return cycle != 0;
    }
    // The smaller tree goes under the larger: depth stays below log2(n), so find() is short.
    const int child = size_[ru] < size_[rv] ? ru : rv;
    const int root = child == ru ? rv : ru;
    parent_[child] = static_cast<std::uint8_t>(root);
    parity_[child] = static_cast<std::uint8_t>(cycle);
    size_[root] = static_cast<std::uint8_t>(size_[root] + size_[child]);
    return false;
}

int PlanningMap::ParityForest::find(int v, int& parity) const {
    parity = 0;
    for (int guard = 0; guard < n_ && parent_[v] != v; ++guard) {  // depth < n
        parity ^= parity_[v];
        v = parent_[v];
    }
    return v;
}

void PlanningMap::AxisIndex::reset(float lo, float hi) {
    origin = lo;
    scale = hi > lo ? static_cast<float>(kCells) / (hi - lo) : 0.0f;
    for (int c = 0; c < kCells; ++c) {
        discFrom[c] = 0;
        discTo[c] = 0;
        capsuleFrom[c] = 0;
        capsuleTo[c] = 0;
    }
}

void PlanningMap::AxisIndex::close() {
    for (int c = 1; c < kCells; ++c) {
        discFrom[c] |= discFrom[c - 1];
        capsuleFrom[c] |= capsuleFrom[c - 1];
    }
    for (int c = kCells - 2; c >= 0; --c) {
        discTo[c] |= discTo[c + 1];
        capsuleTo[c] |= capsuleTo[c + 1];
    }
}

bool PlanningMap::indexStep(int step) {
    // Each shape's box, widened by kIndexMarginM: a segment's box test against the shape
    // (hits(), crossesWallLine()) can pass only if it meets this box, whatever the rounding.
    // Three steps: the extent, the discs, the capsules (then the columns are closed).
    struct Box {
        float loX, hiX, loY, hiY;
    };
    auto discBox = [&](int k) {
        const Disc& d = discs_[k];
        const float r = d.radiusM + kIndexMarginM;
        return Box{d.center.x() - r, d.center.x() + r, d.center.y() - r, d.center.y() + r};
    };
    auto capsuleBox = [&](int w) {
        const Capsule& c = capsules_[w];
        const float r = c.radiusM + kIndexMarginM;
        return Box{(c.a.x() < c.b.x() ? c.a.x() : c.b.x()) - r, (c.a.x() < c.b.x() ? c.b.x() : c.a.x()) + r,
                   (c.a.y() < c.b.y() ? c.a.y() : c.b.y()) - r, (c.a.y() < c.b.y() ? c.b.y() : c.a.y()) + r};
    };
    if (step == 0) {
        Box all{kIndexedM, -kIndexedM, kIndexedM, -kIndexedM};
        auto extend = [&](const Box& b) {
            all.loX = b.loX < all.loX ? b.loX : all.loX;
            all.hiX = b.hiX > all.hiX ? b.hiX : all.hiX;
            all.loY = b.loY < all.loY ? b.loY : all.loY;
            all.hiY = b.hiY > all.hiY ? b.hiY : all.hiY;
        };
        for (int k = 0; k < discs_.size(); ++k) extend(discBox(k));
        for (int w = 0; w < capsules_.size(); ++w) extend(capsuleBox(w));
        // Coordinates beyond kIndexedM: one column holding every shape.
        const bool indexed =
            all.loX >= -kIndexedM && all.hiX <= kIndexedM && all.loY >= -kIndexedM && all.hiY <= kIndexedM;
        xIndex_.reset(indexed ? all.loX : 0.0f, indexed ? all.hiX : 0.0f);
        yIndex_.reset(indexed ? all.loY : 0.0f, indexed ? all.hiY : 0.0f);
        return false;
    }
    if (step == 1) {
        for (int k = 0; k < discs_.size(); ++k) {
            const Box b = discBox(k);
            const Span span = spanOf(b.loX, b.hiX, b.loY, b.hiY);
            discSpan_[k] = span;
            xIndex_.discFrom[span.x0] |= bitOf(k);
            xIndex_.discTo[span.x1] |= bitOf(k);
            yIndex_.discFrom[span.y0] |= bitOf(k);
            yIndex_.discTo[span.y1] |= bitOf(k);
        }
        return false;
    }
    for (int w = 0; w < capsules_.size(); ++w) {
        const Box b = capsuleBox(w);
        const Span span = spanOf(b.loX, b.hiX, b.loY, b.hiY);
        capsuleSpan_[w] = span;
        xIndex_.capsuleFrom[span.x0] |= bitOf(w);
        xIndex_.capsuleTo[span.x1] |= bitOf(w);
        yIndex_.capsuleFrom[span.y0] |= bitOf(w);
        yIndex_.capsuleTo[span.y1] |= bitOf(w);
    }
    xIndex_.close();
    yIndex_.close();
    return true;
}

float pointSegmentDistance(const Vec2f& p, const Vec2f& a, const Vec2f& b) {
    return (p - closestOnSegment(p, a, b)).norm();
}

float segmentSegmentDistance(const Vec2f& p, const Vec2f& q, const Vec2f& a, const Vec2f& b) {
    Vec2f onPq;
    Vec2f onAb;
    closestPoints(p, q, a, b, onPq, onAb);
    return (onPq - onAb).norm();
}

MapStatus PlanningMap::build(const safety::World& world, const Vec2f& start, const Vec2f& goal,
                             const MapParams& params) {
    const MapStatus status = begin(world, start, goal, params, MapScope::Full);
    stopWhenSeparated_ = false;  // a whole map, separated or not
    while (status == MapStatus::Ok && !ready()) {
        (void)buildSome(1 << 20);
    }
    return status;
}

MapStatus PlanningMap::begin(const safety::World& world, const Vec2f& start, const Vec2f& goal, const MapParams& params,
                             MapScope scope) {
    discs_.clear();
    capsules_.clear();
    wrappable_ = 0;
    phase_ = Phase::Done;
    cursor_ = 0;
    separated_ = false;
    start_ = start;
    goal_ = goal;
    if (!math::isFinite(start) || !math::isFinite(goal) || !math::isFinite(params.clearanceM)) {
        return MapStatus::Invalid;
    }
    const float clearance = params.clearanceM > 0.0f ? params.clearanceM : 0.0f;
    // A shape keeps the start just outside, and the goal too unless the goal is inside the
    // physical obstacle or the wall's clearance (then no route can end there). A goal inside an
    // inflated margin stays reachable: the filter lets the robot in as the risk falls.
    auto fit = [&](float radius, float margin, float startDistance, float goalDistance, bool& goalBlocked) {
        if (goalDistance < margin) {
            goalBlocked = true;
        }
        const float keepStart = startDistance - kPointGapM;
        const float keepGoal = goalDistance - kPointGapM;
        radius = keepStart < radius ? keepStart : radius;
        radius = keepGoal < radius ? keepGoal : radius;
        return radius > 0.0f ? radius : 0.0f;
    };
    bool goalBlocked = false;
    for (const safety::Obstacle& o : world.obstacles) {
        if (!math::isFinite(o.center) || !math::isFinite(o.radiusM) || !math::isFinite(o.dBaseM)) {
            return MapStatus::Invalid;
        }
        const float margin = o.radiusM + (o.dBaseM > 0.0f ? o.dBaseM : 0.0f);
        const float r =
            fit(margin + clearance, o.radiusM, (start - o.center).norm(), (goal - o.center).norm(), goalBlocked);
        if (r > 0.0f && discs_.push(Disc{o.center, r})) {
            inside2_[discs_.size() - 1] = insideReach2(r);
        }
    }
    for (const safety::Wall& w : world.walls) {
        if (!math::isFinite(w.a) || !math::isFinite(w.b) || !math::isFinite(w.clearanceM)) {
            return MapStatus::Invalid;
        }
        const float r = fit(w.clearanceM + clearance, w.clearanceM, pointSegmentDistance(start, w.a, w.b),
                            pointSegmentDistance(goal, w.a, w.b), goalBlocked);
        if (r > 0.0f) {
            const Vec2f along = w.b - w.a;
            const float length = along.norm();
            const Vec2f normal = length > 0.0f ? Vec2f(-along.y() / length, along.x() / length) : Vec2f::Zero();
            (void)capsules_.push(Capsule{w.a, w.b, r, normal});
        }
    }
    if (goalBlocked) {
        return MapStatus::GoalBlocked;
    }
    // Wall ends: routes turn around a wall at its ends, so each end is a disc of the wall's
    // radius; an end shared by two walls gets one disc.
    for (int w = 0; w < capsules_.size(); ++w) {
        const Capsule& c = capsules_[w];
        for (const Vec2f& end : {c.a, c.b}) {
            bool duplicate = false;
            for (int v = 0; v < w && !duplicate; ++v) {
                duplicate = (capsules_[v].a - end).squaredNorm() < kTouchM * kTouchM ||
                            (capsules_[v].b - end).squaredNorm() < kTouchM * kTouchM;
            }
            if (!duplicate && discs_.push(Disc{end, c.radiusM})) {
                inside2_[discs_.size() - 1] = insideReach2(c.radiusM);
            }
        }
    }
    for (int i = 0; i < discs_.size(); ++i) neighbours_[i] = Neighbours{};  // the separation test records overlaps
    // The index first (buildSome), then the "no route" test: a separated map needs nothing else.
    indexed_ = false;
    phase_ = Phase::Index;
    full_ = scope == MapScope::Full;
    stopWhenSeparated_ = true;
    forest_.reset(discs_.size() + capsules_.size());
    return MapStatus::Ok;
}

int PlanningMap::buildSome(int budget) {
    int used = 0;
    while (phase_ != Phase::Done && used < budget) {
        switch (phase_) {
            case Phase::Index:
                used += kIndexWork;
                if (indexStep(cursor_++)) {
                    indexed_ = true;
                    phase_ = Phase::Separation;
                    cursor_ = 0;
                }
                break;
            case Phase::Separation:
                // One disc's links per step, then one wall's links with the later walls. A
                // whole map (build()) records every disc's overlaps even once separated.
                used += cursor_ < discs_.size() ? kSeparationWork : kWallLinksWork;
                separated_ = separationStep(cursor_++) || separated_;
                if (separated_ && (!full_ || stopWhenSeparated_)) {
                    phase_ = Phase::Done;
                    cursor_ = 0;
                } else if (cursor_ >= discs_.size() + (separated_ ? 0 : capsules_.size())) {
                    phase_ = full_ ? Phase::Neighbours : Phase::Done;
                    cursor_ = 0;
                }
                break;
            case Phase::Neighbours:
                if (cursor_ < discs_.size()) {
                    neighboursOf(cursor_++);
                    used += kNeighboursWork;
                } else {
                    phase_ = Phase::Coverage;
                    cursor_ = 0;
                }
                break;
            case Phase::Coverage:
                if (cursor_ < discs_.size()) {
                    coverageOf(cursor_++);
                    used += kCoverageWork;
                } else {
                    aroundSets();
                    used += kNeighboursWork;
                    phase_ = Phase::Done;
                }
                break;
            case Phase::Done: break;
        }
    }
    return used > 0 ? used : 1;
}

void PlanningMap::neighboursOf(int i) {
    // Only a disc's neighbours (its overlaps, recorded by the separation test) can block its
    // arcs or cover its circle; more than kMaxNeighbours of either kind stand for every shape.
    Neighbours& n = neighbours_[i];
    n.complete = std::popcount(n.discs) <= kMaxNeighbours && std::popcount(n.capsules) <= kMaxNeighbours;
}

void PlanningMap::coverageOf(int i) {
    // A route never turns around a disc whose circle lies within other shapes or on their
    // boundary (a room corner, a wall end against another wall, an obstacle inside others):
    // it stays an obstacle but is not wrappable. A wall's own end cap does not count.
    Neighbours& n = neighbours_[i];
    const Disc& d = discs_[i];
    bool touching = d.radiusM > 0.0f && !(n.discs == 0u && n.capsules == 0u && n.complete);
    const DiscSet discs = n.complete ? n.discs : setOf(discs_.size()) & ~bitOf(i);
    CapsuleSet capsules = n.complete ? n.capsules : setOf(capsules_.size());
    for (CapsuleSet m = capsules; m != 0u; m &= m - 1u) {
        const Capsule& c = capsules_[lowest(m)];
        if ((c.a - d.center).squaredNorm() < kTouchM * kTouchM || (c.b - d.center).squaredNorm() < kTouchM * kTouchM) {
            capsules &= ~bitOf(lowest(m));
        }
    }
    // Inside or on the boundary of some shape: squared distances, no square roots. The shape
    // that holds a sample likely holds the next one: it is tried first (any order gives the
    // same answer).
    int lastDisc = -1;
    int lastCapsule = -1;
    for (int s = 0; s < kCoverageSamples && touching; ++s) {
        const Vec2f p = d.center + Vec2f(kCoverageDirections[s][0], kCoverageDirections[s][1]) * d.radiusM;
        bool within = (lastDisc >= 0 && onOrInside(discs_[lastDisc], p)) ||
                      (lastCapsule >= 0 && onOrInside(capsules_[lastCapsule], p));
        if (!within) {
            lastDisc = -1;
            lastCapsule = -1;
            for (DiscSet m = discs; m != 0u && !within; m &= m - 1u) {
                within = onOrInside(discs_[lowest(m)], p);
                lastDisc = within ? lowest(m) : -1;
            }
            for (CapsuleSet m = capsules; m != 0u && !within; m &= m - 1u) {
                within = onOrInside(capsules_[lowest(m)], p);
                lastCapsule = within ? lowest(m) : -1;
            }
        }
        touching = within;
    }
    n.wrappable = !touching;
    wrappable_ |= n.wrappable ? DiscSet{1} << static_cast<unsigned>(i) : DiscSet{0};
}

void PlanningMap::aroundSets() {
    // Where a route goes around a capsule, then around a disc's neighbourhood (an incomplete
    // neighbour list stands for every shape).
    for (DiscSet& set : aroundCapsule_) set = 0;
    for (int i = 0; i < discs_.size(); ++i) {
        const Neighbours& n = neighbours_[i];
        const DiscSet bit = (DiscSet{1} << static_cast<unsigned>(i)) & wrappable_;
        for (CapsuleSet m = n.capsules; m != 0u; m &= m - 1u) aroundCapsule_[lowest(m)] |= bit;
        if (!n.complete) {
            for (int w = 0; w < capsules_.size(); ++w) aroundCapsule_[w] |= bit;
        }
    }
    for (int i = 0; i < discs_.size(); ++i) {
        Neighbours& n = neighbours_[i];
        DiscSet around = (n.complete ? 0 : wrappable_) | n.discs;
        for (CapsuleSet m = n.capsules; m != 0u; m &= m - 1u) around |= aroundCapsule_[lowest(m)];
        n.around = around & wrappable_;
    }
}

// The segment tests run only on the index's candidates (those it leaves out are outside the
// segment's box, which hits() would reject), in index order as before.
bool PlanningMap::segmentBlockers(const Vec2f& p, const Vec2f& q, int skipA, int skipB, DiscSet& blockers) const {
    const SegmentTest segment(p, q);
    const Span span = spanOf(segment.loX(), segment.hiX(), segment.loY(), segment.hiY());
    DiscSet set = 0;
    bool blocked = false;
    for (DiscSet m = discsIn(span) & ~(bitOf(skipA) | bitOf(skipB)); m != 0u; m &= m - 1u) {
        const int k = lowest(m);
        if (segment.hits(discs_[k])) {
            set |= aroundBlockingDisc(k);
            blocked = true;
        }
    }
    for (CapsuleSet m = capsulesIn(span); m != 0u; m &= m - 1u) {
        const int w = lowest(m);
        if (segment.hits(capsules_[w])) {
            set |= aroundCapsule_[w];
            blocked = true;
        }
    }
    blockers = set;
    return blocked;
}

bool PlanningMap::segmentFree(const Vec2f& p, const Vec2f& q, int skipA, int skipB) const {
    const SegmentTest segment(p, q);
    const Span span = spanOf(segment.loX(), segment.hiX(), segment.loY(), segment.hiY());
    for (DiscSet m = discsIn(span) & ~(bitOf(skipA) | bitOf(skipB)); m != 0u; m &= m - 1u) {
        if (segment.hits(discs_[lowest(m)])) return false;
    }
    for (CapsuleSet m = capsulesIn(span); m != 0u; m &= m - 1u) {
        if (segment.hits(capsules_[lowest(m)])) return false;
    }
    return true;
}

bool PlanningMap::segmentFreeNear(const Vec2f& p, const Vec2f& q, int i, int j, DiscSet& blockers) const {
    // Only the (few) neighbours: no index.
    const SegmentTest segment(p, q);
    // A shape in both neighbour lists is tested once: it missed the first time.
    DiscSet skip = bitOf(i) | bitOf(j);
    CapsuleSet tested = 0;
    for (const int owner : {i, j}) {
        if (owner < 0 || !neighbours_[owner].complete) continue;
        for (DiscSet m = neighbours_[owner].discs & ~skip; m != 0u; m &= m - 1u) {
            const int k = lowest(m);
            if (segment.hits(discs_[k])) {
                blockers = aroundBlockingDisc(k);
                return false;
            }
        }
        skip |= neighbours_[owner].discs;
        const CapsuleSet capsules = neighbours_[owner].capsules & static_cast<CapsuleSet>(~tested);
        tested |= neighbours_[owner].capsules;
        for (CapsuleSet m = capsules; m != 0u; m &= m - 1u) {
            const int k = lowest(m);
            if (segment.hits(capsules_[k])) {
                blockers = aroundCapsule_[k];
                return false;
            }
        }
    }
    return true;
}

bool PlanningMap::boundaryPointFree(int i, const Vec2f& p, DiscSet& blockers) const {
    const Neighbours& n = neighbours_[i];
    if (!n.complete) {
        for (int k = 0; k < discs_.size(); ++k) {
            if (k != i && depthIn(discs_[k], p) > kTouchM) {
                blockers = aroundBlockingDisc(k);
                return false;
            }
        }
        for (int k = 0; k < capsules_.size(); ++k) {
            if (depthIn(capsules_[k], p) > kTouchM) {
                blockers = aroundCapsule_[k];
                return false;
            }
        }
        return true;
    }
    for (DiscSet m = n.discs; m != 0u; m &= m - 1u) {
        const int k = lowest(m);
        if ((p - discs_[k].center).squaredNorm() < inside2_[k]) {
            blockers = aroundBlockingDisc(k);
            return false;
        }
    }
    for (CapsuleSet m = n.capsules; m != 0u; m &= m - 1u) {
        const int k = lowest(m);
        const Capsule& c = capsules_[k];
        const float reach = c.radiusM - kTouchM;
        const float side = c.normal.dot(p - c.a);
        if (reach > 0.0f && side < reach && side > -reach &&
            (p - closestOnSegment(p, c.a, c.b)).squaredNorm() < reach * reach) {
            blockers = aroundCapsule_[k];
            return false;
        }
    }
    return true;
}

bool PlanningMap::arcFree(int i, const Vec2f& from, float angle, int dir) const {
    const Disc& d = discs_[i];
    const Neighbours& n = neighbours_[i];
    const float s = dir > 0 ? 1.0f : -1.0f;
    // Discs: the part of circle i inside disc k is an angular interval around the direction
    // to k's centre, of half-width w (law of cosines); the arc is blocked if it meets it.
    auto blockedBy = [&](const Disc& k) {
        const Vec2f toK = k.center - d.center;
        const float l = toK.norm();
        if (!(l > 0.0f) || d.radiusM <= 0.0f) return false;
        const float cosW = (d.radiusM * d.radiusM + l * l - k.radiusM * k.radiusM) / (2.0f * d.radiusM * l);
        if (cosW >= 1.0f) return false;
        // acos through the core's atan2 (libm's acosf differs between host and MCU).
        const float w = cosW <= -1.0f ? math::kPi : math::atan2(std::sqrt(1.0f - cosW * cosW), cosW);
        const Vec2f u = toK / l;
        float beta = math::atan2(s * cross(from, u), from.dot(u));  // angle from `from` to u along dir
        beta = beta < 0.0f ? beta + math::kTwoPi : beta;
        const float slack = kTouchM / d.radiusM;
        return beta - w < angle - slack || beta + w > math::kTwoPi + slack;
    };
    if (n.complete) {
        for (DiscSet m = n.discs; m != 0u; m &= m - 1u) {
            if (blockedBy(discs_[lowest(m)])) return false;
        }
    } else {
        for (int k = 0; k < discs_.size(); ++k) {
            if (k != i && blockedBy(discs_[k])) return false;
        }
    }
    // Capsules: sampled along the arc (a wall's straight side is not a circle).
    if (n.capsules == 0u && n.complete) {
        return true;
    }
    const int samples = 2 + static_cast<int>(angle * kArcSamplesPerRad);
    const math::SinCos step = math::sinCos(s * angle / static_cast<float>(samples));
    Vec2f normal = from;
    for (int j = 0; j <= samples; ++j) {
        const Vec2f p = d.center + normal * d.radiusM;
        if (n.complete) {
            for (CapsuleSet m = n.capsules; m != 0u; m &= m - 1u) {
                if (depthIn(capsules_[lowest(m)], p) > kTouchM) return false;
            }
        } else {
            for (int k = 0; k < capsules_.size(); ++k) {
                if (depthIn(capsules_[k], p) > kTouchM) return false;
            }
        }
        normal = Vec2f(normal.x() * step.cos - normal.y() * step.sin, normal.x() * step.sin + normal.y() * step.cos);
    }
    return true;
}

bool PlanningMap::separationStep(int i) {
    // The shapes' union contains a skeleton: disc centres, capsule segments, and a straight
    // link between any two overlapping shapes. The union separates start and goal exactly when
    // some cycle of the skeleton crosses the segment start-goal an odd number of times. Each
    // capsule is one vertex (its end a); a link reaching it at q adds the crossings of a-q.
    // Step i < discCount() joins disc i's links; step discCount() + w capsule w's with the
    // later capsules.
    const Vec2f& s = start_;
    const Vec2f& g = goal_;
    const Vec2f sg = g - s;
    auto side = [&](const Vec2f& p) { return cross(sg, p - s) >= 0.0f; };  // ties: one side
    auto crosses = [&](const Vec2f& p, const Vec2f& q) {
        if (side(p) == side(q)) return false;
        const float ds = cross(q - p, s - p);
        const float dg = cross(q - p, g - p);
        return (ds > 0.0f && dg < 0.0f) || (ds < 0.0f && dg > 0.0f);
    };
    const int n = discs_.size();
    if (i < n) {
        // Disc i's overlaps are also its neighbours (both ways for discs). Once separated (a
        // whole map still being built) they are only recorded; otherwise a separated map
        // needs nothing more.
        // Only the index's candidates: a shape whose widened box misses disc i's is farther
        // than both radii by more than a rounding, so its overlap tests would fail.
        const bool record = full_ && !stopWhenSeparated_;
        bool found = separated_;
        const Disc& d = discs_[i];
        for (DiscSet m = discsIn(discSpan_[i]) & ~setOf(i + 1); m != 0u; m &= m - 1u) {
            const int k = lowest(m);
            const float reach = d.radiusM + discs_[k].radiusM;
            if ((discs_[k].center - d.center).squaredNorm() < reach * reach) {
                neighbours_[i].discs |= bitOf(k);
                neighbours_[k].discs |= bitOf(i);
                if (!found && forest_.join(i, k, crosses(d.center, discs_[k].center))) {
                    if (!record) return true;
                    found = true;
                }
            }
        }
        for (CapsuleSet m = capsulesIn(discSpan_[i]); m != 0u; m &= m - 1u) {
            const int w = lowest(m);
            const Capsule& c = capsules_[w];
            const float reach = d.radiusM + c.radiusM;
            const float across = c.normal.dot(d.center - c.a);
            if (!(across < reach && across > -reach)) continue;  // beyond the wall's line: no overlap
            const Vec2f q = closestOnSegment(d.center, c.a, c.b);
            const float gap2 = (q - d.center).squaredNorm();
            // A neighbour by distance (the square root, as pointSegmentDistance), a link by
            // squared distance: the two can differ by a rounding.
            if (std::sqrt(gap2) < reach) neighbours_[i].capsules |= bitOf(w);
            if (gap2 < reach * reach && !found && forest_.join(i, n + w, crosses(d.center, q) != crosses(c.a, q))) {
                if (!record) return true;
                found = true;
            }
        }
        return found && !separated_;
    }
    const int w = i - n;  // step n + w: capsule w's links with the later capsules (index candidates)
    for (CapsuleSet m = capsulesIn(capsuleSpan_[w]) & ~setOf(w + 1); m != 0u; m &= m - 1u) {
        const int v = lowest(m);
        const Capsule& cw = capsules_[w];
        const Capsule& cv = capsules_[v];
        Vec2f qw;
        Vec2f qv;
        closestPoints(cw.a, cw.b, cv.a, cv.b, qw, qv);
        const float reach = cw.radiusM + cv.radiusM;
        if ((qw - qv).squaredNorm() < reach * reach) {
            const bool odd = crosses(cw.a, qw) != crosses(qw, qv);
            if (forest_.join(n + w, n + v, odd != crosses(qv, cv.a))) {
                return true;
            }
        }
    }
    return false;
}

}  // namespace earshot::nav
