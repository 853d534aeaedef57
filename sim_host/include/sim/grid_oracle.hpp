// SPDX-License-Identifier: MIT
#pragma once
// A solvability oracle independent of any firmware planner: shortest routes on an occupancy grid
// at the full margins plus a clearance, in double precision.
//
// A cell centre is free iff it lies inside the arena, is at least r + d_base + clearance from
// every obstacle centre and at least wallClearance + clearance from every wall segment. Routes
// run between free cell centres with 16-connectivity (the 8 neighbours and the 8 knight moves),
// never cutting a corner: a move is allowed only if the cells it sweeps are free (both side cells
// of a diagonal; for a knight move the two cells it passes). Step cost = Euclidean length. A
// start or goal point snaps to its nearest free cell centre within 1.5 h; the snap distances are
// part of the reported length, so the route polyline runs from the point itself.
//
// Error bound against the Euclidean shortest route L at the same margins (h = cell size):
//  - direction: a 16-connected path overestimates a straight run by at most
//    1 / cos(atan(1/2) / 2) - 1 = 2.75 % (the widest angle between neighbouring move directions
//    is atan(1/2) = 26.6 deg);
//  - cells: free centres lie inside the continuous free set, and the route detours around the
//    grid's staircase boundary, which adds at most about 3 h (snaps of <= 1.5 h at each end,
//    plus the offset of the boundary cells);
//  - moves may cut an inflated disc of radius R by at most the sagitta of a knight move,
//    5 h^2 / (8 R) (3 mm at h = 0.05 m and R = 0.5 m), so L can exceed the grid length only by
//    that order.
//  So  L - 0.01 L <= length <= 1.0275 L + 3 h  in the tests (tests/sim/test_grid_oracle.cpp).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/scenario.hpp"

namespace sim {

/// What the oracle sees of a site.
struct GridWorld {
    double widthM = 10.0;  ///< arena [0, widthM] x [0, heightM]
    double heightM = 10.0;
    std::vector<ObstacleSpec> obstacles;  ///< kept at r + d_base + clearance
    std::vector<Wall> walls;              ///< kept at wallClearanceM + clearance (boundary walls included)
    double wallClearanceM = 0.15;
    double clearanceM = 0.05;  ///< planning clearance added to every margin
    double cellM = 0.05;       ///< grid cell size h
};

/// The world of a scenario: its arena, obstacles (full margin), walls and wall clearance.
[[nodiscard]] GridWorld gridWorldOf(const Scenario& scenario, double clearanceM = 0.05, double cellM = 0.05);

struct GridLeg {
    bool solvable = false;
    double lengthM = 0.0;  ///< shortest route (0 when not solvable)
};

struct GridSolution {
    std::vector<GridLeg> legs;  ///< start -> wp1, wp1 -> wp2, ...
    bool solvable = false;      ///< every leg
    double totalLengthM = 0.0;  ///< sum of the legs (the solvable ones, when not all are)
};

class GridOracle {
public:
    explicit GridOracle(GridWorld world);

    /// Shortest route from `from` to `to`. False when either end has no free cell within 1.5 h
    /// or no route connects them. On success lengthM is the route length and route (if not null)
    /// the polyline: from, the cell centres, to.
    [[nodiscard]] bool route(Point from, Point to, double& lengthM, std::vector<Point>* route = nullptr) const;

    /// Whether a route connects the two points.
    [[nodiscard]] bool connected(Point from, Point to) const {
        double length = 0.0;
        return route(from, to, length, nullptr);
    }

    /// Every leg of start -> waypoints.
    [[nodiscard]] GridSolution solve(Point start, const std::vector<Point>& waypoints) const;

    /// The free test of the grid, for a point anywhere (not only a cell centre).
    [[nodiscard]] bool isFreePoint(Point p) const;
    [[nodiscard]] int columns() const { return nx_; }
    [[nodiscard]] int rows() const { return ny_; }
    [[nodiscard]] bool isFreeCell(int i, int j) const {
        return i >= 0 && j >= 0 && i < nx_ && j < ny_ && free_[index(i, j)] != 0;
    }
    [[nodiscard]] Point cellCentre(int i, int j) const { return {(i + 0.5) * world_.cellM, (j + 0.5) * world_.cellM}; }

private:
    [[nodiscard]] std::size_t index(int i, int j) const {
        return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i);
    }
    /// Nearest free cell within 1.5 h of p (-1: none), and its distance.
    [[nodiscard]] long snap(Point p, double& distanceM) const;

    GridWorld world_;
    int nx_ = 0;
    int ny_ = 0;
    std::vector<std::uint8_t> free_;
};

}  // namespace sim
