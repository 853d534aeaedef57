// SPDX-License-Identifier: MIT
#include "sim/site_scene.hpp"

#include <cmath>

namespace sim {

Pose poseAt(const RobotMotion& motion, double tS) {
    const Pose& p = motion.start;
    const double v = motion.speedMps;
    const double w = motion.yawRateRadps;
    const double theta = p.thetaRad + w * tS;
    if (std::fabs(w * tS) < 1e-9) {  // straight: the arc formula would divide by ~0
        return {p.xM + v * tS * std::cos(p.thetaRad), p.yM + v * tS * std::sin(p.thetaRad), theta};
    }
    return {p.xM + v / w * (std::sin(theta) - std::sin(p.thetaRad)),
            p.yM - v / w * (std::cos(theta) - std::cos(p.thetaRad)), theta};
}

Vec2 toWorld(const Pose& pose, Vec2 robotPoint) {
    const double c = std::cos(pose.thetaRad);
    const double s = std::sin(pose.thetaRad);
    return {pose.xM + c * robotPoint.x - s * robotPoint.y, pose.yM + s * robotPoint.x + c * robotPoint.y};
}

}  // namespace sim
