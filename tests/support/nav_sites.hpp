// SPDX-License-Identifier: MIT
#pragma once
// Random planning sites for the route tests, drawn in double precision inside [0.5, 11.5]^2:
// loose discs and clusters of overlapping discs, rings of discs around the goal (or the start)
// whose gaps are a little narrower or wider than the two margins, walled boxes with or without
// a doorway, a long wall with a doorway between start and goal, and a few loose walls. The
// start and the goal keep clear of every shape (at the planning clearance) by a set distance.
#include <algorithm>
#include <cmath>
#include <vector>

#include "earshot/safety/world.hpp"
#include "lcg.hpp"

namespace support {

struct SiteDisc {
    double x, y, r, d;  ///< centre, physical radius, full-risk margin
};

struct SiteWall {
    double ax, ay, bx, by;
};

struct NavSite {
    std::vector<SiteDisc> discs;
    std::vector<SiteWall> walls;
    double wallClearance = 0.15;
    double sx = 0, sy = 0, gx = 0, gy = 0;

    [[nodiscard]] earshot::safety::World world() const {
        earshot::safety::World w;
        for (const SiteDisc& d : discs) {
            (void)w.obstacles.push(
                earshot::safety::Obstacle{earshot::Vec2f(static_cast<float>(d.x), static_cast<float>(d.y)),
                                          static_cast<float>(d.r), static_cast<float>(d.d)});
        }
        for (const SiteWall& s : walls) {
            (void)w.walls.push(earshot::safety::Wall{earshot::Vec2f(static_cast<float>(s.ax), static_cast<float>(s.ay)),
                                                     earshot::Vec2f(static_cast<float>(s.bx), static_cast<float>(s.by)),
                                                     static_cast<float>(wallClearance)});
        }
        return w;
    }
    [[nodiscard]] earshot::Vec2f start() const {
        return earshot::Vec2f(static_cast<float>(sx), static_cast<float>(sy));
    }
    [[nodiscard]] earshot::Vec2f goal() const { return earshot::Vec2f(static_cast<float>(gx), static_cast<float>(gy)); }
};

/// Distance from (px, py) to segment a-b.
inline double segmentPointDistance(double ax, double ay, double bx, double by, double px, double py) {
    const double ex = bx - ax;
    const double ey = by - ay;
    const double l2 = ex * ex + ey * ey;
    double t = l2 > 0.0 ? ((px - ax) * ex + (py - ay) * ey) / l2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    return std::hypot(px - (ax + t * ex), py - (ay + t * ey));
}

/// Signed clearance of a point from the site's shapes kept at their margin plus `clearance`
/// (> 0 outside every shape): min over discs of |p - c| - (r + d + clearance) and over walls of
/// distance - (wallClearance + clearance).
inline double clearanceOf(const NavSite& s, double px, double py, double clearance) {
    double best = 1e30;
    for (const SiteDisc& d : s.discs) {
        best = std::min(best, std::hypot(px - d.x, py - d.y) - (d.r + d.d + clearance));
    }
    for (const SiteWall& w : s.walls) {
        best = std::min(best, segmentPointDistance(w.ax, w.ay, w.bx, w.by, px, py) - (s.wallClearance + clearance));
    }
    return best;
}

/// A random site; start and goal keep `keep` clear of every shape at `clearance`.
inline NavSite randomNavSite(Lcg& rng, double clearance, double keep) {
    auto u = [&](double a, double b) { return a + (b - a) * rng.uniform(); };
    constexpr double kPi = 3.14159265358979323846;
    for (;;) {
        NavSite s;
        const int kind = rng.below(5);  // 0 loose, 1 ring, 2 box, 3 wall with doorway, 4 both ring and wall
        double cx = u(4.0, 8.0);
        double cy = u(4.0, 8.0);
        const bool enclosedStart = rng.below(4) == 0;
        if (kind == 1 || kind == 4) {
            const int k = 8 + rng.below(5);
            const double ringR = u(1.2, 1.8);
            const double gap = u(-0.25, 0.3);  // free width between neighbouring margins
            const double margin = std::max(0.15, (2.0 * ringR * std::sin(kPi / k) - gap) / 2.0);
            double d = u(0.0, 0.3);
            double r = margin - clearance - d;
            if (r < 0.1) {
                r = 0.1;
                d = std::max(0.0, margin - clearance - r);
            }
            if (r > 0.8) {
                r = 0.8;
                d = margin - clearance - r;
            }
            const double phase = u(0.0, 2.0 * kPi);
            for (int i = 0; i < k; ++i) {
                const double a = phase + 2.0 * kPi * i / k;
                s.discs.push_back({cx + ringR * std::cos(a), cy + ringR * std::sin(a), r, d});
            }
        }
        if (kind == 2) {
            const double half = u(0.8, 1.5);
            const double x0 = cx - half, x1 = cx + half, y0 = cy - half, y1 = cy + half;
            const double door = rng.below(4) == 0 ? 0.0 : u(0.1, 1.2);
            const int side = rng.below(4);
            const double corners[5][2] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, {x0, y0}};
            for (int i = 0; i < 4; ++i) {
                const double* a = corners[i];
                const double* b = corners[i + 1];
                if (i == side && door > 0.0) {
                    const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
                    const double t0 = u(0.1, std::max(0.11, 0.9 - door / len));
                    const double t1 = std::min(1.0, t0 + door / len);
                    s.walls.push_back({a[0], a[1], a[0] + t0 * (b[0] - a[0]), a[1] + t0 * (b[1] - a[1])});
                    if (t1 < 1.0) {
                        s.walls.push_back({a[0] + t1 * (b[0] - a[0]), a[1] + t1 * (b[1] - a[1]), b[0], b[1]});
                    }
                } else {
                    s.walls.push_back({a[0], a[1], b[0], b[1]});
                }
            }
        }
        if (kind == 3 || kind == 4) {
            const double x = kind == 4 ? (cx < 6.0 ? cx + 2.5 : cx - 2.5) : u(4.0, 8.0);
            const double doorY = u(3.0, 9.0);
            const double door = u(0.2, 2.0);
            s.walls.push_back({x, 1.0, x, doorY - door / 2});
            s.walls.push_back({x, doorY + door / 2, x, 11.0});
        }
        // Loose discs, half of the time in clusters of overlapping ones.
        const int room = 16 - static_cast<int>(s.discs.size());
        const int loose = std::min(room, rng.below(kind == 0 ? 14 : 7));
        const bool clustered = rng.below(2) == 0;
        const double kx = u(3.0, 9.0), ky = u(3.0, 9.0);
        for (int i = 0; i < loose; ++i) {
            const double r = u(0.1, 0.8);
            const double d = u(0.0, 0.3);
            if (clustered && i % 2 == 0) {
                s.discs.push_back({kx + u(-1.0, 1.0), ky + u(-1.0, 1.0), r, d});
            } else {
                s.discs.push_back({u(2.0, 10.0), u(2.0, 10.0), r, d});
            }
        }
        // Loose walls in the remaining capacity.
        const int walls = std::min(8 - static_cast<int>(s.walls.size()), rng.below(3));
        for (int i = 0; i < walls; ++i) {
            const double x = u(2.5, 9.5), y = u(2.5, 9.5), a = u(0.0, kPi), len = u(0.5, 2.5);
            s.walls.push_back({x, y, x + len * std::cos(a), y + len * std::sin(a)});
        }
        // The goal at the enclosure's centre (ring or box) or anywhere; the start anywhere.
        bool placed = false;
        for (int attempt = 0; attempt < 200 && !placed; ++attempt) {
            if (kind == 1 || kind == 2 || kind == 4) {
                s.gx = cx + u(-0.3, 0.3);
                s.gy = cy + u(-0.3, 0.3);
            } else {
                s.gx = u(1.0, 11.0);
                s.gy = u(1.0, 11.0);
            }
            s.sx = kind == 3 ? u(1.0, 3.5) : u(1.0, 11.0);
            s.sy = u(1.0, 11.0);
            placed = clearanceOf(s, s.gx, s.gy, clearance) > keep && clearanceOf(s, s.sx, s.sy, clearance) > keep &&
                     std::hypot(s.gx - s.sx, s.gy - s.sy) > 1.0;
        }
        if (!placed) continue;
        if (enclosedStart) {
            std::swap(s.sx, s.gx);
            std::swap(s.sy, s.gy);
        }
        return s;
    }
}

}  // namespace support
