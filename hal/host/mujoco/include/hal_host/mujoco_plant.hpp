// SPDX-License-Identifier: MIT
#pragma once
// A physics plant for the simulator: a differential-drive robot simulated by MuJoCo (wheels on a
// floor with friction, velocity-controlled wheel motors with a torque limit, a footprint that
// collides with obstacles and walls), usable in place of the ideal unicycle (SimulatedPlant).
// No MuJoCo type appears here; the model lives behind a pimpl (mujoco_plant.cpp).
//
// World convention: the simulator's obstacle radius and wall clearance are configuration-space
// quantities for a point robot (they include the robot's size). The plant subtracts the robot:
// an obstacle is a cylinder of radius radiusM - robotRadiusM, a wall a box of half-thickness
// halfThicknessM, chosen by the caller so that robotRadiusM + halfThicknessM is the point
// robot's contact distance.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hal/actuator_sink.hpp"
#include "hal/odometry_source.hpp"
#include "hal_host/clocks.hpp"
#include "hal_host/diff_drive.hpp"
#include "hal_host/simulated_plant.hpp"
#include "hal_host/unicycle_flow.hpp"

namespace hal::host {

struct MujocoRobotParams {
    DiffDriveGeometry geometry;
    double massKg = 30.0;        ///< total robot mass (chassis and wheels)
    double robotRadiusM = 0.15;  ///< footprint radius of the collision cylinder around the axle midpoint
    double actuatorGain = 20.0;  ///< velocity actuator kv [N m s/rad]: torque = kv (target - spin rate)
    double maxTorqueNm = 12.0;   ///< motor torque limit per wheel [N m]
    double friction = 0.9;       ///< wheel-ground sliding friction coefficient
    /// Reflected rotor inertia of each geared wheel motor [kg m^2] (the hinge's armature; a
    /// 1e-4 kg m^2 rotor behind a 20:1 gear). It also bounds the stiffness of the free wheel's
    /// speed servo, (wheel inertia + this) / actuatorGain = 2.2 ms, which the explicit
    /// integrator needs above timestepS / 1.8 when a wheel spins free or slides (create()
    /// rejects the built-in robot otherwise).
    double motorInertiaKgm2 = 0.04;
    double timestepS = 0.0025;  ///< physics step [s]; src/mujoco_options.hpp says why
    std::string mjcfPath;       ///< empty: the built-in robot; else the user's robot MJCF (below)
};

/// A round obstacle, radius in configuration space (point robot), as the simulator has it.
struct MujocoObstacle {
    double x = 0.0;
    double y = 0.0;
    double radiusM = 0.0;
};

/// A straight wall segment; the box is halfThicknessM either side of the segment.
struct MujocoWall {
    double x0 = 0.0;
    double y0 = 0.0;
    double x1 = 0.0;
    double y1 = 0.0;
    double halfThicknessM = 0.05;
};

/// Robot-obstacle and robot-wall contacts (wheel and caster contacts with the floor never count).
/// A contact event is the footprint touching an obstacle (or wall) that at the previous physics
/// step was more than 5 mm away from it: a robot pushing or scraping along an obstacle, whose
/// contact flickers at sub-millimetre separations (27 touches in 3 s pushing off-centre), is
/// one event; backing off by more than 5 mm and touching again is a second.
struct ContactStats {
    std::uint32_t obstacleContacts = 0;  ///< contact events with obstacles
    std::uint32_t wallContacts = 0;      ///< contact events with walls
    double maxDepthM = 0.0;              ///< deepest penetration seen (-dist of the MuJoCo contact)
    double contactTimeS = 0.0;           ///< time with any robot-obstacle or robot-wall contact
};

/// The generated MJCF world (floor, obstacles, walls, and the built-in robot or an <include> of
/// params.mjcfPath made absolute), as MujocoPlant loads it. Empty with `error` set if an input is
/// rejected (an obstacle not larger than robotRadiusM + 0.01, a degenerate wall, bad params).
///
/// A user robot file (params.mjcfPath) is a complete <mujoco> document whose elements are
/// inserted into the world. It must define: the chassis body "robot" (a child of worldbody with
/// a free joint, its frame origin at the axle midpoint, x forward), hinge joints "left_wheel" and
/// "right_wheel" (positive spin rolls forward), actuators "left_motor" and "right_motor" whose
/// ctrl is the wheel's target spin rate [rad/s], and the geom "footprint" with conaffinity bit 2
/// set (obstacles and walls have contype 2; the floor has contype 1, conaffinity 0). Its wheel
/// geometry must match params.geometry, which converts (v, omega) into wheel speeds. The
/// built-in robot's footprint (priority="1" friction="0.3 0.005 0.0001" solref="0.02 2") is a
/// good start: with MuJoCo's default contact an impact rebounds and counts several contacts.
/// The file's own <option> is loaded but the plant sets the timestep from params. Give each
/// wheel hinge enough armature that (wheel inertia + armature) / kv > timestepS / 1.8 (not
/// checked for a user file; a diverging step shows in MujocoPlant::physicsWarnings()).
[[nodiscard]] std::string mjcfWorld(const MujocoRobotParams& params, const std::vector<MujocoObstacle>& obstacles,
                                    const std::vector<MujocoWall>& walls, std::string& error);

class MujocoPlant final : public OdometrySource, public ActuatorSink {
public:
    /// Builds and loads the world; the robot starts at `start` (axle midpoint, heading theta,
    /// forward speed v with the wheels spinning at v / r) and its drive holds (start.v, 0) until
    /// the first write. Null with a one-line `error` if anything is rejected or fails to load.
    /// @param substeps sub-intervals per advance() call at which the observer sees the state
    [[nodiscard]] static std::unique_ptr<MujocoPlant> create(const MujocoRobotParams& params,
                                                             const DriveImperfections& drive, const PlantState& start,
                                                             const std::vector<MujocoObstacle>& obstacles,
                                                             const std::vector<MujocoWall>& walls,
                                                             const SimClock& clock, int substeps, std::string& error);
    ~MujocoPlant();
    MujocoPlant(const MujocoPlant&) = delete;
    MujocoPlant& operator=(const MujocoPlant&) = delete;

    /// The true state: axle midpoint, forward speed (chassis velocity on the heading), heading
    /// wrapped to [-pi, pi), as float; timestamp clock.nowUs(), always valid.
    [[nodiscard]] Status read(OdomSample& out) override;
    /// velocityMps and omegaRadps become the drive setpoint. A non-finite command is rejected,
    /// counted in faults(), and the setpoint becomes (0, 0): Invalid.
    [[nodiscard]] Status write(const ActuatorCommand& command) override;

    /// Runs the physics over durationS with the held setpoint; calls observer(tEndS, state,
    /// travelledM) at the end of each of the `substeps` equal sub-intervals, tEndS relative to the
    /// start of the call. The physics runs in whole steps of timestepS: the observer sees the state
    /// at the step nearest each sub-interval end (at most timestepS/2 away, exact when timestepS
    /// divides durationS/substeps), and the fraction of a step left over is carried to the next
    /// call, so the physics never drifts from the simulated time by more than timestepS/2.
    /// travelledM is the path length since the previous observer call.
    template <class Observer>
    void advance(double durationS, Observer&& observer) {
        const double h = durationS / substeps_;
        const double startS = elapsedS_;
        for (int i = 1; i <= substeps_; ++i) {
            const double travelled = stepUntil(startS + h * i);
            observer(h * i, static_cast<const PlantState&>(state_), travelled);
        }
        elapsedS_ = startS + durationS;
    }

    [[nodiscard]] const PlantState& state() const { return state_; }
    [[nodiscard]] double pathLengthM() const { return pathLengthM_; }
    [[nodiscard]] const ContactStats& contacts() const { return contacts_; }
    [[nodiscard]] const PlantFaults& faults() const { return faults_; }
    [[nodiscard]] int substeps() const { return substeps_; }
    [[nodiscard]] const DriveModel& drive() const { return drive_; }
    /// Largest |wheel rim speed - wheel centre speed along the heading| seen [m/s]: longitudinal slip.
    [[nodiscard]] double wheelSlipMaxMps() const { return wheelSlipMaxMps_; }
    /// Wheel joint spin rates [rad/s] now.
    [[nodiscard]] WheelSpeeds wheelSpeeds() const;
    /// The chassis yaw rate [rad/s] now.
    [[nodiscard]] double yawRateRadps() const;
    /// Physics steps run since create().
    [[nodiscard]] std::uint64_t physicsSteps() const { return steps_; }
    [[nodiscard]] double timestepS() const { return timestepS_; }
    /// MuJoCo warnings raised so far (e.g. a diverging step, which MuJoCo answers by resetting
    /// the simulation): nonzero means the run is not to be trusted.
    [[nodiscard]] int physicsWarnings() const;
    /// The MJCF the world was loaded from (mjcfWorld()).
    [[nodiscard]] const std::string& mjcf() const;

private:
    struct Impl;
    MujocoPlant(std::unique_ptr<Impl> impl, const SimClock& clock, int substeps, const DriveImperfections& drive,
                double timestepS);

    /// Physics steps until the step nearest absolute plant time tS; returns the path length run.
    double stepUntil(double tS);
    void physicsStep();

    std::unique_ptr<Impl> impl_;
    const SimClock& clock_;
    int substeps_;
    DriveModel drive_;
    double timestepS_;
    PlantState state_{};
    double elapsedS_ = 0.0;  ///< sum of the advance() durations
    std::uint64_t steps_ = 0;
    double pathLengthM_ = 0.0;
    ContactStats contacts_{};
    PlantFaults faults_{};
    double wheelSlipMaxMps_ = 0.0;
};

}  // namespace hal::host
