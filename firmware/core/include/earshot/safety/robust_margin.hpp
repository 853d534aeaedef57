// SPDX-License-Identifier: MIT
#pragma once
// The robust margin: how much further from every obstacle and wall the filter must keep its
// state estimate so that the true robot keeps the physical clearance, given bounds on what the
// estimate and the drive can get wrong. Derivation: docs/math.md, "Robust margin".
#include <cstdint>

namespace earshot::safety {

/// How the drive turns the filter's command into motion.
enum class DriveResponse : std::uint8_t {
    Acceleration,  ///< the drive applies a (and omega) over the tick: the filter's own model
    /// The drive tracks a speed command (and omega) through a first-order lag; the loop sends it
    /// the integrated set-point with a lead that cancels the lag (app::StateEstimator).
    Velocity,
};

/// Bounds on the error of the state the filter is given and on the drive's deviation from the
/// model. All >= 0; all zero gives a zero margin.
struct UncertaintyBounds {
    float positionErrorM = 0.0f;  ///< |p_hat - p| of the (latency-compensated) estimate
    float headingErrorRad = 0.0f;
    float speedErrorMps = 0.0f;
    /// Odometry latency: the estimate predicts over the sample's age, but the sample's speed and
    /// heading errors act over it as over the tick.
    float latencyS = 0.0f;
    float lagS = 0.0f;           ///< first-order time constant of the drive's speed and yaw-rate response
    float deadbandMps = 0.0f;    ///< the drive ignores speed commands below this
    float deadbandRadps = 0.0f;  ///< ... and yaw-rate commands below this
    DriveResponse drive = DriveResponse::Acceleration;
};

/// What the margin is made of (each term >= 0; margin = their sum).
struct RobustMarginTerms {
    float estimate = 0.0f;  ///< position error, plus speed and heading (and dead-band) error over the horizon
    /// The lag's late braking: tau * speed span (Acceleration), or tau * (the drive's largest
    /// speed error against the led set-point) + a_max tau^2 / 2 (Velocity).
    float lagAlong = 0.0f;
    float lagAcross = 0.0f;  ///< heading lag over the horizon H: 2 omega_max v_max int_0^H min(s, tau) ds
    /// Velocity drives: within a tick the led drive runs ahead of the model's ramp, by up to
    /// a_max dt^2 / 2 (no lag) and less the longer the lag.
    float speedStep = 0.0f;
    float total = 0.0f;
};

/// Velocity drives: how far the loop lets its speed set-point stray from the estimated speed
/// (app::EstimatorConfig::setpointWindowMps): the speed error bound, since the drive is that
/// close to the estimate. The along-path lag term assumes this window.
[[nodiscard]] float setpointWindow(const UncertaintyBounds& bounds);

/// The margin for a robot whose speed stays within [-vReverseMps, vMaxMps] and whose inputs are
/// bounded by aMax, omegaMax, at control period dtS. Non-finite or negative bounds are treated
/// as zero (the composition root validates its configuration).
[[nodiscard]] RobustMarginTerms robustMargin(const UncertaintyBounds& bounds, float vMaxMps, float vReverseMps,
                                             float aMax, float omegaMax, float dtS);

}  // namespace earshot::safety
