// SPDX-License-Identifier: MIT
#pragma once
// The simulated robot: an augmented unicycle in double precision that holds the last command
// (zero-order hold) and is integrated exactly (unicycle_flow.hpp). It is both the odometry source
// (perfect odometry, rounded to float) and the actuator sink of the control loop.
#include <cmath>
#include <cstdint>

#include "hal/actuator_sink.hpp"
#include "hal/odometry_source.hpp"
#include "hal_host/clocks.hpp"
#include "hal_host/unicycle_flow.hpp"

namespace hal::host {

/// How the plant moves between ticks.
enum class Integrator : std::uint8_t {
    Exact,              ///< closed-form flow under the held command (the default)
    SemiImplicitEuler,  ///< v += a dt, theta += omega dt, then p += v [cos, sin] dt with the new v,
                        ///< theta: one straight segment per tick. Only to compare with the paper,
                        ///< whose nominal figures (6.750 m / 14.40 s) this scheme reproduces.
};

struct PlantFaults {
    std::uint32_t rejectedCommands = 0;  ///< non-finite commands: the drive holds a = 0, omega = 0
};

class SimulatedPlant final : public OdometrySource, public ActuatorSink {
public:
    /// @param substeps sub-intervals per advance() call at which the observer sees the state
    SimulatedPlant(const PlantState& initial, const SimClock& clock, int substeps,
                   Integrator integrator = Integrator::Exact)
        : state_(initial), clock_(clock), substeps_(substeps < 1 ? 1 : substeps), integrator_(integrator) {}

    [[nodiscard]] Status read(OdomSample& out) override;
    [[nodiscard]] Status write(const ActuatorCommand& command) override;

    /// Integrates the held command over durationS. Calls observer(tEndS, state, travelledM) at the
    /// end of each of the `substeps` equal sub-intervals, tEndS relative to the start of the call.
    /// The composition of exact flows is exact, so the sub-interval states lie on the trajectory.
    template <class Observer>
    void advance(double durationS, Observer&& observer) {
        const double h = durationS / substeps_;
        if (integrator_ == Integrator::SemiImplicitEuler) {
            PlantState end = state_;
            end.v = state_.v + a_ * durationS;
            end.theta = state_.theta + omega_ * durationS;
            end.x = state_.x + end.v * std::cos(end.theta) * durationS;
            end.y = state_.y + end.v * std::sin(end.theta) * durationS;
            const PlantState begin = state_;
            const double segment = std::fabs(end.v) * durationS;
            for (int i = 1; i <= substeps_; ++i) {
                const double f = static_cast<double>(i) / substeps_;
                state_.x = begin.x + f * (end.x - begin.x);
                state_.y = begin.y + f * (end.y - begin.y);
                state_.v = begin.v + f * (end.v - begin.v);
                state_.theta = begin.theta + f * (end.theta - begin.theta);
                pathLengthM_ += segment / substeps_;
                observer(h * i, static_cast<const PlantState&>(state_), segment / substeps_);
            }
            state_ = end;
            return;
        }
        double c0 = std::cos(state_.theta);
        double s0 = std::sin(state_.theta);
        for (int i = 1; i <= substeps_; ++i) {
            double c1 = 0.0;
            double s1 = 0.0;
            const PlantState next = unicycleFlow(state_, c0, s0, a_, omega_, h, c1, s1);
            c0 = c1;
            s0 = s1;
            const double travelled = travelledDistance(state_.v, a_, h);
            pathLengthM_ += travelled;
            state_ = next;
            observer(h * i, static_cast<const PlantState&>(state_), travelled);
        }
    }

    [[nodiscard]] const PlantState& state() const { return state_; }
    [[nodiscard]] double pathLengthM() const { return pathLengthM_; }
    [[nodiscard]] double heldAccel() const { return a_; }
    [[nodiscard]] double heldOmega() const { return omega_; }
    [[nodiscard]] const PlantFaults& faults() const { return faults_; }
    [[nodiscard]] int substeps() const { return substeps_; }

private:
    PlantState state_;
    const SimClock& clock_;
    int substeps_;
    Integrator integrator_;
    double a_ = 0.0;
    double omega_ = 0.0;
    double pathLengthM_ = 0.0;
    PlantFaults faults_{};
};

}  // namespace hal::host
