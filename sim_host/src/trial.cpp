// SPDX-License-Identifier: MIT
#include "sim/trial.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>

#include "earshot/app/control_loop.hpp"
#include "hal/telemetry.hpp"
#include "hal_host/clocks.hpp"
#include "hal_host/imperfect_odometry.hpp"
#include "hal_host/pursuit_planner.hpp"
#include "hal_host/simulated_plant.hpp"
#ifdef EARSHOT_HAVE_MUJOCO
#include "hal_host/mujoco_plant.hpp"
#endif
#include "sim/controllers.hpp"
#include "sim/loop_config.hpp"
#include "sim/rng.hpp"

namespace sim {
namespace {

double segmentDistance(double px, double py, const Wall& w) {
    const double dx = w.to.x - w.from.x;
    const double dy = w.to.y - w.from.y;
    const double len2 = dx * dx + dy * dy;
    double t = len2 > 0.0 ? ((px - w.from.x) * dx + (py - w.from.y) * dy) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    const double ex = w.from.x + t * dx - px;
    const double ey = w.from.y + t * dy - py;
    return std::sqrt(ex * ex + ey * ey);
}

double cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

/// Proper or touching intersection of the path segment p0-p1 with a wall.
bool crosses(double x0, double y0, double x1, double y1, const Wall& w) {
    const double d1 = cross(w.to.x - w.from.x, w.to.y - w.from.y, x0 - w.from.x, y0 - w.from.y);
    const double d2 = cross(w.to.x - w.from.x, w.to.y - w.from.y, x1 - w.from.x, y1 - w.from.y);
    const double d3 = cross(x1 - x0, y1 - y0, w.from.x - x0, w.from.y - y0);
    const double d4 = cross(x1 - x0, y1 - y0, w.to.x - x0, w.to.y - y0);
    if (d1 == 0.0 && d2 == 0.0) {
        // Collinear: overlapping bounding boxes mean contact.
        return std::max(x0, x1) >= std::min(w.from.x, w.to.x) && std::min(x0, x1) <= std::max(w.from.x, w.to.x) &&
               std::max(y0, y1) >= std::min(w.from.y, w.to.y) && std::min(y0, y1) <= std::max(w.from.y, w.to.y);
    }
    return d1 * d2 <= 0.0 && d3 * d4 <= 0.0;
}

/// Time within a sub-interval of length h where a linearly interpolated signed distance is < 0.
double negativeTime(double d0, double d1, double h) {
    if (d0 < 0.0 && d1 < 0.0) {
        return h;
    }
    if (d0 >= 0.0 && d1 >= 0.0) {
        return 0.0;
    }
    const double neg = d0 < 0.0 ? -d0 : -d1;
    return h * neg / (std::fabs(d0) + std::fabs(d1));
}

using PlantObserver = std::function<void(double, const hal::host::PlantState&, double)>;

/// The plant of one trial behind the loop's ports: the exact unicycle or the MuJoCo robot.
class TrialPlant {
public:
    virtual ~TrialPlant() = default;
    virtual hal::OdometrySource& odometry() = 0;
    virtual hal::ActuatorSink& actuator() = 0;
    virtual void advance(double durationS, const PlantObserver& observer) = 0;
    [[nodiscard]] virtual const hal::host::PlantState& state() const = 0;
    [[nodiscard]] virtual double pathLengthM() const = 0;
    virtual void reportContacts(TrialMetrics& /*m*/) const {}
};

class UnicyclePlant final : public TrialPlant {
public:
    UnicyclePlant(const Scenario& sc, const hal::host::PlantState& start, const hal::host::SimClock& clock)
        : plant_(start, clock, sc.metrics.substeps,
                 sc.integrator == PlantIntegrator::Exact ? hal::host::Integrator::Exact
                                                         : hal::host::Integrator::SemiImplicitEuler) {}
    hal::OdometrySource& odometry() override { return plant_; }
    hal::ActuatorSink& actuator() override { return plant_; }
    void advance(double durationS, const PlantObserver& observer) override { plant_.advance(durationS, observer); }
    [[nodiscard]] const hal::host::PlantState& state() const override { return plant_.state(); }
    [[nodiscard]] double pathLengthM() const override { return plant_.pathLengthM(); }

private:
    hal::host::SimulatedPlant plant_;
};

#ifdef EARSHOT_HAVE_MUJOCO
class PhysicsPlant final : public TrialPlant {
public:
    explicit PhysicsPlant(std::unique_ptr<hal::host::MujocoPlant> plant) : plant_(std::move(plant)) {}
    hal::OdometrySource& odometry() override { return *plant_; }
    hal::ActuatorSink& actuator() override { return *plant_; }
    void advance(double durationS, const PlantObserver& observer) override { plant_->advance(durationS, observer); }
    [[nodiscard]] const hal::host::PlantState& state() const override { return plant_->state(); }
    [[nodiscard]] double pathLengthM() const override { return plant_->pathLengthM(); }
    void reportContacts(TrialMetrics& m) const override {
        const hal::host::ContactStats& c = plant_->contacts();
        m.contacts = c.obstacleContacts + c.wallContacts;
        m.contactDepthMaxM = c.maxDepthM;
        m.contactTimeS = c.contactTimeS;
    }

private:
    std::unique_ptr<hal::host::MujocoPlant> plant_;
};
#endif

std::unique_ptr<TrialPlant> makePlant(const Scenario& sc, const std::vector<ObstacleSpec>& obstacles,
                                      const TrialImperfections& imperfections, const hal::host::PlantState& start,
                                      const hal::host::SimClock& clock) {
    if (sc.plant == PlantModel::Unicycle) {
        return std::make_unique<UnicyclePlant>(sc, start, clock);
    }
#ifdef EARSHOT_HAVE_MUJOCO
    hal::host::MujocoRobotParams robot;
    robot.geometry.wheelBaseM = sc.mujoco.wheelBaseM;
    robot.geometry.wheelRadiusM = sc.mujoco.wheelRadiusM;
    robot.massKg = sc.mujoco.massKg;
    robot.robotRadiusM = sc.mujoco.robotRadiusM;
    robot.actuatorGain = sc.mujoco.actuatorGain;
    robot.maxTorqueNm = sc.mujoco.maxTorqueNm;
    robot.friction = sc.mujoco.friction;
    robot.timestepS = sc.mujoco.timestepS;
    robot.motorInertiaKgm2 = sc.mujoco.motorInertiaKgm2;
    robot.mjcfPath = sc.mujoco.mjcf;
    hal::host::DriveImperfections drive;
    drive.lagS = imperfections.lagS;
    drive.accelLimitMps2 = imperfections.accelLimitMps2;
    drive.yawAccelLimitRadps2 = imperfections.yawAccelLimitRadps2;
    drive.deadbandMps = imperfections.deadbandMps;
    drive.deadbandRadps = imperfections.deadbandRadps;
    std::vector<hal::host::MujocoObstacle> cylinders;
    for (const ObstacleSpec& o : obstacles) {
        cylinders.push_back({o.center.x, o.center.y, o.radiusM});
    }
    // A wall's clearance is the robot's radius plus the wall's half thickness.
    const double halfThickness = std::max(0.01, sc.controller.wallClearanceM - sc.mujoco.robotRadiusM);
    std::vector<hal::host::MujocoWall> boxes;
    for (const Wall& w : sc.walls) {
        boxes.push_back({w.from.x, w.from.y, w.to.x, w.to.y, halfThickness});
    }
    std::string error;
    auto plant =
        hal::host::MujocoPlant::create(robot, drive, start, cylinders, boxes, clock, sc.metrics.substeps, error);
    if (!plant) {
        throw std::runtime_error(sc.path + ": [plant] model = \"mujoco\": " + error);
    }
    return std::make_unique<PhysicsPlant>(std::move(plant));
#else
    (void)obstacles;
    (void)imperfections;
    (void)start;
    (void)clock;
    throw std::runtime_error(sc.path +
                             ": [plant] model = \"mujoco\" needs MuJoCo (libmujoco-dev): this build has none");
#endif
}

hal::host::OdometryImperfections odometryImperfections(const TrialImperfections& t) {
    hal::host::OdometryImperfections o;
    o.positionSigmaM = t.positionSigmaM;
    o.headingSigmaRad = t.headingSigmaRad;
    o.speedSigmaMps = t.speedSigmaMps;
    o.latencyS = t.latencyS;
    o.dropoutProbability = t.dropoutProbability;
    o.dropoutMeanS = t.dropoutMeanS;
    o.seed = t.seed;
    return o;
}

}  // namespace

std::uint32_t periodUs(const Scenario& scenario) { return controlPeriod(scenario).us(); }

int tickBudget(const Scenario& scenario) {
    return static_cast<int>(std::floor(scenario.timeLimitS / scenario.controller.dtS + 1e-9));
}

std::vector<ObstacleSpec> perturbObstacles(const Scenario& scenario, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<ObstacleSpec> out = scenario.obstacles;
    const double f = scenario.perturbationFactor;
    for (auto& o : out) {
        o.center.x += rng.uniform(-f * o.radiusM, f * o.radiusM);
        o.center.y += rng.uniform(-f * o.radiusM, f * o.radiusM);
    }
    return out;
}

TrialMetrics runTrial(const Scenario& sc, const std::vector<ObstacleSpec>& obstacles, earshot::safety::BarrierMode mode,
                      const std::vector<float>& z, hal::Telemetry* telemetry) {
    const ControllerSpec paper{"", "", mode, true, false};
    return runTrial(sc, obstacles, paper, z, {}, telemetry);
}

TrialMetrics runTrial(const Scenario& sc, const std::vector<ObstacleSpec>& obstacles, const ControllerSpec& controller,
                      const std::vector<float>& z, const std::vector<std::uint8_t>& audioFaulted,
                      hal::Telemetry* telemetry, std::uint64_t seed) {
    namespace app = earshot::app;

    const TrialImperfections imperfections = drawImperfections(sc.imperfections, seed);
    // With odometry latency the clock starts at it, so the first tick has a sample that old.
    hal::host::SimClock clock(static_cast<std::uint64_t>(std::ceil(imperfections.latencyS * 1e6)));
    hal::host::WallClock wall;
    const app::LoopConfig config = loopConfig(sc, obstacles, controller, &imperfections);
    hal::host::PlantState start;
    start.x = sc.startX;
    start.y = sc.startY;
    start.v = sc.startVMps;
    start.theta = sc.startThetaRad;
    const std::unique_ptr<TrialPlant> plantPtr = makePlant(sc, obstacles, imperfections, start, clock);
    TrialPlant& plant = *plantPtr;
    // The loop reads odometry through the imperfections (or straight from the plant).
    hal::host::ImperfectOdometry sensed(odometryImperfections(imperfections), clock);
    const bool imperfect = !sensed.perfect();
    if (imperfect) {
        sensed.record(0, start);  // the start state, one latency before the first tick
    }
    hal::OdometrySource& odometry = imperfect ? static_cast<hal::OdometrySource&>(sensed) : plant.odometry();
    // [nominal] source = "external": a planner blind to obstacles gives the nominal command.
    std::unique_ptr<hal::host::PursuitPlanner> planner;
    if (sc.nominal.external) {
        hal::host::PursuitPlannerParams pp;
        for (const Point& w : sc.waypoints) pp.waypoints.emplace_back(w.x, w.y);
        pp.reachToleranceM = sc.reachToleranceM;
        pp.speedMps = sc.nominal.speedMps >= 0.0 ? sc.nominal.speedMps : sc.controller.vDesMps;
        pp.headingGain = sc.controller.k2;
        pp.omegaMaxRadps = sc.controller.omegaMax;
        pp.periodUs = static_cast<std::uint32_t>(std::llround(1e6 / sc.nominal.rateHz));
        pp.outagesS = sc.nominal.outagesS;
        planner = std::make_unique<hal::host::PursuitPlanner>(std::move(pp), plant.state(), clock);
    }
    app::ControlLoop loop(config, clock, wall, odometry, plant.actuator(), telemetry, planner.get());

    TrialMetrics m;
    const double inf = std::numeric_limits<double>::infinity();
    m.minSignedDistanceM = inf;
    m.minSignedDistanceInflatedM = inf;

    double zNow = 0.0;
    // Signed distances at a point: min over obstacles, physical and inflated.
    auto distances = [&](double x, double y, double& phys, double& infl) {
        phys = inf;
        infl = inf;
        for (const auto& o : obstacles) {
            const double dx = x - o.center.x;
            const double dy = y - o.center.y;
            const double d = std::sqrt(dx * dx + dy * dy);
            phys = std::min(phys, d - o.radiusM);
            infl = std::min(infl, d - (o.radiusM + o.dBaseM * zNow));
        }
    };
    const double contactM = sc.metrics.wallContactDistanceM;
    const double tol = sc.metrics.violationToleranceM;
    std::vector<bool> inContact(sc.walls.size(), false);
    auto wallCheck = [&](double x0, double y0, double x1, double y1) {
        for (std::size_t w = 0; w < sc.walls.size(); ++w) {
            const bool touching =
                segmentDistance(x1, y1, sc.walls[w]) <= contactM || crosses(x0, y0, x1, y1, sc.walls[w]);
            if (touching && !inContact[w]) {
                ++m.wallContacts;
            }
            inContact[w] = touching;
        }
    };

    double prevPhys = 0.0;
    double prevInfl = 0.0;
    double prevX = start.x;
    double prevY = start.y;
    if (!obstacles.empty()) {
        zNow = z.empty() ? 0.0 : static_cast<double>(z[0]);
        distances(start.x, start.y, prevPhys, prevInfl);
        m.minSignedDistanceM = prevPhys;
        m.minSignedDistanceInflatedM = prevInfl;
    }

    const int ticks = tickBudget(sc);
    const double dtS = sc.controller.dtS;
    const std::uint32_t period = config.period.us();
    double stillS = 0.0;
    bool done = false;
    int k = 0;
    for (; k <= ticks; ++k) {
        const std::size_t tick = static_cast<std::size_t>(k);
        const float risk = tick < z.size() ? z[tick] : 0.0f;
        const bool faulted = tick < audioFaulted.size() && audioFaulted[tick] != 0;
        const app::TickOutcome outcome = loop.tick(app::RiskSample{risk, faulted});
        const auto& out = loop.lastOutputs();
        if (out.status == earshot::safety::FilterStatus::Infeasible) {
            ++m.qpInfeasibleSteps;
        } else if (out.status == earshot::safety::FilterStatus::InvalidInput) {
            ++m.invalidInputSteps;
        }
        if (outcome == app::TickOutcome::GoalReached || (planner && planner->done())) {
            done = true;
            break;
        }
        if (outcome == app::TickOutcome::Unreachable && !m.unreachable) {
            m.unreachable = true;
            m.unreachableAtS = k * dtS;
        }
        // Stopped for good at an unreachable waypoint, or after the last one with some skipped:
        // the trial has ended.
        if (outcome == app::TickOutcome::Unreachable &&
            (loop.routeStage().status() == app::RouteStatus::Unreachable || loop.tracker().done()) &&
            std::fabs(plant.state().v) < 1e-3) {
            break;
        }
        // Deadlock: sampled at ticks on the true speed.
        if (std::fabs(plant.state().v) < sc.metrics.deadlockSpeedMps) {
            stillS += dtS;
            if (stillS >= sc.metrics.deadlockTimeS - 1e-9 && !m.deadlock) {
                m.deadlock = true;
                m.deadlockStartS = k * dtS - stillS + dtS;
            }
        } else {
            stillS = 0.0;
        }
        if (k == ticks) {
            break;  // time limit: no integration past it
        }
        // The margin the filter enforced: the raw z for the paper's controllers, the governed,
        // continuously growing one (z + dz/dt t) for the beyond-paper ones.
        const double zStart = static_cast<double>(loop.enforcedRisk());
        const double zRate = static_cast<double>(loop.enforcedRiskRate());
        zNow = zStart;
        const double h = dtS / sc.metrics.substeps;
        const std::uint64_t tickStartUs = clock.nowUs();
        plant.advance(dtS, [&](double tS, const hal::host::PlantState& s, double /*travelled*/) {
            if (imperfect) {
                sensed.record(tickStartUs + static_cast<std::uint64_t>(std::llround(tS * 1e6)), s);
            }
            zNow = zStart + zRate * tS;
            if (!obstacles.empty()) {
                double phys = 0.0;
                double infl = 0.0;
                distances(s.x, s.y, phys, infl);
                m.minSignedDistanceM = std::min(m.minSignedDistanceM, phys);
                m.minSignedDistanceInflatedM = std::min(m.minSignedDistanceInflatedM, infl);
                m.violationTimeS += negativeTime(prevPhys + tol, phys + tol, h);
                m.violationTimeInflatedS += negativeTime(prevInfl + tol, infl + tol, h);
                prevPhys = phys;
                prevInfl = infl;
            }
            wallCheck(prevX, prevY, s.x, s.y);
            prevX = s.x;
            prevY = s.y;
        });
        clock.advance(period);
        // The inflated margin jumps with z at the next tick; restart its interpolation there.
        if (!controller.beyondPaper && !obstacles.empty() && static_cast<std::size_t>(k + 1) < z.size() &&
            z[static_cast<std::size_t>(k + 1)] != risk) {
            zNow = static_cast<double>(z[static_cast<std::size_t>(k + 1)]);
            double phys = 0.0;
            distances(plant.state().x, plant.state().y, phys, prevInfl);
            m.minSignedDistanceInflatedM = std::min(m.minSignedDistanceInflatedM, prevInfl);
        }
    }
    m.waypointsSkipped = loop.routeStage().skipped();
    m.success = done && m.waypointsSkipped == 0;
    m.ticks = loop.tickCount();
    m.completionTimeS = static_cast<double>(k) * dtS;
    m.pathLengthM = plant.pathLengthM();
    m.waypointsReached = loop.tracker().index();
    const auto& goal = sc.waypoints.back();
    m.finalGoalDistanceM = std::hypot(plant.state().x - goal.x, plant.state().y - goal.y);
    m.audioFaultTicks = loop.faults().risk.audioFault;
    const earshot::app::ExternalCommandFaults& cf = loop.faults().command;
    m.commandLostTicks = cf.notReady + cf.stale + cf.invalid + cf.error;
    if (planner) {
        m.waypointsReached = static_cast<int>(planner->waypointIndex());
    }
    plant.reportContacts(m);
    m.robustMarginM = static_cast<double>(robustMarginOf(sc, controller, &imperfections).total);
    const earshot::app::OdometryFaults& of = loop.faults().odometry;
    m.odometryLostTicks = of.notReady + of.invalid + of.stale + of.error + of.implausible + of.holdTicks;
    m.execMaxUs = loop.stats().execution.maxUs();
    m.execMeanUs = static_cast<double>(loop.stats().execution.meanUs());
    if (obstacles.empty()) {
        m.minSignedDistanceM = 0.0;
        m.minSignedDistanceInflatedM = 0.0;
    }
    return m;
}

}  // namespace sim
