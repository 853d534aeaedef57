// SPDX-License-Identifier: MIT
#include "sim/grid_oracle.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace sim {
namespace {

double segmentDistance(Point p, const Wall& w) {
    const double dx = w.to.x - w.from.x;
    const double dy = w.to.y - w.from.y;
    const double len2 = dx * dx + dy * dy;
    double t = len2 > 0.0 ? ((p.x - w.from.x) * dx + (p.y - w.from.y) * dy) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    return std::hypot(p.x - (w.from.x + t * dx), p.y - (w.from.y + t * dy));
}

/// One of the 16 moves: the offset and the (up to two) cells it sweeps, relative to the origin.
struct Move {
    int dx;
    int dy;
    int sweeps;  // 0 or 2
    std::array<std::array<int, 2>, 2> swept;
    double length;  // in cells
};

constexpr int sign(int v) { return v > 0 ? 1 : -1; }

std::array<Move, 16> makeMoves() {
    std::array<Move, 16> moves{};
    int n = 0;
    for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
            const int ax = std::abs(dx);
            const int ay = std::abs(dy);
            const bool step = ax + ay == 1;
            const bool diagonal = ax == 1 && ay == 1;
            const bool knight = (ax == 2 && ay == 1) || (ax == 1 && ay == 2);
            if (!step && !diagonal && !knight) {
                continue;
            }
            Move m{dx, dy, 0, {}, std::sqrt(static_cast<double>(dx * dx + dy * dy))};
            if (diagonal) {
                m.sweeps = 2;
                m.swept = {{{dx, 0}, {0, dy}}};
            } else if (ax == 2) {  // passes the column between: below and above the half-way point
                m.sweeps = 2;
                m.swept = {{{sign(dx), 0}, {sign(dx), dy}}};
            } else if (ay == 2) {
                m.sweeps = 2;
                m.swept = {{{0, sign(dy)}, {dx, sign(dy)}}};
            }
            moves[static_cast<std::size_t>(n++)] = m;
        }
    }
    return moves;
}

const std::array<Move, 16> kMoves = makeMoves();

}  // namespace

GridWorld gridWorldOf(const Scenario& scenario, double clearanceM, double cellM) {
    GridWorld w;
    w.widthM = scenario.arenaWidthM;
    w.heightM = scenario.arenaHeightM;
    w.obstacles = scenario.obstacles;
    w.walls = scenario.walls;
    w.wallClearanceM = scenario.controller.wallClearanceM;
    w.clearanceM = clearanceM;
    w.cellM = cellM;
    return w;
}

GridOracle::GridOracle(GridWorld world) : world_(std::move(world)) {
    const double h = world_.cellM;
    // Cell i has its centre at (i + 1/2) h: the centres inside [0, width] are i < width / h + 1/2.
    nx_ = std::max(0, static_cast<int>(std::floor(world_.widthM / h + 0.5)));
    ny_ = std::max(0, static_cast<int>(std::floor(world_.heightM / h + 0.5)));
    free_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), 1);
    // Rasterise each keep-out zone over its bounding box only.
    const auto box = [&](double x0, double y0, double x1, double y1, auto&& blocked) {
        const int i0 = std::max(0, static_cast<int>(std::floor(x0 / h - 0.5)));
        const int j0 = std::max(0, static_cast<int>(std::floor(y0 / h - 0.5)));
        const int i1 = std::min(nx_ - 1, static_cast<int>(std::ceil(x1 / h - 0.5)));
        const int j1 = std::min(ny_ - 1, static_cast<int>(std::ceil(y1 / h - 0.5)));
        for (int j = j0; j <= j1; ++j) {
            for (int i = i0; i <= i1; ++i) {
                if (blocked(cellCentre(i, j))) {
                    free_[index(i, j)] = 0;
                }
            }
        }
    };
    for (const ObstacleSpec& o : world_.obstacles) {
        const double keep = o.radiusM + o.dBaseM + world_.clearanceM;
        box(o.center.x - keep, o.center.y - keep, o.center.x + keep, o.center.y + keep,
            [&](Point c) { return std::hypot(c.x - o.center.x, c.y - o.center.y) < keep; });
    }
    const double wallKeep = world_.wallClearanceM + world_.clearanceM;
    for (const Wall& w : world_.walls) {
        box(std::min(w.from.x, w.to.x) - wallKeep, std::min(w.from.y, w.to.y) - wallKeep,
            std::max(w.from.x, w.to.x) + wallKeep, std::max(w.from.y, w.to.y) + wallKeep,
            [&](Point c) { return segmentDistance(c, w) < wallKeep; });
    }
}

bool GridOracle::isFreePoint(Point p) const {
    if (!(p.x >= 0.0 && p.x <= world_.widthM && p.y >= 0.0 && p.y <= world_.heightM)) {
        return false;
    }
    for (const ObstacleSpec& o : world_.obstacles) {
        if (std::hypot(p.x - o.center.x, p.y - o.center.y) < o.radiusM + o.dBaseM + world_.clearanceM) {
            return false;
        }
    }
    for (const Wall& w : world_.walls) {
        if (segmentDistance(p, w) < world_.wallClearanceM + world_.clearanceM) {
            return false;
        }
    }
    return true;
}

long GridOracle::snap(Point p, double& distanceM) const {
    const double h = world_.cellM;
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
        return -1;
    }
    const int ci = static_cast<int>(std::floor(std::clamp(p.x / h, -4.0, nx_ + 4.0)));
    const int cj = static_cast<int>(std::floor(std::clamp(p.y / h, -4.0, ny_ + 4.0)));
    long best = -1;
    double bestD = 1.5 * h;
    for (int j = cj - 2; j <= cj + 2; ++j) {
        for (int i = ci - 2; i <= ci + 2; ++i) {
            if (!isFreeCell(i, j)) {
                continue;
            }
            const Point c = cellCentre(i, j);
            const double d = std::hypot(c.x - p.x, c.y - p.y);
            if (d <= bestD && (best < 0 || d < bestD)) {
                best = static_cast<long>(index(i, j));
                bestD = d;
            }
        }
    }
    distanceM = bestD;
    return best;
}

bool GridOracle::route(Point from, Point to, double& lengthM, std::vector<Point>* route) const {
    double snapFrom = 0.0;
    double snapTo = 0.0;
    const long s = snap(from, snapFrom);
    const long g = snap(to, snapTo);
    if (s < 0 || g < 0) {
        return false;
    }
    const double h = world_.cellM;
    const std::size_t n = free_.size();
    const int gi = static_cast<int>(g % nx_);
    const int gj = static_cast<int>(g / nx_);
    // A* on cell units with the Euclidean heuristic: consistent for Euclidean step costs, so the
    // first time the goal is popped its cost is the shortest.
    std::vector<double> cost(n, std::numeric_limits<double>::infinity());
    std::vector<std::int32_t> parent(n, -1);
    std::vector<std::uint8_t> closed(n, 0);
    using Entry = std::pair<double, std::int32_t>;  // (cost + heuristic, cell)
    std::vector<Entry> heap;
    heap.reserve(1024);
    const auto later = [](const Entry& a, const Entry& b) { return a.first > b.first; };
    const auto heuristic = [&](int i, int j) {
        return std::hypot(static_cast<double>(i - gi), static_cast<double>(j - gj));
    };
    const auto si = static_cast<int>(s % nx_);
    const auto sj = static_cast<int>(s / nx_);
    cost[static_cast<std::size_t>(s)] = 0.0;
    heap.emplace_back(heuristic(si, sj), static_cast<std::int32_t>(s));
    bool found = false;
    while (!heap.empty()) {
        std::pop_heap(heap.begin(), heap.end(), later);
        const std::int32_t cell = heap.back().second;
        heap.pop_back();
        const auto u = static_cast<std::size_t>(cell);
        if (closed[u] != 0) {
            continue;
        }
        closed[u] = 1;
        if (static_cast<long>(cell) == g) {
            found = true;
            break;
        }
        const int i = cell % nx_;
        const int j = cell / nx_;
        for (const Move& m : kMoves) {
            const int ti = i + m.dx;
            const int tj = j + m.dy;
            if (!isFreeCell(ti, tj)) {
                continue;
            }
            bool clear = true;
            for (int k = 0; k < m.sweeps; ++k) {
                const auto& c = m.swept[static_cast<std::size_t>(k)];
                clear = clear && isFreeCell(i + c[0], j + c[1]);
            }
            const std::size_t v = index(ti, tj);
            if (!clear || closed[v] != 0) {
                continue;
            }
            const double c = cost[u] + m.length;
            if (c < cost[v]) {
                cost[v] = c;
                parent[v] = cell;
                heap.emplace_back(c + heuristic(ti, tj), static_cast<std::int32_t>(v));
                std::push_heap(heap.begin(), heap.end(), later);
            }
        }
    }
    if (!found) {
        return false;
    }
    lengthM = snapFrom + cost[static_cast<std::size_t>(g)] * h + snapTo;
    if (route != nullptr) {
        route->clear();
        route->push_back(to);
        for (std::int32_t c = static_cast<std::int32_t>(g); c >= 0; c = parent[static_cast<std::size_t>(c)]) {
            route->push_back(cellCentre(c % nx_, c / nx_));
        }
        route->push_back(from);
        std::reverse(route->begin(), route->end());
    }
    return true;
}

GridSolution GridOracle::solve(Point start, const std::vector<Point>& waypoints) const {
    GridSolution out;
    out.solvable = true;
    Point from = start;
    for (const Point& wp : waypoints) {
        GridLeg leg;
        leg.solvable = route(from, wp, leg.lengthM, nullptr);
        if (!leg.solvable) {
            leg.lengthM = 0.0;
        }
        out.solvable = out.solvable && leg.solvable;
        out.totalLengthM += leg.lengthM;
        out.legs.push_back(leg);
        from = wp;
    }
    return out;
}

}  // namespace sim
