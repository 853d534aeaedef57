// SPDX-License-Identifier: MIT
// The ROS <-> HAL conversions against double-precision references computed another way: yaw
// from the heading of the body x axis rotated by the quaternion (Hamilton products, not the
// closed form under test), and the rejections of what a safety filter must not be fed.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "alloc_counter.hpp"
#include "earshot/math/scalar.hpp"
#include "hal_dds/ros_convert.hpp"
#include "lcg.hpp"

namespace {

using hal::dds::checkScan;
using hal::dds::odomSampleFromRos;
using hal::dds::ScanCheck;
using hal::dds::velocityCommandFromRos;

constexpr double kPi = std::numbers::pi;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

struct Quat {
    double w, x, y, z;
};
Quat mul(const Quat& a, const Quat& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
Quat axisAngle(double ax, double ay, double az, double angle) {
    const double s = std::sin(angle / 2);
    return {std::cos(angle / 2), ax * s, ay * s, az * s};
}
// Yaw, pitch, roll applied as R = Rz(yaw) Ry(pitch) Rx(roll) (ROS's fixed-axis roll-pitch-yaw).
Quat fromYpr(double yaw, double pitch, double roll) {
    return mul(mul(axisAngle(0, 0, 1, yaw), axisAngle(0, 1, 0, pitch)), axisAngle(1, 0, 0, roll));
}
// The reference: where the quaternion takes the body x axis (q e_x q*, in double), and that
// vector's heading in the ground plane.
double referenceYaw(const Quat& q) {
    const double n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
    const Quat conj{q.w / n2, -q.x / n2, -q.y / n2, -q.z / n2};  // q^-1, so a non-unit q works
    const Quat v = mul(mul(q, Quat{0, 1, 0, 0}), conj);
    return std::atan2(v.y, v.x);
}
double angleDiff(double a, double b) { return std::remainder(a - b, 2 * kPi); }

nav_msgs_msg_dds__Odometry_ odom(double x, double y, double v, const Quat& q) {
    nav_msgs_msg_dds__Odometry_ m{};
    m.pose.pose.position = {x, y, 0.0};
    m.pose.pose.orientation = {q.x, q.y, q.z, q.w};
    m.twist.twist.linear = {v, 0.0, 0.0};
    m.header.stamp = {123, 456};  // ROS time: must not become the sample's timestamp
    return m;
}

geometry_msgs_msg_dds__Twist_ twist(double vx, double wz) {
    geometry_msgs_msg_dds__Twist_ t{};
    t.linear.x = vx;
    t.angular.z = wz;
    return t;
}

void checkRejected(const nav_msgs_msg_dds__Odometry_& m) {
    hal::OdomSample out;
    out.state = {9.0f, 9.0f, 9.0f, 9.0f};
    out.valid = true;
    CHECK_FALSE(odomSampleFromRos(m, 777, out));
    CHECK_FALSE(out.valid);
    CHECK(out.timestampUs == 777u);
    CHECK(out.state.x == 0.0f);  // nothing of the rejected message leaks through
    CHECK(out.state.y == 0.0f);
    CHECK(out.state.v == 0.0f);
    CHECK(out.state.theta == 0.0f);
}

struct Scan {
    std::vector<float> ranges;
    sensor_msgs_msg_dds__LaserScan_ msg{};
    Scan(std::vector<float> r, float angleMin, float increment, float rangeMin, float rangeMax) : ranges(std::move(r)) {
        msg.angle_min = angleMin;
        msg.angle_increment = increment;
        msg.angle_max = angleMin + increment * static_cast<float>(ranges.empty() ? 0 : ranges.size() - 1);
        msg.range_min = rangeMin;
        msg.range_max = rangeMax;
        msg.ranges = {static_cast<std::uint32_t>(ranges.size()), static_cast<std::uint32_t>(ranges.size()),
                      ranges.empty() ? nullptr : ranges.data(), false};
    }
};

}  // namespace

TEST_CASE("odometry yaw matches the heading of the rotated x axis: flat, tilted, unnormalised") {
    support::Lcg rng{20240611};
    double worstFlat = 0.0;
    double worstTilted = 0.0;
    for (int i = 0; i < 5000; ++i) {
        const double yaw = (2 * rng.uniform() - 1) * kPi;
        const bool tilted = i % 2 == 1;
        const double pitch = tilted ? (2 * rng.uniform() - 1) * 0.3 : 0.0;
        const double roll = tilted ? (2 * rng.uniform() - 1) * 0.3 : 0.0;
        Quat q = fromYpr(yaw, pitch, roll);
        if (i % 3 == 0) {  // q and -q are the same rotation
            q = {-q.w, -q.x, -q.y, -q.z};
        }
        if (i % 5 == 0) {  // norm within [0.9, 1.1]: the yaw of the normalised quaternion
            const double s = 0.905 + 0.19 * rng.uniform();
            q = {q.w * s, q.x * s, q.y * s, q.z * s};
        }
        const double ref = referenceYaw(q);
        CAPTURE(yaw);
        CAPTURE(pitch);
        CAPTURE(roll);
        REQUIRE(std::fabs(angleDiff(ref, yaw)) < 1e-12);  // the reference agrees with the input

        hal::OdomSample out;
        REQUIRE(odomSampleFromRos(odom(1.0, 2.0, 0.5, q), 1000, out));
        CHECK(out.valid);
        CHECK(out.state.theta >= -earshot::math::kPi);
        CHECK(out.state.theta < earshot::math::kPi);
        const double err = std::fabs(angleDiff(static_cast<double>(out.state.theta), ref));
        (tilted ? worstTilted : worstFlat) = std::max(tilted ? worstTilted : worstFlat, err);

        double yawD = 0.0;
        REQUIRE(hal::dds::yawFromQuaternion({q.x, q.y, q.z, q.w}, yawD));
        CHECK(std::fabs(angleDiff(yawD, ref)) < 1e-12);
    }
    // The float theta is the double yaw rounded once: within half a float ulp at pi, 1.2e-7.
    CHECK(worstFlat < 1.3e-7);
    CHECK(worstTilted < 1.3e-7);
}

TEST_CASE("odometry: position, body speed and the receipt time, not the header stamp") {
    hal::OdomSample out;
    REQUIRE(odomSampleFromRos(odom(-12.5, 1.0e6, -49.0, fromYpr(0.7, 0, 0)), 5'000'000, out));
    CHECK(out.valid);
    CHECK(out.state.x == -12.5f);
    CHECK(out.state.y == 1.0e6f);  // the bound itself is allowed
    CHECK(out.state.v == -49.0f);
    CHECK(out.timestampUs == 5'000'000u);
    CHECK(std::fabs(out.state.theta - 0.7f) < 1e-6f);

    // Yaw exactly pi (q = z axis, 180 degrees): the loop's range is [-pi, pi).
    REQUIRE(odomSampleFromRos(odom(0, 0, 0, Quat{0, 0, 0, 1}), 1, out));
    CHECK(out.state.theta == -earshot::math::kPi);
}

TEST_CASE("odometry: non-finite, out-of-bounds and corrupt-quaternion messages are rejected") {
    const Quat good = fromYpr(0.3, 0.0, 0.0);
    checkRejected(odom(kNaN, 0, 0, good));
    checkRejected(odom(0, kInf, 0, good));
    checkRejected(odom(1.0e6 + 1.0, 0, 0, good));
    checkRejected(odom(0, -1.0e6 - 1.0, 0, good));
    checkRejected(odom(0, 0, kNaN, good));
    checkRejected(odom(0, 0, 50.001, good));
    checkRejected(odom(0, 0, -kInf, good));
    // The quaternion: any non-finite component, a norm outside [0.9, 1.1], all zeros (what an
    // uninitialised C struct or a publisher that never set it sends).
    for (int c = 0; c < 4; ++c) {
        for (const double bad : {kNaN, kInf, -kInf}) {
            Quat q = good;
            (c == 0 ? q.w : c == 1 ? q.x : c == 2 ? q.y : q.z) = bad;
            CAPTURE(c);
            checkRejected(odom(0, 0, 0, q));
        }
    }
    for (const double s : {0.0, 0.5, 0.899, 1.101, 2.0, 1.0e10}) {
        CAPTURE(s);
        checkRejected(odom(0, 0, 0, Quat{good.w * s, good.x * s, good.y * s, good.z * s}));
    }
    for (const double s : {0.901, 1.099}) {  // just inside the band: accepted
        hal::OdomSample out;
        CHECK(odomSampleFromRos(odom(0, 0, 0, Quat{good.w * s, good.x * s, good.y * s, good.z * s}), 1, out));
    }
    // Tilted past 60 degrees: the heading is ill-conditioned and the pose not a ground robot's.
    checkRejected(odom(0, 0, 0, fromYpr(0.3, 1.2, 0.0)));
    checkRejected(odom(0, 0, 0, fromYpr(0.3, -kPi / 2, 0.0)));  // yaw undefined
    hal::OdomSample out;
    CHECK(odomSampleFromRos(odom(0, 0, 0, fromYpr(0.3, 1.0, 0.0)), 1, out));  // 57 degrees: accepted
    CHECK(std::fabs(out.state.theta - 0.3f) < 1e-6f);
    CHECK(odomSampleFromRos(odom(0, 0, 0, fromYpr(0.3, 0.0, 1.5)), 1, out));  // roll keeps x level
    CHECK(std::fabs(out.state.theta - 0.3f) < 1e-6f);
}

TEST_CASE("cmd_vel: v and omega taken, bounds and non-finite values rejected, dropped axes reported") {
    hal::VelocityCommand out;
    bool ignored = true;
    REQUIRE(velocityCommandFromRos(twist(0.8, -0.4), 42, out, ignored));
    CHECK(out.valid);
    CHECK(out.vMps == 0.8f);
    CHECK(out.omegaRadps == -0.4f);
    CHECK(out.timestampUs == 42u);
    CHECK_FALSE(ignored);

    REQUIRE(velocityCommandFromRos(twist(-50.0, 50.0), 43, out, ignored));  // the bounds are allowed
    CHECK(out.vMps == -50.0f);

    for (const auto& [vx, wz] :
         {std::pair{kNaN, 0.0}, {0.0, kNaN}, {kInf, 0.0}, {0.0, -kInf}, {50.01, 0.0}, {0.0, -50.01}, {1.0e300, 0.0}}) {
        CAPTURE(vx);
        CAPTURE(wz);
        out.valid = true;
        out.vMps = 9.0f;
        CHECK_FALSE(velocityCommandFromRos(twist(vx, wz), 44, out, ignored));
        CHECK_FALSE(out.valid);
        CHECK(out.vMps == 0.0f);
        CHECK(out.omegaRadps == 0.0f);
        CHECK(out.timestampUs == 44u);
    }

    // A holonomic or 3-D command: the unicycle part is still taken, the rest reported.
    for (int axis = 0; axis < 4; ++axis) {
        for (const double value : {0.3, -1.0e-9, kNaN}) {
            geometry_msgs_msg_dds__Twist_ t = twist(0.5, 0.1);
            (axis == 0 ? t.linear.y : axis == 1 ? t.linear.z : axis == 2 ? t.angular.x : t.angular.y) = value;
            CAPTURE(axis);
            CAPTURE(value);
            ignored = false;
            CHECK(velocityCommandFromRos(t, 45, out, ignored));
            CHECK(ignored);
            CHECK(out.valid);
            CHECK(out.vMps == 0.5f);
            CHECK(out.omegaRadps == 0.1f);
        }
    }
    geometry_msgs_msg_dds__Twist_ t = twist(kNaN, 0.0);  // invalid and holonomic: both said
    t.linear.y = 1.0;
    CHECK_FALSE(velocityCommandFromRos(t, 46, out, ignored));
    CHECK(ignored);
}

TEST_CASE("twistFromCommand fills only linear.x and angular.z, and reads back the same") {
    geometry_msgs_msg_dds__Twist_ t;
    t.linear = {7, 7, 7};
    t.angular = {7, 7, 7};
    hal::dds::twistFromCommand(0.25f, -1.5f, t);
    CHECK(t.linear.x == 0.25);
    CHECK(t.linear.y == 0.0);
    CHECK(t.linear.z == 0.0);
    CHECK(t.angular.x == 0.0);
    CHECK(t.angular.y == 0.0);
    CHECK(t.angular.z == -1.5);
    hal::VelocityCommand out;
    bool ignored = true;
    REQUIRE(velocityCommandFromRos(t, 1, out, ignored));
    CHECK_FALSE(ignored);
    CHECK(out.vMps == 0.25f);
    CHECK(out.omegaRadps == -1.5f);
}

TEST_CASE("checkScan: counts, the nearest return and its bearing") {
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    // Beams at -1.0, -0.5, 0, 0.5, 1.0, 1.5 rad.
    Scan s({2.0f, inf, 0.9f, nan, 0.01f, 30.0f}, -1.0f, 0.5f, 0.05f, 20.0f);
    ScanCheck c = checkScan(s.msg);
    CHECK(c.ok);
    CHECK(c.beams == 6u);
    CHECK(c.validReturns == 2u);  // inf = no return, NaN, below range_min and above range_max out
    CHECK(c.nearestRangeM == 0.9f);
    CHECK(c.nearestIndex == 2u);
    CHECK(c.nearestBearingRad == doctest::Approx(0.0).epsilon(1e-6));

    // Nothing in range: ok, but no nearest return.
    Scan none({inf, inf, nan, -inf}, 0.0f, 0.1f, 0.1f, 10.0f);
    c = checkScan(none.msg);
    CHECK(c.ok);
    CHECK(c.beams == 4u);
    CHECK(c.validReturns == 0u);
    CHECK(c.nearestRangeM == 0.0f);

    // A bearing past pi, wrapped; then a clockwise scan (negative increment).
    Scan past({5.0f, 4.0f, 3.0f}, 3.0f, 0.5f, 0.0f, 10.0f);  // beams at 3.0, 3.5, 4.0 rad
    c = checkScan(past.msg);
    CHECK(c.ok);
    CHECK(c.nearestIndex == 2u);
    CHECK(c.nearestBearingRad == doctest::Approx(4.0 - 2 * kPi).epsilon(1e-6));
    Scan neg({1.0f, 2.0f, 0.5f}, 0.5f, -0.5f, 0.0f, 10.0f);  // 0.5, 0, -0.5 rad
    c = checkScan(neg.msg);
    CHECK(c.ok);
    CHECK(c.nearestIndex == 2u);
    CHECK(c.nearestBearingRad == doctest::Approx(-0.5).epsilon(1e-6));

    // Edges of [range_min, range_max] are returns; the first of equal ranges is the nearest.
    Scan edges({0.1f, 10.0f, 0.1f}, 0.0f, 0.1f, 0.1f, 10.0f);
    c = checkScan(edges.msg);
    CHECK(c.validReturns == 3u);
    CHECK(c.nearestIndex == 0u);

    // A scanner that reports range_max = +inf: +inf ranges are still no return.
    Scan open({inf, 3.0f}, 0.0f, 0.1f, 0.0f, inf);
    c = checkScan(open.msg);
    CHECK(c.ok);
    CHECK(c.validReturns == 1u);
    CHECK(c.nearestRangeM == 3.0f);
}

TEST_CASE("checkScan: malformed scans are not ok, and report nothing but their beam count") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    auto expectBad = [](const Scan& s) {
        const ScanCheck c = checkScan(s.msg);
        CHECK_FALSE(c.ok);
        CHECK(c.beams == s.msg.ranges._length);
        CHECK(c.validReturns == 0u);
        CHECK(c.nearestRangeM == 0.0f);
        CHECK(c.nearestBearingRad == 0.0f);
    };
    expectBad(Scan({}, 0.0f, 0.1f, 0.1f, 10.0f));       // empty
    expectBad(Scan({1.0f}, 0.0f, 0.0f, 0.1f, 10.0f));   // increment 0
    expectBad(Scan({1.0f}, 0.0f, nan, 0.1f, 10.0f));    // increment NaN
    expectBad(Scan({1.0f}, 0.0f, inf, 0.1f, 10.0f));    // increment inf
    expectBad(Scan({1.0f}, nan, 0.1f, 0.1f, 10.0f));    // angle_min NaN
    expectBad(Scan({1.0f}, -inf, 0.1f, 0.1f, 10.0f));   // angle_min inf
    expectBad(Scan({1.0f}, 0.0f, 0.1f, 10.0f, 10.0f));  // range_min == range_max
    expectBad(Scan({1.0f}, 0.0f, 0.1f, 12.0f, 10.0f));  // range_min > range_max
    expectBad(Scan({1.0f}, 0.0f, 0.1f, nan, 10.0f));    // range_min NaN
    expectBad(Scan({1.0f}, 0.0f, 0.1f, 0.1f, nan));     // range_max NaN
    expectBad(Scan({1.0f}, 0.0f, 0.1f, -1.0f, 10.0f));  // negative range_min
    Scan maxNaN({1.0f}, 0.0f, 0.1f, 0.1f, 10.0f);
    maxNaN.msg.angle_max = nan;
    expectBad(maxNaN);
    Scan noBuffer({1.0f, 2.0f}, 0.0f, 0.1f, 0.1f, 10.0f);  // a length without data
    noBuffer.msg.ranges._buffer = nullptr;
    expectBad(noBuffer);
    Scan tooMany(std::vector<float>(hal::dds::kMaxScanBeams + 1, 1.0f), -3.0f, 0.001f, 0.1f, 10.0f);
    expectBad(tooMany);
    Scan justEnough(std::vector<float>(hal::dds::kMaxScanBeams, 1.0f), -3.0f, 0.001f, 0.1f, 10.0f);
    CHECK(checkScan(justEnough.msg).ok);
    CHECK(checkScan(justEnough.msg).validReturns == hal::dds::kMaxScanBeams);
}

TEST_CASE("header stamps from wall-clock nanoseconds, saturating past int32 seconds") {
    builtin_interfaces_msg_dds__Time_ t{};
    CHECK(hal::dds::stampFromWallNs(0, t));
    CHECK(t.sec == 0);
    CHECK(t.nanosec == 0u);
    CHECK(hal::dds::stampFromWallNs(1'700'000'000'123'456'789ULL, t));
    CHECK(t.sec == 1'700'000'000);
    CHECK(t.nanosec == 123'456'789u);
    const std::uint64_t last = 2'147'483'647ULL * 1'000'000'000ULL + 999'999'999ULL;
    CHECK(hal::dds::stampFromWallNs(last, t));
    CHECK(t.sec == 2'147'483'647);
    CHECK(t.nanosec == 999'999'999u);
    CHECK_FALSE(hal::dds::stampFromWallNs(last + 1, t));
    CHECK(t.sec == 2'147'483'647);
    CHECK(t.nanosec == 999'999'999u);
    CHECK_FALSE(hal::dds::stampFromWallNs(std::numeric_limits<std::uint64_t>::max(), t));

    std_msgs_msg_dds__Header_ h{};
    static const char kFrame[] = "base_link";
    CHECK(hal::dds::fillHeader(2'500'000'001ULL, kFrame, h));
    CHECK(h.frame_id == kFrame);  // pointed at, not copied
    CHECK(h.stamp.sec == 2);
    CHECK(h.stamp.nanosec == 500'000'001u);
    CHECK(hal::dds::fillHeader(0, nullptr, h));
    REQUIRE(h.frame_id != nullptr);
    CHECK(h.frame_id[0] == '\0');
}

TEST_CASE("the conversions allocate nothing") {
    const nav_msgs_msg_dds__Odometry_ m = odom(1.0, 2.0, 0.3, fromYpr(0.5, 0.1, 0.1));
    const geometry_msgs_msg_dds__Twist_ t = twist(0.3, 0.2);
    Scan s({1.0f, 2.0f, 0.5f}, 0.0f, 0.1f, 0.1f, 10.0f);
    hal::OdomSample o;
    hal::VelocityCommand v;
    geometry_msgs_msg_dds__Twist_ out;
    std_msgs_msg_dds__Header_ h{};
    bool ignored = false;
    alloc_count::Scope scope;
    CHECK(odomSampleFromRos(m, 1, o));
    CHECK(velocityCommandFromRos(t, 1, v, ignored));
    hal::dds::twistFromCommand(0.1f, 0.2f, out);
    CHECK(checkScan(s.msg).ok);
    CHECK(hal::dds::fillHeader(5, "odom", h));
    CHECK(scope.counts().total() == 0u);
}
