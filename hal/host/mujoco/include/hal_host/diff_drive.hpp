// SPDX-License-Identifier: MIT
#pragma once
// Differential-drive kinematics and the drive model: the robot's motor controllers between the
// control loop's velocity setpoint (v, omega) and the wheel-speed targets given to the physics.
// Pure and header-only (no MuJoCo), double precision.
#include <algorithm>
#include <cmath>

namespace hal::host {

struct DiffDriveGeometry {
    double wheelBaseM = 0.44;    ///< distance between the wheel contact points b [m]
    double wheelRadiusM = 0.08;  ///< wheel radius r [m]
};

struct WheelSpeeds {
    double leftRadps = 0.0;   ///< left wheel spin rate [rad/s], positive rolls forward
    double rightRadps = 0.0;  ///< right wheel spin rate [rad/s], positive rolls forward
};

/// Wheel spin rates that roll the axle midpoint at v [m/s] and turn it at omega [rad/s]:
/// left = (v - omega b/2) / r, right = (v + omega b/2) / r.
[[nodiscard]] inline WheelSpeeds wheelSpeedsFor(double vMps, double omegaRadps, const DiffDriveGeometry& g) {
    const double halfBase = 0.5 * g.wheelBaseM;
    return WheelSpeeds{(vMps - omegaRadps * halfBase) / g.wheelRadiusM,
                       (vMps + omegaRadps * halfBase) / g.wheelRadiusM};
}

/// The inverse: v = r (left + right) / 2, omega = r (right - left) / b.
inline void bodyVelocityFor(const WheelSpeeds& w, const DiffDriveGeometry& g, double& vMps, double& omegaRadps) {
    vMps = 0.5 * g.wheelRadiusM * (w.leftRadps + w.rightRadps);
    omegaRadps = g.wheelRadiusM * (w.rightRadps - w.leftRadps) / g.wheelBaseM;
}

/// What keeps a real drive from doing exactly what it is told. Zero everywhere: an ideal drive.
struct DriveImperfections {
    double lagS = 0.0;                 ///< first-order time constant on v and omega [s]; 0: none
    double accelLimitMps2 = 0.0;       ///< |dv/dt| limit [m/s^2]; 0: none
    double yawAccelLimitRadps2 = 0.0;  ///< |domega/dt| limit [rad/s^2]; 0: none
    double deadbandMps = 0.0;          ///< |v_set| below this is taken as 0 [m/s]
    double deadbandRadps = 0.0;        ///< |omega_set| below this is taken as 0 [rad/s]
};

/// The motor controllers: per physics step h, dead-band on the setpoint, then a first-order lag
/// y += (1 - exp(-h/lag)) (target - y) (exact for a target held over h), then the rate limits.
/// The rate limit is applied after the lag, on the lagged output's change, so a large step is
/// first smoothed and then bounded (a lag alone would ask for an unbounded initial rate).
class DriveModel {
public:
    explicit DriveModel(const DriveImperfections& imperfections = {}) : imp_(imperfections) {}

    void setSetpoint(double vMps, double omegaRadps) {
        vSet_ = vMps;
        omegaSet_ = omegaRadps;
    }

    void step(double h) {
        v_ = advanceChannel(v_, deadband(vSet_, imp_.deadbandMps), imp_.accelLimitMps2, h);
        omega_ = advanceChannel(omega_, deadband(omegaSet_, imp_.deadbandRadps), imp_.yawAccelLimitRadps2, h);
    }

    /// Output and setpoint both set to (v, omega): a drive already running at that speed.
    void reset(double vMps, double omegaRadps) {
        v_ = vMps;
        omega_ = omegaRadps;
        setSetpoint(vMps, omegaRadps);
    }

    [[nodiscard]] double v() const { return v_; }
    [[nodiscard]] double omega() const { return omega_; }
    [[nodiscard]] const DriveImperfections& imperfections() const { return imp_; }

private:
    static double deadband(double value, double band) { return std::fabs(value) < band ? 0.0 : value; }

    [[nodiscard]] double advanceChannel(double y, double target, double rateLimit, double h) const {
        const double lagged = imp_.lagS > 0.0 ? y + (1.0 - std::exp(-h / imp_.lagS)) * (target - y) : target;
        if (rateLimit <= 0.0) return lagged;
        const double maxChange = rateLimit * h;
        return y + std::clamp(lagged - y, -maxChange, maxChange);
    }

    DriveImperfections imp_;
    double vSet_ = 0.0;
    double omegaSet_ = 0.0;
    double v_ = 0.0;
    double omega_ = 0.0;
};

}  // namespace hal::host
