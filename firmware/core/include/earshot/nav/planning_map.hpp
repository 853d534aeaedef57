// SPDX-License-Identifier: MIT
#pragma once
// The free space a route may use: the world's obstacles as discs (physical radius, full risk
// margin and a clearance) and its walls as capsules, plus a disc at every free wall end (door
// jambs), which is where routes turn around walls. Built once per plan; answers the planner's
// three questions: is a segment free, is an arc of one of its discs free, and can the start
// reach the goal at all (docs/navigation.md).
#include <bit>
#include <cstdint>
#include <type_traits>

#include "earshot/container/vector.hpp"
#include "earshot/math/types.hpp"
#include "earshot/safety/world.hpp"

namespace earshot::nav {

struct Disc {
    Vec2f center = Vec2f::Zero();
    float radiusM = 0.0f;
};

struct Capsule {
    Vec2f a = Vec2f::Zero();
    Vec2f b = Vec2f::Zero();
    float radiusM = 0.0f;
    Vec2f normal = Vec2f::Zero();  ///< unit normal of a-b (zero for a point): a cheap far-side test
};

/// One disc per obstacle and up to two per wall (its free ends).
inline constexpr int kMaxDiscs = safety::kMaxObstacles + 2 * safety::kMaxWalls;
/// Discs and capsules that overlap one disc (an arc of that disc can only be blocked by these).
inline constexpr int kMaxNeighbours = 16;
/// A set of discs, bit i for disc i.
using DiscSet = std::uint32_t;
static_assert(kMaxDiscs <= 32, "a DiscSet holds every disc");

struct MapParams {
    float clearanceM = 0.1f;  ///< added to every obstacle's full margin and every wall's clearance
};

/// What a map is built for: a route (everything), or only the "no route" test (separated()).
enum class MapScope : std::uint8_t { Full, SeparationOnly };

/// Work units of PlanningMap::buildSome() (a unit is about 100 Cortex-M4 instructions, as for
/// RoutePlanner::step): one disc's overlaps, one disc's coverage test, one disc's (or wall's)
/// links in the separation test.
inline constexpr int kNeighboursWork = 8;
inline constexpr int kCoverageWork = 12;
inline constexpr int kSeparationWork = 8;
inline constexpr int kWallLinksWork = 24;  ///< one wall's links with the later walls
inline constexpr int kIndexWork = 26;      ///< a step of the grid index of the shapes' boxes (three, first)

enum class MapStatus : std::uint8_t {
    Ok,
    GoalBlocked,  ///< the goal lies inside an obstacle's physical radius (or a wall's clearance)
    Invalid,      ///< non-finite start, goal or world
};

class PlanningMap {
public:
    /// Builds the map of `world` at full risk for a route from `start` to `goal`. Shapes that
    /// contain the start shrink to leave it just outside (a robot inside a margin plans its way
    /// out); so do shapes that contain the goal, down to the physical radius (walls: their
    /// clearance), inside which the goal is GoalBlocked. Bounded: O(kMaxDiscs^2). The same as
    /// begin() and buildSome() until ready().
    MapStatus build(const safety::World& world, const Vec2f& start, const Vec2f& goal, const MapParams& params);
    /// The first part of a build, O(shapes): the shapes themselves. When it returns Ok, the
    /// rest is done by buildSome() calls, a bounded amount of work each, so that a build can
    /// be spread over control ticks.
    MapStatus begin(const safety::World& world, const Vec2f& start, const Vec2f& goal, const MapParams& params,
                    MapScope scope);
    /// Runs about `budget` units of the build (at least one step); returns the units used.
    int buildSome(int budget);
    /// The build is complete (begin() returned Ok and buildSome() finished). A separated map is
    /// complete as soon as the separation test has found it so: only separated() is valid then.
    [[nodiscard]] bool ready() const { return phase_ == Phase::Done; }

    [[nodiscard]] int discCount() const { return discs_.size(); }
    /// False for a disc whose circle lies wholly within other shapes or on their boundary (a
    /// room corner, a wall end against another wall): a route never turns around it.
    [[nodiscard]] bool wrappable(int i) const { return neighbours_[i].wrappable; }
    [[nodiscard]] const Disc& disc(int i) const { return discs_[i]; }
    [[nodiscard]] int capsuleCount() const { return capsules_.size(); }
    [[nodiscard]] const Capsule& capsule(int i) const { return capsules_[i]; }
    [[nodiscard]] const Vec2f& start() const { return start_; }
    [[nodiscard]] const Vec2f& goal() const { return goal_; }

    /// True when segment p-q keeps out of every disc (except skipA and skipB, the discs it is
    /// tangent to; -1 for none) and every capsule.
    [[nodiscard]] bool segmentFree(const Vec2f& p, const Vec2f& q, int skipA, int skipB) const;

    /// True when the arc of disc i from unit normal `from` turning `angle` [rad, >= 0] in
    /// direction `dir` (+1 counter-clockwise, -1 clockwise) keeps out of every other disc and
    /// capsule.
    [[nodiscard]] bool arcFree(int i, const Vec2f& from, float angle, int dir) const;

    /// True when point p on the circle of disc i lies outside every shape that overlaps disc i
    /// (the only shapes that can contain it). Otherwise `blockers` is the first such shape's
    /// discs to turn around (as for segmentBlockers).
    [[nodiscard]] bool boundaryPointFree(int i, const Vec2f& p, DiscSet& blockers) const;

    /// segmentFree against only the shapes that overlap disc i or disc j (-1: none): the likely
    /// blockers of a tangent between them, cheap enough to test before queueing it. Otherwise
    /// `blockers` is the first blocking shape's discs to turn around.
    [[nodiscard]] bool segmentFreeNear(const Vec2f& p, const Vec2f& q, int i, int j, DiscSet& blockers) const;

    /// True when the shapes separate the start from the goal: no route exists. Exact for unions
    /// of discs and capsules (a parity union-find over the shapes' overlap skeleton). Valid
    /// once ready().
    [[nodiscard]] bool separated() const { return separated_; }

    /// segmentFree's negation, with in `blockers` the discs a route can turn around to get past
    /// the shapes that block segment p-q: each blocking disc if it is wrappable, else the
    /// wrappable discs around it; for a blocking capsule, the wrappable discs that overlap it
    /// (its free ends among them).
    [[nodiscard]] bool segmentBlockers(const Vec2f& p, const Vec2f& q, int skipA, int skipB, DiscSet& blockers) const;
    /// The wrappable discs that overlap disc i or a capsule overlapping it: where a route goes
    /// when an arc of disc i is blocked.
    [[nodiscard]] DiscSet aroundDisc(int i) const { return neighbours_[i].around; }
    /// Every wrappable disc.
    [[nodiscard]] DiscSet wrappableDiscs() const { return wrappable_; }

    /// A superset of the capsules (bit w for capsule w) that come within `reach` plus their
    /// radius of point p (those farther by more than a rounding are left out): the others
    /// need no distance test.
    [[nodiscard]] std::uint32_t capsulesNear(const Vec2f& p, float reach) const {
        return capsulesIn(spanOf(p.x() - reach, p.x() + reach, p.y() - reach, p.y() + reach));
    }

    /// True when segment p-q properly crosses the centre line of some wall (its capsule's
    /// segment; touching an end does not count).
    [[nodiscard]] bool crossesWallLine(const Vec2f& p, const Vec2f& q) const {
        return crossesWallLine(p, cellOf(p), q, cellOf(q));
    }
    /// A point's column and row in the shape index (once the map is ready), so that a point
    /// tested many times (the goal, a wall corner) is placed once.
    struct Cell {
        std::uint8_t x = 0;
        std::uint8_t y = 0;
    };
    [[nodiscard]] Cell cellOf(const Vec2f& p) const {
        return Cell{static_cast<std::uint8_t>(xIndex_.cell(p.x())), static_cast<std::uint8_t>(yIndex_.cell(p.y()))};
    }
    /// crossesWallLine(p, q) with pc = cellOf(p), qc = cellOf(q).
    [[nodiscard]] [[gnu::always_inline]] bool crossesWallLine(const Vec2f& p, const Cell& pc, const Vec2f& q,
                                                              const Cell& qc) const;

private:
    enum class Phase : std::uint8_t { Index, Separation, Neighbours, Coverage, Done };
    /// Union-find over the skeleton's vertices with each vertex's crossing parity to its root.
    class ParityForest {
    public:
        void reset(int n);
        /// Joins u and v by a path of crossing parity `odd`; true when that closes a cycle whose
        /// parity is odd (the cycle separates the start from the goal).
        bool join(int u, int v, bool odd);

    private:
        int find(int v, int& parity) const;
        int n_ = 0;
        std::uint8_t parent_[kMaxDiscs + safety::kMaxWalls]{};
        std::uint8_t parity_[kMaxDiscs + safety::kMaxWalls]{};
        std::uint8_t size_[kMaxDiscs + safety::kMaxWalls]{};
    };
    /// A set of capsules, bit w for capsule w, in the smallest word that holds them (the index
    /// keeps 256 of these).
    using CapsuleSet = std::conditional_t<safety::kMaxWalls <= 8, std::uint8_t,
                                          std::conditional_t<safety::kMaxWalls <= 16, std::uint16_t, std::uint32_t>>;
    static_assert(safety::kMaxWalls <= 32, "a CapsuleSet holds every capsule");
    struct Neighbours {
        DiscSet discs = 0;        ///< overlapping discs (recorded by the separation test)
        CapsuleSet capsules = 0;  ///< overlapping capsules
        bool complete = true;     ///< false: more neighbours than kMaxNeighbours (arcs then check all)
        bool wrappable = true;
        DiscSet around = 0;  ///< see aroundDisc()
    };
    /// The shapes whose bounding boxes (widened by a margin well above rounding) reach a grid
    /// column, along one axis: from[c] those that start at or before column c, to[c] those
    /// that end at or after it. A segment's candidates along the axis are from[its last
    /// column] & to[its first]: a shape left out is surely outside the segment's box, so the
    /// segment tests (whose first step is that box test) skip it without changing an answer.
    static constexpr int kCells = 32;
    struct AxisIndex {
        float origin = 0.0f;
        float scale = 0.0f;  ///< columns per metre
        DiscSet discFrom[kCells]{};
        DiscSet discTo[kCells]{};
        CapsuleSet capsuleFrom[kCells]{};
        CapsuleSet capsuleTo[kCells]{};
        /// Inline: the segment tests place their boxes hundreds of times a plan.
        [[nodiscard]] [[gnu::always_inline]] int cell(float v) const {
            float t = (v - origin) * scale;  // non-decreasing in v, so the columns keep the boxes' order
            t = t > 0.0f ? t : 0.0f;         // NaN too
            t = t < static_cast<float>(kCells - 1) ? t : static_cast<float>(kCells - 1);
            return static_cast<int>(t);
        }
        void reset(float lo, float hi);
        void close();  ///< turns the start and end columns into from and to
    };
    /// The grid columns and rows of a box [loX, hiX] x [loY, hiY].
    struct Span {
        std::uint8_t x0, x1, y0, y1;
    };
    [[nodiscard]] Span spanOf(float loX, float hiX, float loY, float hiY) const {
        return Span{static_cast<std::uint8_t>(xIndex_.cell(loX)), static_cast<std::uint8_t>(xIndex_.cell(hiX)),
                    static_cast<std::uint8_t>(yIndex_.cell(loY)), static_cast<std::uint8_t>(yIndex_.cell(hiY))};
    }
    /// The discs (capsules) whose boxes can meet a box of that span: all when not indexed_.
    [[nodiscard]] DiscSet discsIn(const Span& s) const {
        if (!indexed_) return allOf(discs_.size());
        return xIndex_.discFrom[s.x1] & xIndex_.discTo[s.x0] & yIndex_.discFrom[s.y1] & yIndex_.discTo[s.y0];
    }
    [[nodiscard]] CapsuleSet capsulesIn(const Span& s) const {
        if (!indexed_) return static_cast<CapsuleSet>(allOf(capsules_.size()));
        return static_cast<CapsuleSet>(xIndex_.capsuleFrom[s.x1] & xIndex_.capsuleTo[s.x0] & yIndex_.capsuleFrom[s.y1] &
                                       yIndex_.capsuleTo[s.y0]);
    }
    /// One of the index's three steps (0, 1, 2); true after the last.
    bool indexStep(int step);
    /// Bits 0 .. n-1.
    [[nodiscard]] static std::uint32_t allOf(int n) { return n >= 32 ? ~0u : (std::uint32_t{1} << n) - 1u; }
    bool indexed_ = false;  ///< the index is built (the build's first step): before, queries test every shape

    Vector<Disc, kMaxDiscs> discs_;
    float inside2_[kMaxDiscs]{};  ///< each disc's (radius - kTouchM)^2, -1 if none (boundaryPointFree)
    Vector<Capsule, safety::kMaxWalls> capsules_;
    Neighbours neighbours_[kMaxDiscs]{};
    AxisIndex xIndex_;
    AxisIndex yIndex_;
    Span discSpan_[kMaxDiscs]{};  ///< each disc's widened box, as indexed
    Span capsuleSpan_[safety::kMaxWalls]{};
    void neighboursOf(int i);
    void coverageOf(int i);
    void aroundSets();
    /// One step of the separation test (see the .cpp); true when it found separation.
    bool separationStep(int i);
    [[nodiscard]] DiscSet aroundBlockingDisc(int k) const {
        return neighbours_[k].wrappable ? DiscSet{1} << static_cast<unsigned>(k) : neighbours_[k].around;
    }
    DiscSet wrappable_ = 0;
    Phase phase_ = Phase::Done;
    int cursor_ = 0;
    bool separated_ = false;
    bool full_ = true;               ///< MapScope::Full
    bool stopWhenSeparated_ = true;  ///< begin(): a separated map is done; build(): it is built whole
    ParityForest forest_;
    DiscSet aroundCapsule_[safety::kMaxWalls]{};  ///< wrappable discs that overlap capsule w
    Vec2f start_ = Vec2f::Zero();
    Vec2f goal_ = Vec2f::Zero();
};

namespace detail {
/// z of the cross product.
[[gnu::always_inline]] inline float cross(const Vec2f& a, const Vec2f& b) { return a.x() * b.y() - a.y() * b.x(); }
/// Segments p-q and a-b cross properly (not at an end, not along a line).
[[gnu::always_inline]] inline bool segmentsIntersect(const Vec2f& p, const Vec2f& q, const Vec2f& a, const Vec2f& b) {
    const Vec2f ab = b - a;
    const float d1 = cross(ab, p - a);
    const float d2 = cross(ab, q - a);
    if (!((d1 > 0.0f && d2 < 0.0f) || (d1 < 0.0f && d2 > 0.0f))) return false;  // p and q on one side
    const Vec2f pq = q - p;
    const float d3 = cross(pq, a - p);
    const float d4 = cross(pq, b - p);
    return (d3 > 0.0f && d4 < 0.0f) || (d3 < 0.0f && d4 > 0.0f);
}
}  // namespace detail

// Inline: the planner's heuristic tests hundreds of sight lines a plan.
inline bool PlanningMap::crossesWallLine(const Vec2f& p, const Cell& pc, const Vec2f& q, const Cell& qc) const {
    // The cells are non-decreasing in the coordinates: the span of the segment's box is that
    // of its ends' cells.
    const Span span{pc.x < qc.x ? pc.x : qc.x, pc.x < qc.x ? qc.x : pc.x, pc.y < qc.y ? pc.y : qc.y,
                    pc.y < qc.y ? qc.y : pc.y};
    const float loX = p.x() < q.x() ? p.x() : q.x();
    const float hiX = p.x() < q.x() ? q.x() : p.x();
    const float loY = p.y() < q.y() ? p.y() : q.y();
    const float hiY = p.y() < q.y() ? q.y() : p.y();
    for (CapsuleSet m = capsulesIn(span); m != 0u; m &= m - 1u) {
        const Capsule& c = capsules_[std::countr_zero(m)];
        // Both wall ends beyond one side of the segment's box (as their four comparisons).
        if ((c.a.x() < c.b.x() ? c.b.x() : c.a.x()) < loX || (c.a.x() < c.b.x() ? c.a.x() : c.b.x()) > hiX ||
            (c.a.y() < c.b.y() ? c.b.y() : c.a.y()) < loY || (c.a.y() < c.b.y() ? c.a.y() : c.b.y()) > hiY) {
            continue;
        }
        if (detail::segmentsIntersect(p, q, c.a, c.b)) return true;
    }
    return false;
}

/// Distance from p to segment a-b.
[[nodiscard]] float pointSegmentDistance(const Vec2f& p, const Vec2f& a, const Vec2f& b);
/// Distance between segments p-q and a-b (0 when they cross).
[[nodiscard]] float segmentSegmentDistance(const Vec2f& p, const Vec2f& q, const Vec2f& a, const Vec2f& b);

}  // namespace earshot::nav
