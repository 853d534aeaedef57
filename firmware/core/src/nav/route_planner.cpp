// SPDX-License-Identifier: MIT
#include "earshot/nav/route_planner.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"
#include "earshot/nav/tangent.hpp"

namespace earshot::nav {
namespace {

/// Arcs are followed through the corners of a circumscribed polygon with sides of at most this
/// angle (its corners stand 1/cos(15 deg) - 1 = 3.5 % of the radius outside the circle).
constexpr float kArcStepRad = math::kPi / 6.0f;
/// Longest route the reconstruction follows back (tangents), bounded like everything else.
constexpr int kMaxLegs = 64;

/// Bit k of a set, none for k < 0 (the start); bits 0 .. k-1.
[[gnu::always_inline]] inline DiscSet bitOf(int k) { return k >= 0 ? DiscSet{1} << static_cast<unsigned>(k) : 0u; }
[[gnu::always_inline]] inline DiscSet lowBits(int k) { return k >= 32 ? ~DiscSet{0} : (DiscSet{1} << k) - 1u; }

}  // namespace

int RoutePlanner::idOf(int parent, int disc, int dir) const {
    const int n = map_->discCount();
    const Node& p = expanded_[parent];
    const int src = p.disc < 0 ? n : p.disc;
    const int srcDir = p.disc < 0 ? dir : p.dir;
    return (((src * 2 + (srcDir > 0 ? 1 : 0)) * (n + 1) + disc) * 2) + (dir > 0 ? 1 : 0);
}

inline bool RoutePlanner::legOf(int parent, int disc, int dir, Tangent& leg) const {
    const Node& p = expanded_[parent];
    const bool fromStart = p.disc < 0;
    const Vec2f& from = fromStart ? map_->start() : map_->disc(p.disc).center;
    const float fromR = fromStart ? 0.0f : map_->disc(p.disc).radiusM;
    const int fromDir = fromStart ? dir : p.dir;
    if (disc == map_->discCount()) {
        return tangent(from, fromR, fromDir, map_->goal(), 0.0f, fromDir, leg);
    }
    const Disc& to = map_->disc(disc);
    return tangent(from, fromR, fromDir, to.center, to.radiusM, dir, leg);
}

void RoutePlanner::shed() {
    // Full: keep the better half (a linear-time selection, then the heap rebuilt), so the cost
    // spread over the pushes that filled it stays O(1) each. Counted: the route may then not
    // be the shortest.
    overflowed_ = true;
    Candidate* first = open_.begin();
    const auto byF = [](const Candidate& a, const Candidate& b) { return a.f < b.f; };
    std::nth_element(first, first + kMaxOpen / 2, first + kMaxOpen, byF);
    open_.resize(kMaxOpen / 2);
    std::make_heap(first, first + kMaxOpen / 2, [](const Candidate& a, const Candidate& b) { return a.f > b.f; });
}

namespace {
/// A key's bits, compared as an unsigned integer: the same order as the float for the keys of
/// the open list, which are sums of lengths, so never negative (nor -0) and never NaN.
[[gnu::always_inline]] inline std::uint32_t keyOf(const float& f) { return std::bit_cast<std::uint32_t>(f); }
}  // namespace

// The heap's sift loops walk pointers into the array (the open list is the planner's most
// frequent operation); the comparisons, and so the order of equal keys, are as ever.
void RoutePlanner::push(const Candidate& c) {
    if (open_.full()) shed();
    const int size = open_.size();
    unsigned k = static_cast<unsigned>(size);
    open_.resize(size + 1);
    Candidate* const h = open_.data();
    const std::uint32_t f = keyOf(c.f);
    while (k > 0u) {
        const unsigned up = (k - 1u) >> 1u;
        if (!(f < keyOf(h[up].f))) break;
        h[k] = h[up];
        k = up;
    }
    h[k] = c;
    peakOpen_ = open_.size() > peakOpen_ ? open_.size() : peakOpen_;
}

inline RoutePlanner::Candidate RoutePlanner::pop() {
    Candidate* const h = open_.data();
    const Candidate top = h[0];
    const int n = open_.size() - 1;  // step() pops a non-empty list
    open_.resize(n);
    if (n == 0) return top;
    const Candidate last = h[n];
    const std::uint32_t f = keyOf(last.f);
    // The hole walks down by pointers: child = 2 hole + 1 (the comparisons are as ever).
    Candidate* hole = h;
    const Candidate* const end = h + n;
    for (Candidate* c = h + 1; c < end; c = hole + (hole - h) + 1) {
        if (c + 1 < end && keyOf(c[1].f) < keyOf(c[0].f)) ++c;
        if (!(keyOf(c->f) < f)) break;
        *hole = *c;
        hole = c;
    }
    *hole = last;
    return top;
}

void RoutePlanner::offer(int node, int disc, int dir) {
    Tangent leg;
    if (closed(idOf(node, disc, dir)) || !legOf(node, disc, dir, leg)) return;
    offerLeg(node, disc, dir, leg);
}

inline void RoutePlanner::offerPair(int node, int disc) {
    // legOf() and offerLeg() for both directions, the centre line computed once and each
    // tangent only as far as its local tests need (the same arithmetic, tests and order).
    const Node& p = expanded_[node];
    const bool fromStart = p.disc < 0;
    const Vec2f& from = fromStart ? map_->start() : map_->disc(p.disc).center;
    const float fromR = fromStart ? 0.0f : map_->disc(p.disc).radiusM;
    const Disc& to = map_->disc(disc);
    CentreLine line;
    if (!centreLine(from, to.center, line)) return;
    const int n = map_->discCount();
    const int src = fromStart ? n : p.disc;  // idOf()
    for (const int dir : {1, -1}) {
        const int si = fromStart ? dir : p.dir;
        if (closed((((src * 2 + (si > 0 ? 1 : 0)) * (n + 1) + disc) * 2) + (dir > 0 ? 1 : 0))) continue;
        // tangentOn(), up to the arrival point.
        const float sigma = si == dir ? 1.0f : -1.0f;
        const float delta = (fromR - sigma * to.radiusM) / line.l;
        if (!(delta >= -1.0f && delta <= 1.0f)) continue;
        const Vec2f& u = line.u;
        const float cosA = delta;
        const float sinA = (si > 0 ? -1.0f : 1.0f) * std::sqrt(1.0f - delta * delta);
        const Vec2f departNormal(u.x() * cosA - u.y() * sinA, u.x() * sinA + u.y() * cosA);
        const Vec2f arriveNormal = departNormal * sigma;
        const Vec2f arrive = to.center + arriveNormal * to.radiusM;
        // offerLeg()'s local tests, the departure point only once the arrival passed.
        DiscSet blockers = 0;
        if (!map_->boundaryPointFree(disc, arrive, blockers)) {
            activate(blockers);
            continue;
        }
        const Vec2f depart = from + departNormal * fromR;
        if (!map_->segmentFreeNear(depart, arrive, p.disc, disc, blockers)) {
            activate(blockers);
            continue;
        }
        queue(node, disc, dir, departNormal, arrive, (arrive - depart).norm());
    }
}

inline void RoutePlanner::queue(int node, int disc, int dir, const Vec2f& departNormal, const Vec2f& arrive,
                                float lengthM) {
    const Node& p = expanded_[node];
    const bool toDisc = disc < map_->discCount();
    const float fromR = p.disc < 0 ? 0.0f : map_->disc(p.disc).radiusM;
    const float arc = p.disc < 0 ? 0.0f : fromR * turnAngle(p.normal, departNormal, p.dir);
    Candidate c;
    c.g = p.g + arc + lengthM;
    // Queued on the disc's bound (precomputed), raised to toGoalBound() when it leaves the open list.
    const float straight = (map_->goal() - arrive).norm();
    c.f = c.g + (toDisc && discToGoal_[disc] > straight ? discToGoal_[disc] : straight);
    c.bounded = !toDisc;
    c.parent = static_cast<std::uint8_t>(node);
    c.disc = static_cast<std::int8_t>(disc);
    c.dir = static_cast<std::int8_t>(dir);
    push(c);
}

void RoutePlanner::offerLeg(int node, int disc, int dir, const Tangent& leg) {
    const Node& p = expanded_[node];
    const int n = map_->discCount();
    // Cheap local tests first, so the open list is not filled with blocked tangents: the
    // arrival point and the shapes around both ends. What blocks them is in the way.
    const bool toDisc = disc < n;
    DiscSet blockers = 0;
    if ((toDisc && !map_->boundaryPointFree(disc, leg.arrive, blockers)) ||
        !map_->segmentFreeNear(leg.depart, leg.arrive, p.disc, toDisc ? disc : -1, blockers)) {
        activate(blockers);
        return;
    }
    queue(node, disc, dir, leg.departNormal, leg.arrive, leg.lengthM);
}

void RoutePlanner::activate(DiscSet found) {
    const DiscSet fresh = found & ~active_;  // map sets hold wrappable discs only
    if (fresh == 0u) return;
    active_ |= fresh;  // nodes expanded from now on offer these, reofferSome() the earlier ones
    if (pending_ != 0u) {
        foundLater_ |= fresh;  // a pass is under way: these get the next one
    } else {
        pending_ = fresh;
        reofferNode_ = 0;
    }
}

Vec2f RoutePlanner::pointOf(int node) const {
    const Node& e = expanded_[node];
    return e.disc < 0 ? map_->start() : Vec2f(map_->disc(e.disc).center + e.normal * map_->disc(e.disc).radiusM);
}

inline void RoutePlanner::defer(int node, int disc, const Vec2f& at, float atToGoal) {
    // Any tangent to disc j and its way on are at least |c_j - at| - r_j plus disc j's bound
    // (an active disc's: step() computes it before anything is deferred to the disc).
    const Disc& d = map_->disc(disc);
    const float via = (d.center - at).norm() - d.radiusM + discToGoal_[disc];
    Candidate c;
    c.g = expanded_[node].g;
    c.f = c.g + (via > atToGoal ? via : atToGoal);
    c.parent = static_cast<std::uint8_t>(node);
    c.disc = static_cast<std::int8_t>(disc);
    c.dir = 0;
    c.bounded = true;
    push(c);
}

int RoutePlanner::expandSome(int budget) {
    const int node = expanding_;
    const int n = map_->discCount();
    const int own = expanded_[node].disc < 0 ? -1 : expanded_[node].disc;  // -1: the start
    const Vec2f at = pointOf(node);
    const float atToGoal = (map_->goal() - at).norm();
    int used = 0;
    // The active discs from expandNext_ on, by their bits; the same defers, units and resume
    // point as a scan of every disc.
    DiscSet todo = active_ & ~bitOf(own) & ~lowBits(expandNext_);
    while (used < budget) {
        if (todo == 0u) {
            expandNext_ = n;
            break;
        }
        const int k = std::countr_zero(todo);
        todo &= todo - 1u;
        defer(node, k, at, atToGoal);
        ++used;
        expandNext_ = k + 1;
    }
    if (expandNext_ >= n) {
        if (own >= 0) {
            offer(node, n, expanded_[node].dir);  // from the start, the straight line was tried by begin()
            used += kOfferWork;
        }
        expanding_ = -1;
    }
    return used > 0 ? used : 1;
}

int RoutePlanner::reofferSome(int budget) {
    int used = 1;  // at least one node per call, however small the budget
    while (reofferNode_ < expanded_.size()) {
        const int node = reofferNode_++;
        const int own = expanded_[node].disc < 0 ? -1 : expanded_[node].disc;
        // The pending discs by their bits (in order), not a scan of every disc.
        DiscSet todo = pending_ & ~bitOf(own);
        if (todo != 0u) {
            const Vec2f at = pointOf(node);
            const float atToGoal = (map_->goal() - at).norm();
            for (; todo != 0u; todo &= todo - 1u) {
                defer(node, std::countr_zero(todo), at, atToGoal);
                ++used;
            }
        }
        if (used >= budget) break;
    }
    if (reofferNode_ >= expanded_.size()) {
        pending_ = foundLater_;
        foundLater_ = 0;
        reofferNode_ = 0;
    }
    return used;
}

void RoutePlanner::restart() {
    expanded_.clear();
    open_.clear();
    for (std::uint32_t& word : closed_) word = 0u;
    pending_ = 0;
    foundLater_ = 0;
    reofferNode_ = 0;
    (void)expanded_.push(Node{});
    expanding_ = 0;  // the start's tangents are offered by step(), like any node's
    expandNext_ = 0;
}

bool RoutePlanner::straight(const PlanningMap& map) {
    if (!map.segmentFree(map.start(), map.goal(), -1, -1)) {
        return false;
    }
    map_ = &map;
    route_ = Route{};
    (void)route_.points.push(map.goal());
    route_.lengthM = (map.goal() - map.start()).norm();
    route_.complete = true;
    status_ = PlanStatus::Found;
    return true;
}

PlanStatus RoutePlanner::begin(const PlanningMap& map, SearchScope scope) {
    map_ = &map;
    expanded_.clear();
    open_.clear();
    route_ = Route{};
    peakOpen_ = 0;
    overflowed_ = false;
    exhaustive_ = false;
    active_ = 0;
    pending_ = 0;
    foundLater_ = 0;
    finishing_ = -1;
    expanding_ = -1;
    expandNext_ = 0;
    if (map.discCount() + 1 > kMaxDiscs + 1) {
        status_ = PlanStatus::Exhausted;
        return status_;
    }
    if (straight(map)) {
        return status_;
    }
    if (map.separated()) {
        status_ = PlanStatus::Unreachable;
        return status_;
    }
    exhaustive_ = scope == SearchScope::Exhaustive;
    DiscSet inTheWay = 0;
    (void)map.segmentBlockers(map.start(), map.goal(), -1, -1, inTheWay);
    active_ = exhaustive_ ? map.wrappableDiscs() : inTheWay;
    prep_ = Prep::Corners;
    prepCursor_ = 0;
    boundsKnown_ = 0;
    corners_.clear();
    status_ = PlanStatus::Searching;
    return status_;
}

int RoutePlanner::prepareSome(int budget) {
    // The heuristic's tables, a bounded step at a time: the corners, then Dijkstra over them;
    // then the search starts (a disc's bound is computed when the search first needs it).
    int used = 0;
    while (prep_ != Prep::Done && used < budget) {
        switch (prep_) {
            case Prep::Corners:
                if (prepCursor_ < map_->capsuleCount()) {
                    cornersOf(prepCursor_++);
                    used += kCornersWork;
                } else {
                    cornerDistances();
                    used += kCornerRoundWork;
                    prep_ = Prep::Dijkstra;
                    prepCursor_ = 0;
                }
                break;
            case Prep::Dijkstra:
                used += kCornerRoundWork;
                if (settleCorner()) {
                    restart();
                    prep_ = Prep::Done;
                }
                break;
            case Prep::Done: break;
        }
    }
    return used > 0 ? used : 1;
}

PlanStatus RoutePlanner::step(int budget) {
    if (status_ != PlanStatus::Searching) {
        return status_;
    }
    const int n = map_->discCount();
    for (int work = 0; work < budget;) {
        if (finishing_ >= 0) {
            if (work > 0 && work + kFinishWork > budget) return status_;  // next call
            finish(finishing_);
            finishing_ = -1;
            status_ = PlanStatus::Found;
            return status_;
        }
        if (prep_ != Prep::Done) {
            work += prepareSome(budget - work);
            continue;
        }
        if (expanding_ >= 0 || pending_ != 0u) {
            // Only these defer to discs. A disc's bound is computed once it is active (every
            // active disc is deferred to at once: a newly found one from the earlier nodes),
            // not for every disc beforehand; the same numbers, so the same search.
            const DiscSet unbounded = active_ & ~boundsKnown_;
            if (unbounded != 0u) {
                boundDisc(std::countr_zero(unbounded));
                boundsKnown_ |= unbounded & (~unbounded + 1u);
                work += kBoundWork;
                continue;
            }
            work += expanding_ >= 0 ? expandSome(budget - work) : reofferSome(budget - work);
            continue;
        }
        if (open_.empty()) {
            if (!exhaustive_) {
                // The discs found in the way did not lead to the goal, though a route exists
                // (begin() checked): search around every disc.
                exhaustive_ = true;
                active_ = map_->wrappableDiscs();
                overflowed_ = false;
                restart();
                ++work;
                continue;
            }
            status_ = overflowed_ ? PlanStatus::Exhausted : PlanStatus::Unreachable;
            return status_;
        }
        Candidate c = pop();
        ++work;
        if (c.dir == 0) {
            offerPair(c.parent, c.disc);  // a deferred pair: its tangents now
            work += 2 * kOfferWork;
            continue;
        }
        const int id = idOf(c.parent, c.disc, c.dir);
        if (closed(id)) continue;  // a shorter way to this point was settled
        Tangent leg;
        if (!legOf(c.parent, c.disc, c.dir, leg)) continue;
        if (!c.bounded) {
            // The straight-line distance it was queued with, raised to the way around the
            // walls: back into the open list unless it is still the least.
            c.f = c.g + toGoalBound(leg.arrive);
            c.bounded = true;
            work += kBoundWork;
            if (!open_.empty() && open_[0].f < c.f) {
                push(c);
                continue;
            }
        }
        const Node& p = expanded_[c.parent];
        work += kCheckWork - 1;
        if (p.disc >= 0 && !map_->arcFree(p.disc, p.normal, turnAngle(p.normal, leg.departNormal, p.dir), p.dir)) {
            activate(map_->aroundDisc(p.disc));
            continue;
        }
        const int to = c.disc < n ? c.disc : -1;
        DiscSet blockers = 0;
        if (map_->segmentBlockers(leg.depart, leg.arrive, p.disc, to, blockers)) {
            activate(blockers);
            continue;
        }
        close(id);
        if (expanded_.full()) {
            status_ = PlanStatus::Exhausted;
            return status_;
        }
        work += kDominanceWork;
        if (c.disc < n && dominated(c.disc, c.dir, leg.arriveNormal, c.g)) {
            continue;  // an earlier arrival on this disc reaches this point along the arc, no longer
        }
        (void)expanded_.push(Node{leg.arriveNormal, c.g, static_cast<std::int16_t>(c.parent), c.disc, c.dir});
        const int node = expanded_.size() - 1;
        if (c.disc == n) {
            finishing_ = node;  // the route is written out at the next unit of work: it costs kFinishWork
            continue;
        }
        expanding_ = node;
        expandNext_ = 0;
    }
    return status_;
}

void RoutePlanner::cornersOf(int w) {
    // The walls as lines: a shortest way around them turns only at a wall end where the lines
    // leave a free angle above 180 deg (a free end, the outside of a corner), not at a
    // junction. Ends shared by several walls are taken once.
    constexpr float kSameM = 1e-4f;
    const PlanningMap& map = *map_;
    {
        for (const Vec2f& end : {map.capsule(w).a, map.capsule(w).b}) {
            bool seen = false;
            for (const Vec2f& c : corners_) seen = seen || (c - end).squaredNorm() < kSameM * kSameM;
            // The directions the walls leave this point in (up to two per wall).
            Vec2f rays[2 * safety::kMaxWalls];
            int count = 0;
            // Only the walls near this end can end at it or pass through it.
            for (std::uint32_t near = seen ? 0u : map.capsulesNear(end, 0.0f); near != 0u; near &= near - 1u) {
                const Capsule& c = map.capsule(std::countr_zero(near));
                const bool atA = (c.a - end).squaredNorm() < kSameM * kSameM;
                const bool atB = (c.b - end).squaredNorm() < kSameM * kSameM;
                if (atA || atB) {
                    rays[count++] = atA ? c.b - c.a : c.a - c.b;
                } else if (pointSegmentDistance(end, c.a, c.b) < kSameM) {
                    rays[count++] = c.b - c.a;  // through it: both ways
                    rays[count++] = c.a - c.b;
                }
            }
            // A free angle above 180 deg: every ray within [0, 180) deg counter-clockwise of one.
            bool turns = false;
            for (int i = 0; i < count && !turns; ++i) {
                bool all = true;
                for (int j = 0; j < count && all; ++j) {
                    const float cr = rays[i].x() * rays[j].y() - rays[i].y() * rays[j].x();
                    all = cr > 0.0f || (j == i) || (cr == 0.0f && rays[i].dot(rays[j]) > 0.0f);
                }
                turns = all;
            }
            if (!seen && turns) (void)corners_.push(end);
        }
    }
}

void RoutePlanner::cornerDistances() {
    constexpr float kFar = 1e30f;
    const PlanningMap& map = *map_;
    goalCell_ = map.cellOf(map.goal());
    for (int i = 0; i < corners_.size(); ++i) {
        cornerCell_[i] = map.cellOf(corners_[i]);
        cornerToGoal_[i] = map.crossesWallLine(corners_[i], cornerCell_[i], map.goal(), goalCell_)
                               ? kFar
                               : (corners_[i] - map.goal()).norm();
    }
    settled_ = 0;
}

bool RoutePlanner::settleCorner() {
    // One round of Dijkstra from the goal over the corners, by sight past the wall lines.
    const PlanningMap& map = *map_;
    int best = -1;
    for (int i = 0; i < corners_.size(); ++i) {
        const bool done = ((settled_ >> static_cast<unsigned>(i)) & 1u) != 0u;
        if (!done && (best < 0 || cornerToGoal_[i] < cornerToGoal_[best])) best = i;
    }
    if (best < 0 || !(cornerToGoal_[best] < 1e29f)) return true;
    settled_ |= std::uint32_t{1} << static_cast<unsigned>(best);
    for (int i = 0; i < corners_.size(); ++i) {
        if (((settled_ >> static_cast<unsigned>(i)) & 1u) != 0u) continue;
        const float via = cornerToGoal_[best] + (corners_[i] - corners_[best]).norm();
        if (via < cornerToGoal_[i] &&
            !map.crossesWallLine(corners_[i], cornerCell_[i], corners_[best], cornerCell_[best])) {
            cornerToGoal_[i] = via;
        }
    }
    return false;
}

void RoutePlanner::boundDisc(int i) {
    // From any point a of disc i: |goal - a| >= |goal - c_i| - r_i, and the way around the
    // walls from a is at least the one from c_i less r_i, when no wall line separates a from
    // c_i (a disc crossed by a wall line other than at its own wall end keeps the first only).
    const PlanningMap& map = *map_;
    constexpr float kSameM = 1e-4f;
    const Disc& d = map.disc(i);
    float bound = (map.goal() - d.center).norm();
    bool crossed = false;
    // Only the walls near the disc can come within its radius of its centre.
    for (std::uint32_t near = map.capsulesNear(d.center, d.radiusM); near != 0u && !crossed; near &= near - 1u) {
        const Capsule& c = map.capsule(std::countr_zero(near));
        const bool ownEnd =
            (c.a - d.center).squaredNorm() < kSameM * kSameM || (c.b - d.center).squaredNorm() < kSameM * kSameM;
        crossed = !ownEnd && pointSegmentDistance(d.center, c.a, c.b) < d.radiusM;
    }
    if (!crossed && map.capsuleCount() > 0) {
        const float around = toGoalBound(d.center);
        bound = around > bound ? around : bound;
    }
    discToGoal_[i] = bound - d.radiusM;
}

float RoutePlanner::toGoalBound(const Vec2f& a) const {
    // The shortest way around the wall lines: straight when the goal is in sight, else through
    // the corner in sight that gives the shortest way (the corners tried in order of it).
    const Vec2f& goal = map_->goal();
    const float straight = (goal - a).norm();
    if (corners_.empty()) return straight;
    const PlanningMap::Cell cell = map_->cellOf(a);  // placed once for all its tests
    if (!map_->crossesWallLine(a, cell, goal, goalCell_)) return straight;
    float via[kMaxCorners];
    // The first round's choice made while the sums are computed (the same comparisons).
    int best = 0;
    via[0] = (corners_[0] - a).norm() + cornerToGoal_[0];
    for (int i = 1; i < corners_.size(); ++i) {
        via[i] = (corners_[i] - a).norm() + cornerToGoal_[i];
        best = via[i] < via[best] ? i : best;
    }
    for (int round = 0; round < corners_.size(); ++round) {
        if (round > 0) {
            best = 0;
            for (int i = 1; i < corners_.size(); ++i) best = via[i] < via[best] ? i : best;
        }
        if (!(via[best] < 1e29f)) break;
        if (!map_->crossesWallLine(a, cell, corners_[best], cornerCell_[best])) {
            return via[best] > straight ? via[best] : straight;
        }
        via[best] = 1e30f;
    }
    return straight;  // no corner in sight (rounding at a wall line): the straight line still bounds
}

bool RoutePlanner::dominated(int disc, int dir, const Vec2f& normal, float g) const {
    // Every way on from this arrival (turning dir) is also a way on from an earlier one that
    // turns into it along a free arc: if that costs no more, this node adds nothing.
    const float r = map_->disc(disc).radiusM;
    for (const Node& e : expanded_) {
        if (e.disc != disc || e.dir != dir || !(e.g < g)) continue;
        const float angle = turnAngle(e.normal, normal, dir);
        if (e.g + r * angle <= g && map_->arcFree(disc, e.normal, angle, dir)) {
            return true;
        }
    }
    return false;
}

void RoutePlanner::finish(int goalNode) {
    std::int16_t path[kMaxLegs];
    int legs = 0;
    for (int k = goalNode; k > 0 && legs < kMaxLegs; k = expanded_[k].parent) {
        path[legs++] = static_cast<std::int16_t>(k);
    }
    route_ = Route{};
    route_.lengthM = expanded_[goalNode].g;
    route_.complete = true;
    auto add = [&](const Vec2f& point) {
        if (!route_.points.push(point)) route_.complete = false;
    };
    for (int i = legs - 1; i >= 0; --i) {
        const Node& node = expanded_[path[i]];
        const Node& p = expanded_[node.parent];
        Tangent leg;
        (void)legOf(node.parent, node.disc, node.dir, leg);
        if (p.disc >= 0) {
            const Disc& d = map_->disc(p.disc);
            const float angle = turnAngle(p.normal, leg.departNormal, p.dir);
            if (angle > 1e-3f) {
                const int steps = static_cast<int>(std::ceil(angle / kArcStepRad));
                const float step = angle / static_cast<float>(steps);
                const float outward = d.radiusM / math::cos(0.5f * step);
                const float s = p.dir > 0 ? 1.0f : -1.0f;
                for (int k = 0; k < steps; ++k) {
                    const math::SinCos r = math::sinCos(s * step * (static_cast<float>(k) + 0.5f));
                    const Vec2f normal(p.normal.x() * r.cos - p.normal.y() * r.sin,
                                       p.normal.x() * r.sin + p.normal.y() * r.cos);
                    add(d.center + normal * outward);
                }
                add(leg.depart);
            }
        }
        add(leg.arrive);
    }
}

}  // namespace earshot::nav
