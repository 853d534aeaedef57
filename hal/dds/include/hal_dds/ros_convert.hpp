// SPDX-License-Identifier: MIT
#pragma once
// Conversions between the ROS 2 wire types (ros_types.hpp) and the HAL types. Pure functions: no
// allocation, no DDS calls, no clock; every input is treated as untrusted (it came off the wire).
#include <cstdint>

#include "hal/command_source.hpp"
#include "hal/odometry_source.hpp"
#include "hal_dds/ros_types.hpp"

namespace hal::dds {

/// Bounds beyond which a value is not a plausible reading but a fault (or a unit error).
inline constexpr double kMaxAbsPositionM = 1.0e6;
inline constexpr double kMaxAbsSpeedMps = 50.0;
inline constexpr double kMaxAbsYawRateRadps = 50.0;
/// A quaternion whose norm is outside this band is corrupt rather than merely unnormalised.
inline constexpr double kMinQuaternionNorm = 0.9;
inline constexpr double kMaxQuaternionNorm = 1.1;
/// The body x axis must keep at least this much of its length in the ground plane (|cos pitch|),
/// i.e. the robot tilted by less than 60 degrees: beyond, the yaw is ill-conditioned (undefined
/// at 90) and the pose is not that of a ground robot.
inline constexpr double kMinHeadingProjection = 0.5;

/// nav_msgs/Odometry -> OdomSample. x, y from pose.pose.position (the header.frame_id frame),
/// theta the yaw of pose.pose.orientation wrapped to [-pi, pi), v = twist.twist.linear.x (the
/// child_frame_id frame, the body: forward speed). Covariances, z, roll/pitch, the other twist
/// components and the frame ids are ignored.
/// timestampUs = receivedUs, the caller's monotonic receipt time (hal::Clock base): the header
/// stamp is the publisher's ROS time (wall clock or sim time), not our clock, and is not used.
/// Returns false with out = {zero state, receivedUs, valid = false} if any used value is not
/// finite or beyond the bounds above, or the quaternion is non-finite, off-norm or tilted past
/// kMinHeadingProjection; else true with out.valid = true.
[[nodiscard]] bool odomSampleFromRos(const nav_msgs_msg_dds__Odometry_& m, std::uint64_t receivedUs,
                                     hal::OdomSample& out);

/// The yaw [rad] of quaternion (x, y, z, w), in [-pi, pi] (atan2's range), as
/// atan2(2(wz + xy), w^2 + x^2 - y^2 - z^2). For a unit quaternion the denominator is the usual
/// 1 - 2(y^2 + z^2); this form does not depend on the norm, so a slightly unnormalised
/// quaternion gives the yaw of its normalisation.
/// False (yaw untouched) under the same quaternion conditions as odomSampleFromRos.
[[nodiscard]] bool yawFromQuaternion(const geometry_msgs_msg_dds__Quaternion_& q, double& yawRad);

/// geometry_msgs/Twist (a cmd_vel) -> VelocityCommand: vMps = linear.x, omegaRadps = angular.z,
/// timestampUs = receivedUs (monotonic receipt time; a Twist has no stamp). Returns false with
/// out = {0, 0, receivedUs, valid = false} if either is not finite or |v| > 50 m/s or |omega| >
/// 50 rad/s; else true with out.valid = true.
/// ignoredNonZero: true when linear.y, linear.z, angular.x or angular.y is non-zero (or NaN), a
/// holonomic or 3-D command a unicycle cannot follow. Those components are dropped either way;
/// the command's validity does not depend on them. The caller decides whether to count or
/// refuse such commands.
[[nodiscard]] bool velocityCommandFromRos(const geometry_msgs_msg_dds__Twist_& m, std::uint64_t receivedUs,
                                          hal::VelocityCommand& out, bool& ignoredNonZero);

/// A unicycle command as a Twist: linear.x = vMps, angular.z = omegaRadps, all else zero.
void twistFromCommand(float vMps, float omegaRadps, geometry_msgs_msg_dds__Twist_& out);

/// What a sensor_msgs/LaserScan holds, for validating and reporting it.
struct ScanCheck {
    /// Well-formed: 0 < beams <= kMaxScanBeams (and a buffer behind them), angle_min, angle_max
    /// finite, angle_increment finite and non-zero (either sign), range_min finite >= 0 and
    /// range_min < range_max. When false, only `beams` is filled; the rest stays zero.
    bool ok = false;
    std::uint32_t beams = 0;         ///< ranges length
    std::uint32_t validReturns = 0;  ///< finite ranges within [range_min, range_max]
    /// The nearest valid return (only when validReturns > 0): range [m], bearing [rad] in the
    /// scan's frame (angle_min + i * angle_increment, wrapped to [-pi, pi)), and its index i.
    float nearestRangeM = 0.0f;
    float nearestBearingRad = 0.0f;
    std::uint32_t nearestIndex = 0;
};
/// More beams than this is not a planar scanner we can use (and bounds the scan loop).
inline constexpr std::uint32_t kMaxScanBeams = 4096;

/// Checks a scan. NaN and +-inf ranges, and ranges outside [range_min, range_max], are not
/// returns (REP 117: +inf = nothing within range_max, -inf = too close to measure); they count in
/// beams only. Intensities are not looked at.
[[nodiscard]] ScanCheck checkScan(const sensor_msgs_msg_dds__LaserScan_& m);

/// builtin_interfaces/Time from wall-clock nanoseconds since the Unix epoch (what ROS stamps
/// with): sec = ns / 1e9, nanosec = ns % 1e9. Past int32 seconds (2038-01-19) the stamp saturates
/// at {INT32_MAX, 999999999} and false is returned.
[[nodiscard]] bool stampFromWallNs(std::uint64_t wallNs, builtin_interfaces_msg_dds__Time_& out);

/// Fills a std_msgs/Header: the stamp as stampFromWallNs (its result returned), frame_id pointing
/// at frameId (nullptr -> ""). No copy is made: the string must outlive the write; the writer
/// only reads it (the C type's char* is not const).
[[nodiscard]] bool fillHeader(std::uint64_t wallNs, const char* frameId, std_msgs_msg_dds__Header_& out);

}  // namespace hal::dds
