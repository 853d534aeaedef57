// SPDX-License-Identifier: MIT
#pragma once
// Shortest routes among discs and capsules (docs/navigation.md). A shortest route around
// circles is made of common tangents and arcs, so the planner searches the tangent graph: its
// nodes are the points where a tangent arrives on a disc (turning one way or the other), its
// edges an arc on that disc and the next tangent. A* with the straight-line distance to the
// goal, lazily: a candidate's arc and tangent are checked for collisions only when it is
// taken from the open list. Before searching, PlanningMap::separated() answers "no route" at
// once. The heuristic is the shortest way to the goal around the walls alone, taken as lines
// (a lower bound: the route also keeps clear of the obstacles and the walls' clearance), which
// keeps a search from filling a room when the goal is behind a wall. The search is focused: it turns only around the discs found in the way of the
// segments and arcs it has checked (and offers each newly found disc from every node it has
// already expanded), so it is the exact shortest route over those discs; should that end
// without a route, it searches again around every disc. Fixed capacities, no recursion, and the search runs a bounded number of expansions per
// call, so a plan can be spread over control ticks.
#include <cstdint>

#include "earshot/container/vector.hpp"
#include "earshot/nav/planning_map.hpp"
#include "earshot/nav/route.hpp"
#include "earshot/nav/tangent.hpp"

namespace earshot::nav {

inline constexpr int kMaxExpanded = 128;  ///< nodes the search can settle
inline constexpr int kMaxOpen = 512;      ///< candidates waiting in the open list
/// Work units of RoutePlanner::step(). A unit is about 100 Cortex-M4 instructions (the route
/// benchmark's figures, docs/navigation.md), so a budget in units bounds a tick's share.
inline constexpr int kCheckWork = 25;     ///< a candidate's collision check (its arc, its tangent against every shape)
inline constexpr int kOfferWork = 7;      ///< a tangent computed, tested near its ends and queued
inline constexpr int kBoundWork = 9;      ///< one toGoalBound() (a disc's, or a candidate's when raised)
inline constexpr int kCornersWork = 10;   ///< one wall's ends tested as corners
inline constexpr int kDominanceWork = 4;  ///< a settled arrival compared with earlier ones on its disc
inline constexpr int kFinishWork = 30;    ///< writing the found route out (tangents, arc polygons)
inline constexpr int kCornerRoundWork = 25;  ///< one Dijkstra round over them

/// Which discs the search turns around: those found in the way (the planner's default, with
/// Exhaustive as its fallback), or every disc from the start (a reference for tests).
enum class SearchScope : std::uint8_t { Focused, Exhaustive };

enum class PlanStatus : std::uint8_t {
    Idle,         ///< no search started
    Searching,    ///< call step() again
    Found,        ///< route() holds the shortest route
    Unreachable,  ///< no route exists (the shapes separate start and goal, or the goal is inside one)
    Exhausted,    ///< the search ran out of capacity before finding a route (counted; treated as no route)
};

class RoutePlanner {
public:
    /// Starts a search on `map`, which must stay unchanged until the search ends. A goal in
    /// straight view, or a separated one, is answered here.
    PlanStatus begin(const PlanningMap& map, SearchScope scope = SearchScope::Focused);
    /// True, and route() the straight line, when the goal is in straight view: needs only the
    /// map's shapes (PlanningMap::begin()), not the rest of its build.
    bool straight(const PlanningMap& map);
    /// Runs about `budget` units of the search: offering one tangent to the open list is a
    /// unit, taking a candidate from it one, checking its arc and tangent for collisions
    /// kCheckWork. A node's tangents are offered over as many calls as the budget needs.
    PlanStatus step(int budget);

    [[nodiscard]] PlanStatus status() const { return status_; }
    [[nodiscard]] const Route& route() const { return route_; }
    /// Expansions and the open list's peak size of the last search (for the capacity figures).
    [[nodiscard]] int expansions() const { return expanded_.size(); }
    [[nodiscard]] int peakOpen() const { return peakOpen_; }
    /// The open list was full and dropped its worst candidates (the route may be longer than
    /// the shortest, and an exhausted search is reported as Exhausted, not Unreachable).
    [[nodiscard]] bool overflowed() const { return overflowed_; }
    /// The search turned around every disc (the focused search over the discs found in the way
    /// ended without a route although the shapes do not separate start and goal).
    [[nodiscard]] bool exhaustive() const { return exhaustive_; }

private:
    struct Node {
        Vec2f normal = Vec2f::Zero();  ///< arrival normal on the disc
        float g = 0.0f;                ///< route length to the arrival point
        std::int16_t parent = -1;      ///< index into expanded_, -1 for the start
        std::int8_t disc = -1;         ///< disc index; -1 the start, discCount() the goal
        std::int8_t dir = 1;
    };
    struct Candidate {
        float f = 0.0f;
        float g = 0.0f;
        std::uint8_t parent = 0;  ///< index into expanded_ (kMaxExpanded <= 256)
        std::int8_t disc = 0;
        std::int8_t dir = 1;   ///< 0: deferred, both directions to `disc` still to be offered
        bool bounded = false;  ///< f includes toGoalBound() (else only the straight-line distance)
    };
    static_assert(kMaxExpanded <= 256, "a candidate's parent index is one byte");
    static constexpr int kMaxIds = 4 * (kMaxDiscs + 1) * (kMaxDiscs + 1);

    [[nodiscard]] int idOf(int parent, int disc, int dir) const;
    [[nodiscard]] bool closed(int id) const { return (closed_[id >> 5] >> (id & 31)) & 1u; }
    void close(int id) { closed_[id >> 5] |= 1u << (id & 31); }
    /// The tangent from expanded node `parent` to (disc, dir); false if none.
    [[nodiscard]] [[gnu::always_inline]] bool legOf(int parent, int disc, int dir, Tangent& leg) const;
    void push(const Candidate& c);
    /// A full open list drops its worse half (see push()).
    [[gnu::noinline]] void shed();
    /// Offers the tangent from expanded node `node` to (disc, dir) to the open list, if its
    /// local tests pass (a failed one activates the discs around the ends).
    void offer(int node, int disc, int dir);
    /// A deferred pair: both tangents from `node` to `disc`, on one centre line, offered (+1 first).
    [[gnu::always_inline]] void offerPair(int node, int disc);
    /// offer() once the tangent `leg` is known.
    void offerLeg(int node, int disc, int dir, const Tangent& leg);
    /// The candidate of a tangent that passed its local tests, queued (offerLeg(), offerPair()).
    [[gnu::always_inline]] void queue(int node, int disc, int dir, const Vec2f& departNormal, const Vec2f& arrive,
                                      float lengthM);
    [[nodiscard]] [[gnu::always_inline]] Candidate pop();
    /// Offers tangents of the node being expanded, up to `budget` units; returns the units used.
    int expandSome(int budget);
    /// Queues the tangents from expanded node `node` (at point `at`, `atToGoal` from the goal)
    /// to disc `disc` as one deferred candidate, keyed by a lower bound on their f (the
    /// tangents themselves are computed only if it reaches the top of the open list).
    [[gnu::always_inline]] void defer(int node, int disc, const Vec2f& at, float atToGoal);
    [[nodiscard]] Vec2f pointOf(int node) const;
    /// Offers the newly found discs from the nodes expanded before they were found.
    int reofferSome(int budget);
    /// Adds the discs of `found` that are not yet searched (see step()).
    void activate(DiscSet found);
    /// Clears the search and starts it from the start node.
    void restart();
    [[nodiscard]] bool dominated(int disc, int dir, const Vec2f& normal, float g) const;
    /// For toGoalBound(): the wall corners a shortest way around the walls turns at, and (one
    /// Dijkstra round per settleCorner(), true when done) each one's way to the goal.
    void cornersOf(int w);
    void cornerDistances();
    bool settleCorner();
    /// discToGoal_[i]: a bound for disc i, for defer() (step() computes it once disc i is active).
    void boundDisc(int i);
    /// Runs about `budget` units of those preparations; returns the units used.
    int prepareSome(int budget);
    /// A lower bound on the route length from `a` to the goal (the A* heuristic). Candidates
    /// are queued with the straight-line distance (cheaper, and lower) and raised to this one
    /// when they reach the top of the open list.
    [[nodiscard]] float toGoalBound(const Vec2f& a) const;
    void finish(int goalNode);

    static constexpr int kMaxCorners = 2 * safety::kMaxWalls;
    const PlanningMap* map_ = nullptr;
    Vector<Vec2f, kMaxCorners> corners_;           ///< wall ends a way around the walls can turn at
    float cornerToGoal_[kMaxCorners]{};            ///< each one's shortest way to the goal around the walls
    PlanningMap::Cell cornerCell_[kMaxCorners]{};  ///< their cells, and the goal's, for crossesWallLine()
    PlanningMap::Cell goalCell_{};
    float discToGoal_[kMaxDiscs]{};  ///< a lower bound on the way from any point of disc i to the goal
    DiscSet boundsKnown_ = 0;        ///< the discs whose discToGoal_ is computed (this plan's map)
    enum class Prep : std::uint8_t { Corners, Dijkstra, Done };
    Prep prep_ = Prep::Done;
    int prepCursor_ = 0;
    std::uint32_t settled_ = 0;  ///< corners settled by Dijkstra
    PlanStatus status_ = PlanStatus::Idle;
    Vector<Node, kMaxExpanded> expanded_;
    Vector<Candidate, kMaxOpen> open_;  ///< binary min-heap on f
    std::uint32_t closed_[(kMaxIds + 31) / 32]{};
    Route route_{};
    int peakOpen_ = 0;
    bool overflowed_ = false;  ///< the open list dropped candidates (the route may not be the shortest)
    int expanding_ = -1;       ///< node whose tangents are being offered, -1 for none
    int finishing_ = -1;       ///< the goal node whose route is still to be written out
    int expandNext_ = 0;       ///< next disc to offer a tangent to
    DiscSet active_ = 0;       ///< discs the search turns around
    DiscSet pending_ = 0;      ///< found discs still to be offered from earlier nodes
    DiscSet foundLater_ = 0;   ///< found during that pass: offered in the next
    int reofferNode_ = 0;      ///< next earlier node to offer them from
    bool exhaustive_ = false;  ///< every wrappable disc is active
};

}  // namespace earshot::nav
