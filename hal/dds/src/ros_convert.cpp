// SPDX-License-Identifier: MIT
#include "hal_dds/ros_convert.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "earshot/math/scalar.hpp"

namespace hal::dds {

namespace {

// Within [-limit, limit]; false for NaN (every comparison with NaN is false) and for +-inf.
[[nodiscard]] bool within(double x, double limit) { return x >= -limit && x <= limit; }

[[nodiscard]] bool finite(double x) { return std::isfinite(x); }

// An angle in [-pi, pi] (double) as a float in [-pi, pi), the loop's range. Rounded once: float
// pi is a hair above pi, so an angle that rounds to it is folded to -pi (1e-7 rad away).
[[nodiscard]] float toLoopAngle(double a) {
    const float f = static_cast<float>(a);
    return f >= earshot::math::kPi ? -earshot::math::kPi : f;
}

}  // namespace

bool yawFromQuaternion(const geometry_msgs_msg_dds__Quaternion_& q, double& yawRad) {
    if (!finite(q.x) || !finite(q.y) || !finite(q.z) || !finite(q.w)) return false;
    const double n2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
    // Compared squared: no sqrt, and the band is the same one.
    if (!(n2 >= kMinQuaternionNorm * kMinQuaternionNorm && n2 <= kMaxQuaternionNorm * kMaxQuaternionNorm)) return false;
    // The first column of the rotation matrix times |q|^2: the body x axis, whose heading is the
    // yaw (ZYX convention) and whose length in the ground plane is |cos pitch| |q|^2.
    const double sinPart = 2.0 * (q.w * q.z + q.x * q.y);
    const double cosPart = q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z;
    if (std::hypot(sinPart, cosPart) < kMinHeadingProjection * n2) return false;
    yawRad = std::atan2(sinPart, cosPart);
    return true;
}

bool odomSampleFromRos(const nav_msgs_msg_dds__Odometry_& m, std::uint64_t receivedUs, hal::OdomSample& out) {
    // Our monotonic receipt time, not header.stamp: that is the publisher's ROS time (wall
    // clock or /clock sim time), on another time base than the loop's hal::Clock.
    out = hal::OdomSample{};
    out.timestampUs = receivedUs;
    const double x = m.pose.pose.position.x;
    const double y = m.pose.pose.position.y;
    const double v = m.twist.twist.linear.x;  // child_frame_id (body) frame: forward speed
    double yaw = 0.0;
    if (!within(x, kMaxAbsPositionM) || !within(y, kMaxAbsPositionM) || !within(v, kMaxAbsSpeedMps) ||
        !yawFromQuaternion(m.pose.pose.orientation, yaw)) {
        return false;
    }
    out.state.x = static_cast<float>(x);
    out.state.y = static_cast<float>(y);
    out.state.v = static_cast<float>(v);
    out.state.theta = toLoopAngle(yaw);  // atan2: [-pi, pi]
    out.valid = true;
    return true;
}

bool velocityCommandFromRos(const geometry_msgs_msg_dds__Twist_& m, std::uint64_t receivedUs, hal::VelocityCommand& out,
                            bool& ignoredNonZero) {
    // != 0 is also true for NaN: a NaN in a dropped component is reported, not hidden.
    ignoredNonZero = m.linear.y != 0.0 || m.linear.z != 0.0 || m.angular.x != 0.0 || m.angular.y != 0.0;
    out = hal::VelocityCommand{};
    out.timestampUs = receivedUs;
    if (!within(m.linear.x, kMaxAbsSpeedMps) || !within(m.angular.z, kMaxAbsYawRateRadps)) return false;
    out.vMps = static_cast<float>(m.linear.x);
    out.omegaRadps = static_cast<float>(m.angular.z);
    out.valid = true;
    return true;
}

void twistFromCommand(float vMps, float omegaRadps, geometry_msgs_msg_dds__Twist_& out) {
    out = geometry_msgs_msg_dds__Twist_{};
    out.linear.x = static_cast<double>(vMps);
    out.angular.z = static_cast<double>(omegaRadps);
}

ScanCheck checkScan(const sensor_msgs_msg_dds__LaserScan_& m) {
    ScanCheck c;
    c.beams = m.ranges._length;
    const bool shapeOk = c.beams > 0 && c.beams <= kMaxScanBeams && m.ranges._buffer != nullptr;
    const bool anglesOk = std::isfinite(m.angle_min) && std::isfinite(m.angle_max) &&
                          std::isfinite(m.angle_increment) && m.angle_increment != 0.0f;
    const bool rangesOk = std::isfinite(m.range_min) && m.range_min >= 0.0f && m.range_min < m.range_max;
    if (!shapeOk || !anglesOk || !rangesOk) return c;
    c.ok = true;
    for (std::uint32_t i = 0; i < c.beams; ++i) {
        const float r = m.ranges._buffer[i];
        // Finite first: range_max may be +inf, and +inf <= +inf.
        if (!std::isfinite(r) || r < m.range_min || r > m.range_max) continue;
        if (c.validReturns == 0 || r < c.nearestRangeM) {
            c.nearestRangeM = r;
            c.nearestIndex = i;
        }
        ++c.validReturns;
    }
    if (c.validReturns > 0) {
        // In double: angle_min + i * increment accumulates no float error over 4096 beams.
        const double bearing = static_cast<double>(m.angle_min) +
                               static_cast<double>(c.nearestIndex) * static_cast<double>(m.angle_increment);
        c.nearestBearingRad = toLoopAngle(std::remainder(bearing, 2.0 * std::numbers::pi));
    }
    return c;
}

bool stampFromWallNs(std::uint64_t wallNs, builtin_interfaces_msg_dds__Time_& out) {
    constexpr std::uint64_t kNsPerS = 1000000000ULL;
    constexpr auto kMaxSec = static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max());
    const std::uint64_t sec = wallNs / kNsPerS;
    if (sec > kMaxSec) {
        out.sec = std::numeric_limits<std::int32_t>::max();
        out.nanosec = static_cast<std::uint32_t>(kNsPerS - 1);
        return false;
    }
    out.sec = static_cast<std::int32_t>(sec);
    out.nanosec = static_cast<std::uint32_t>(wallNs % kNsPerS);
    return true;
}

bool fillHeader(std::uint64_t wallNs, const char* frameId, std_msgs_msg_dds__Header_& out) {
    // The generated C type's string is char*; Cyclone's writer only reads it.
    out.frame_id = const_cast<char*>(frameId != nullptr ? frameId : "");
    return stampFromWallNs(wallNs, out.stamp);
}

}  // namespace hal::dds
