// SPDX-License-Identifier: MIT
#pragma once
// A simulation scenario, read from TOML (docs/scenarios.md gives every key, its unit and default).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace sim {

struct Point {
    double x = 0.0;
    double y = 0.0;
};

struct Wall {
    Point from;
    Point to;
};

struct ObstacleSpec {
    Point center;
    double radiusM = 0.5;  ///< physical radius
    double dBaseM = 0.0;   ///< margin added at full audio risk (z = 1)
};

struct ControllerParams {  // defaults: the paper's table 1
    double c1 = 3.0;
    double c2 = 1.0;
    double dtS = 0.1;
    double vDesMps = 0.5;
    double k1 = 1.0;
    double k2 = 1.0;
    double aMax = 2.5;
    double omegaMax = 1.0;
    double aspect = 1.8;
    double qpWeightA = 1.0;      ///< QP cost weight on a (the printed reading: 1)
    double qpWeightOmega = 1.0;  ///< QP cost weight on omega (the printed reading: 1)
    // Beyond-the-paper controllers (the "-plus" names) only:
    double wallClearanceM = 0.15;    ///< walls as barriers: robot radius + half thickness
    double inflationRatePerS = 2.0;  ///< governed |dz/dt|: full margin in 0.5 s
};

enum class AudioKind { None, File, Timeline };
enum class AudioRender { Synthetic, Ideal };

struct AudioSpec {
    AudioKind kind = AudioKind::None;
    // kind File
    std::string file;      ///< resolved against the scenario's directory
    double offsetS = 0.0;  ///< recording time played at simulated t = 0
    // kind Timeline
    std::vector<std::pair<double, double>> onIntervalsS;  ///< jackhammer ON [start, end)
    AudioRender render = AudioRender::Synthetic;
    int sampleRateHz = 16000;
    double snrDb = 20.0;       ///< synthetic: jackhammer RMS over background RMS (power dB)
    double blowRateHz = 20.0;  ///< synthetic: blows per second
    unsigned long long seed = 1;
};

struct MetricParams {
    double deadlockSpeedMps = 0.02;
    double deadlockTimeS = 2.0;
    double wallContactDistanceM = 0.0;  ///< contact when the robot centre is this close (or crosses)
    int substeps = 20;                  ///< plant sub-intervals per tick at which metrics are sampled
    /// Violation time counts signed distances below -tolerance: the float32 filter holds a
    /// deadlocked robot on its barrier's zero level to within a few ulps (~1e-7 m at 5 m).
    double violationToleranceM = 1e-6;
};

enum class PlantIntegrator { Exact, SemiImplicitEuler };

enum class PlantModel { Unicycle, Mujoco };

/// [plant] model = "mujoco": a differential-drive robot in MuJoCo (docs/plant.md).
struct MujocoSpec {
    std::string mjcf;  ///< the robot's MJCF file (resolved against the scenario); empty: built in
    double wheelBaseM = 0.44;
    double wheelRadiusM = 0.08;
    double massKg = 30.0;
    double robotRadiusM = 0.05;  ///< collision footprint about the axle midpoint (radii are C-space)
    double actuatorGain = 20.0;  ///< velocity actuator kv [N m s/rad]
    double maxTorqueNm = 12.0;
    double friction = 0.9;
    double motorInertiaKgm2 = 0.04;  ///< geared-motor rotor inertia at the wheel (armature)
    double timestepS = 0.0025;
};

/// A value that is either fixed or drawn per trial, uniformly from [lo, hi].
struct Drawn {
    double lo = 0.0;
    double hi = 0.0;
    [[nodiscard]] bool fixed() const { return lo == hi; }
};

/// [imperfections]: what the robot's sensing and drive get wrong (host HAL), each value fixed
/// or drawn per trial from the trial's seed.
struct ImperfectionSpec {
    Drawn positionSigmaM;
    Drawn headingSigmaRad;
    Drawn speedSigmaMps;
    Drawn latencyS;
    Drawn dropoutProbability;
    double dropoutMeanS = 0.05;
    Drawn lagS;                   ///< first-order drive lag (speed and yaw rate)
    double accelLimitMps2 = 0.0;  ///< drive rate limits (0: none)
    double yawAccelLimitRadps2 = 0.0;
    double deadbandMps = 0.0;
    double deadbandRadps = 0.0;
    [[nodiscard]] bool any() const;
};

/// The imperfections of one trial (every Drawn resolved).
struct TrialImperfections {
    double positionSigmaM = 0.0;
    double headingSigmaRad = 0.0;
    double speedSigmaMps = 0.0;
    double latencyS = 0.0;
    double dropoutProbability = 0.0;
    double dropoutMeanS = 0.05;
    double lagS = 0.0;
    double accelLimitMps2 = 0.0;
    double yawAccelLimitRadps2 = 0.0;
    double deadbandMps = 0.0;
    double deadbandRadps = 0.0;
    std::uint64_t seed = 1;  ///< of the odometry noise
};

/// [robust]: the "-plus" controllers' robust margin and state estimate (docs/math.md, "Robust
/// margin"). Bounds < 0 are derived from the trial's imperfections.
struct RobustSpec {
    bool enabled = true;  ///< applies when the trial has imperfections or the MuJoCo plant
    bool margin = true;   ///< false: the estimate only, without the margin (to see what the margin buys)
    double positionErrorM = -1.0;
    double headingErrorRad = -1.0;
    double speedErrorMps = -1.0;
    double lagS = -1.0;
    double estimatorGain = 0.5;  ///< weight of a new measurement in the estimate
};

/// [nominal]: where the loop's nominal command comes from. External: a scripted planner (the
/// host's PursuitPlanner) publishes (v, omega) straight at each waypoint in turn, blind to
/// obstacles, and the loop filters it (app::NominalSource::External).
struct NominalSpec {
    bool external = false;
    double speedMps = -1.0;           ///< the planner's speed (< 0: controller.v_des_mps)
    double rateHz = 10.0;             ///< how often the planner publishes (commands held between)
    double commandTimeoutS = 0.25;    ///< an older command is stale: the loop brakes
    double vMaxMps = 1.0;             ///< the loop clamps faster commands
    double speedTimeConstantS = 0.0;  ///< a = (v_cmd - v) / max(this, dt)
    /// The planner publishes nothing in these [start, end) intervals (a crashed planner).
    std::vector<std::pair<double, double>> outagesS;
};

/// What the "-plus" controllers do at a waypoint that no route reaches ([route] on_unreachable).
enum class UnreachablePolicy { Stop, Skip };

struct Scenario {
    std::string path;  ///< file it was read from
    std::string name;
    std::string description;
    double arenaWidthM = 10.0;  ///< along x
    double arenaHeightM = 5.5;  ///< along y
    bool boundaryWalls = true;
    std::vector<Wall> walls;  ///< including the boundary when boundaryWalls
    std::vector<ObstacleSpec> obstacles;
    double startX = 0.0;
    double startY = 0.0;
    double startThetaRad = 0.0;
    double startVMps = 0.0;
    std::vector<Point> waypoints;
    double reachToleranceM = 0.25;
    double timeLimitS = 60.0;
    UnreachablePolicy onUnreachable = UnreachablePolicy::Stop;
    double routeClearanceM = 0.1;  ///< planned routes keep this beyond the full margins ("-plus")
    ControllerParams controller;
    double perturbationFactor = 2.0;  ///< centres shift by U(-f r, f r) per axis per trial
    AudioSpec audio;
    MetricParams metrics;
    PlantIntegrator integrator = PlantIntegrator::Exact;  ///< [plant] integrator
    PlantModel plant = PlantModel::Unicycle;              ///< [plant] model
    MujocoSpec mujoco;
    ImperfectionSpec imperfections;
    RobustSpec robust;
    NominalSpec nominal;
};

/// The trial's imperfections: ranges drawn from `seed` (independently of the obstacle draw).
[[nodiscard]] TrialImperfections drawImperfections(const ImperfectionSpec& spec, std::uint64_t seed);

/// Reads and validates a scenario. On failure returns false and sets `error` to one line
/// "FILE:LINE: what is wrong" (LINE omitted when the file itself cannot be read).
[[nodiscard]] bool loadScenario(const std::string& path, Scenario& out, std::string& error);

/// Same, from text (for tests); `path` is only used in messages and to resolve audio files.
[[nodiscard]] bool parseScenario(const std::string& text, const std::string& path, Scenario& out, std::string& error);

}  // namespace sim
