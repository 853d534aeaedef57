// SPDX-License-Identifier: MIT
// The MuJoCo plant: loads the generated world through an in-memory file system, steps the
// physics with the drive model in front of the wheel motors, and reads the true state back.
#include "hal_host/mujoco_plant.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>

#include "earshot/math/saturate.hpp"

namespace hal::host {

namespace {

constexpr const char* kWorldFile = "earshot_world.xml";
// How far the footprint must get from an obstacle or wall for the next touch to count as a new
// contact: a pushing or scraping robot's contact flickers at sub-millimetre separations.
constexpr double kSeparationM = 0.005;

// MuJoCo's default warning handler prints and appends to MUJOCO_LOG.TXT in the working
// directory; the library never prints, and the warnings are counted in mjData anyway
// (physicsWarnings()). Installed once, only where the program has not set its own.
void silenceMujocoWarnings() {
    static std::once_flag once;
    std::call_once(once, [] {
        if (mju_user_warning == nullptr) mju_user_warning = [](const char*) {};
    });
}

struct VfsDeleter {
    void operator()(mjVFS* vfs) const {
        mj_deleteVFS(vfs);
        delete vfs;
    }
};

mjModel* loadFromMemory(const std::string& xml, std::string& error) {
    // The simulator creates plants on several threads; MuJoCo 2.2's XML parser keeps global
    // state (the last loaded model), so loads are serialised (each takes well under 1 ms).
    static std::mutex loadMutex;
    const std::lock_guard<std::mutex> lock(loadMutex);
    // mjVFS holds 2000 fixed-size file names (about 2 MB): on the heap.
    std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
    mj_defaultVFS(vfs.get());
    if (mj_makeEmptyFileVFS(vfs.get(), kWorldFile, static_cast<int>(xml.size())) != 0) {
        error = "cannot create the in-memory MJCF file";
        return nullptr;
    }
    const int index = mj_findFileVFS(vfs.get(), kWorldFile);
    std::memcpy(vfs->filedata[index], xml.data(), xml.size());
    char message[1000] = "";
    mjModel* model = mj_loadXML(kWorldFile, vfs.get(), message, sizeof message);
    if (model == nullptr) {
        error = message;
        // MuJoCo's messages span lines; the caller gets one.
        for (char& c : error) {
            if (c == '\n') c = ' ';
        }
    }
    return model;
}

double yawOf(const mjtNum* quat) {
    const double w = quat[0];
    const double x = quat[1];
    const double y = quat[2];
    const double z = quat[3];
    return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

}  // namespace

struct MujocoPlant::Impl {
    ~Impl() {
        mj_deleteData(data);
        mj_deleteModel(model);
    }
    mjModel* model = nullptr;
    mjData* data = nullptr;
    std::string xml;
    DiffDriveGeometry geometry;
    int freeQpos = 0;
    int freeQvel = 0;
    int leftQvel = 0;
    int rightQvel = 0;
    int leftActuator = 0;
    int rightActuator = 0;
    int footprint = 0;
    int obstacleCount = 0;
    std::vector<int> geomSlot;                ///< geom id -> obstacle index, walls after them; -1: neither
    std::vector<std::uint64_t> lastNearStep;  ///< per slot: the last step it was within kSeparationM (0: never)
    std::vector<std::uint8_t> armed;          ///< per slot: its next touch is a new contact event
};

MujocoPlant::MujocoPlant(std::unique_ptr<Impl> impl, const SimClock& clock, int substeps,
                         const DriveImperfections& drive, double timestepS)
    : impl_(std::move(impl)),
      clock_(clock),
      substeps_(substeps < 1 ? 1 : substeps),
      drive_(drive),
      timestepS_(timestepS) {}

MujocoPlant::~MujocoPlant() = default;

std::unique_ptr<MujocoPlant> MujocoPlant::create(const MujocoRobotParams& params, const DriveImperfections& drive,
                                                 const PlantState& start, const std::vector<MujocoObstacle>& obstacles,
                                                 const std::vector<MujocoWall>& walls, const SimClock& clock,
                                                 int substeps, std::string& error) {
    error.clear();
    if (!std::isfinite(start.x) || !std::isfinite(start.y) || !std::isfinite(start.v) || !std::isfinite(start.theta)) {
        error = "non-finite start state";
        return nullptr;
    }
    silenceMujocoWarnings();
    auto impl = std::make_unique<Impl>();
    impl->xml = mjcfWorld(params, obstacles, walls, error);
    if (!error.empty()) return nullptr;
    const std::string source = params.mjcfPath.empty() ? "built-in robot MJCF" : "robot MJCF " + params.mjcfPath;
    impl->model = loadFromMemory(impl->xml, error);
    if (impl->model == nullptr) {
        error = source + ": " + error;
        return nullptr;
    }
    mjModel* m = impl->model;
    m->opt.timestep = params.timestepS;  // a user file's own <option> does not override the plant's

    auto require = [&](mjtObj type, const char* name, const char* what) {
        const int id = mj_name2id(m, type, name);
        if (id < 0 && error.empty()) error = source + ": no " + what + " named '" + name + "'";
        return id;
    };
    const int body = require(mjOBJ_BODY, "robot", "body");
    const int left = require(mjOBJ_JOINT, "left_wheel", "joint");
    const int right = require(mjOBJ_JOINT, "right_wheel", "joint");
    impl->leftActuator = require(mjOBJ_ACTUATOR, "left_motor", "actuator");
    impl->rightActuator = require(mjOBJ_ACTUATOR, "right_motor", "actuator");
    impl->footprint = require(mjOBJ_GEOM, "footprint", "geom");
    if (!error.empty()) return nullptr;
    if (m->body_parentid[body] != 0 || m->body_jntnum[body] < 1 || m->jnt_type[m->body_jntadr[body]] != mjJNT_FREE) {
        error = source + ": body 'robot' must be a child of worldbody with a free joint";
        return nullptr;
    }
    if (m->jnt_type[left] != mjJNT_HINGE || m->jnt_type[right] != mjJNT_HINGE) {
        error = source + ": 'left_wheel' and 'right_wheel' must be hinge joints";
        return nullptr;
    }
    if ((m->geom_conaffinity[impl->footprint] & 2) == 0) {
        error = source + ": geom 'footprint' needs conaffinity bit 2 (obstacles and walls have contype 2)";
        return nullptr;
    }
    const int freeJoint = m->body_jntadr[body];
    impl->freeQpos = m->jnt_qposadr[freeJoint];
    impl->freeQvel = m->jnt_dofadr[freeJoint];
    impl->leftQvel = m->jnt_dofadr[left];
    impl->rightQvel = m->jnt_dofadr[right];
    impl->geometry = params.geometry;

    impl->geomSlot.assign(static_cast<std::size_t>(m->ngeom), -1);
    impl->obstacleCount = static_cast<int>(obstacles.size());
    for (std::size_t i = 0; i < obstacles.size() + walls.size(); ++i) {
        const bool isObstacle = i < obstacles.size();
        const std::string name = isObstacle ? "earshot_obstacle_" + std::to_string(i)
                                            : "earshot_wall_" + std::to_string(i - obstacles.size());
        const int id = mj_name2id(m, mjOBJ_GEOM, name.c_str());
        if (id < 0) {
            error = source + ": generated geom '" + name + "' missing";
            return nullptr;
        }
        impl->geomSlot[static_cast<std::size_t>(id)] = static_cast<int>(i);
    }
    impl->lastNearStep.assign(obstacles.size() + walls.size(), 0);
    impl->armed.assign(obstacles.size() + walls.size(), 1);
    // Report footprint pairs up to kSeparationM apart (gap = margin: no force until they touch).
    m->geom_margin[impl->footprint] = kSeparationM;
    m->geom_gap[impl->footprint] = kSeparationM;

    impl->data = mj_makeData(m);
    if (impl->data == nullptr) {
        error = source + ": mj_makeData failed";
        return nullptr;
    }
    mjData* d = impl->data;
    // Level at the start pose; the chassis height is the model's own.
    mjtNum* q = d->qpos + impl->freeQpos;
    q[0] = start.x;
    q[1] = start.y;
    q[3] = std::cos(0.5 * start.theta);
    q[4] = 0.0;
    q[5] = 0.0;
    q[6] = std::sin(0.5 * start.theta);
    mjtNum* qv = d->qvel + impl->freeQvel;
    qv[0] = start.v * std::cos(start.theta);  // free joint: linear velocity in the world frame
    qv[1] = start.v * std::sin(start.theta);
    const double spin = start.v / params.geometry.wheelRadiusM;
    d->qvel[impl->leftQvel] = spin;
    d->qvel[impl->rightQvel] = spin;
    d->ctrl[impl->leftActuator] = spin;
    d->ctrl[impl->rightActuator] = spin;
    mj_forward(m, d);

    std::unique_ptr<MujocoPlant> plant(new MujocoPlant(std::move(impl), clock, substeps, drive, params.timestepS));
    plant->drive_.reset(start.v, 0.0);
    plant->state_ = start;
    return plant;
}

Status MujocoPlant::read(OdomSample& out) {
    out.state.x = static_cast<float>(state_.x);
    out.state.y = static_cast<float>(state_.y);
    out.state.v = static_cast<float>(state_.v);
    out.state.theta = static_cast<float>(std::remainder(state_.theta, 2.0 * M_PI));
    out.timestampUs = clock_.nowUs();
    out.valid = true;
    return Status::Ok;
}

Status MujocoPlant::write(const ActuatorCommand& command) {
    // Only the fields this drive uses: it takes a speed setpoint, not an acceleration.
    if (!std::isfinite(command.velocityMps) || !std::isfinite(command.omegaRadps)) {
        earshot::math::saturatingAdd(faults_.rejectedCommands);
        drive_.setSetpoint(0.0, 0.0);
        return Status::Invalid;
    }
    drive_.setSetpoint(static_cast<double>(command.velocityMps), static_cast<double>(command.omegaRadps));
    return Status::Ok;
}

double MujocoPlant::stepUntil(double tS) {
    const auto target = static_cast<std::uint64_t>(std::llround(tS / timestepS_));
    const double before = pathLengthM_;
    while (steps_ < target) physicsStep();
    return pathLengthM_ - before;
}

void MujocoPlant::physicsStep() {
    Impl& s = *impl_;
    mjData* d = s.data;
    drive_.step(timestepS_);
    const WheelSpeeds target = wheelSpeedsFor(drive_.v(), drive_.omega(), s.geometry);
    d->ctrl[s.leftActuator] = target.leftRadps;
    d->ctrl[s.rightActuator] = target.rightRadps;
    const double speedBefore = std::fabs(state_.v);
    mj_step(s.model, d);
    ++steps_;

    const mjtNum* q = d->qpos + s.freeQpos;
    const mjtNum* qv = d->qvel + s.freeQvel;
    const double yaw = yawOf(q + 3);
    const double c = std::cos(yaw);
    const double sn = std::sin(yaw);
    state_.x = q[0];
    state_.y = q[1];
    state_.v = qv[0] * c + qv[1] * sn;
    state_.theta += std::remainder(yaw - state_.theta, 2.0 * M_PI);  // unwrapped, as SimulatedPlant keeps it
    pathLengthM_ += 0.5 * (speedBefore + std::fabs(state_.v)) * timestepS_;

    const double halfBase = 0.5 * s.geometry.wheelBaseM;
    const double yawRate = yawRateRadps();
    const double r = s.geometry.wheelRadiusM;
    const double slipLeft = std::fabs(d->qvel[s.leftQvel] * r - (state_.v - yawRate * halfBase));
    const double slipRight = std::fabs(d->qvel[s.rightQvel] * r - (state_.v + yawRate * halfBase));
    wheelSlipMaxMps_ = std::max(wheelSlipMaxMps_, std::max(slipLeft, slipRight));

    // The footprint's contacts come with those within kSeparationM (its margin, inactive in the
    // solver). A touch (dist < 0) is a new contact event if the pair has been unlisted (farther
    // than kSeparationM) at some step since its last touch: a scraping robot is one event.
    bool touching = false;
    for (int i = 0; i < d->ncon; ++i) {
        const mjContact& contact = d->contact[i];
        int other = -1;
        if (contact.geom1 == s.footprint) other = contact.geom2;
        if (contact.geom2 == s.footprint) other = contact.geom1;
        if (other < 0) continue;
        const int slot = s.geomSlot[static_cast<std::size_t>(other)];
        if (slot < 0) continue;
        const auto index = static_cast<std::size_t>(slot);
        if (s.lastNearStep[index] + 1 < steps_) s.armed[index] = 1;  // it was farther away at the previous step
        s.lastNearStep[index] = steps_;
        if (contact.dist >= 0.0) continue;
        touching = true;
        contacts_.maxDepthM = std::max(contacts_.maxDepthM, -static_cast<double>(contact.dist));
        if (s.armed[index] != 0) {
            s.armed[index] = 0;
            auto& counter = slot < s.obstacleCount ? contacts_.obstacleContacts : contacts_.wallContacts;
            earshot::math::saturatingAdd(counter);
        }
    }
    if (touching) contacts_.contactTimeS += timestepS_;
}

WheelSpeeds MujocoPlant::wheelSpeeds() const {
    return WheelSpeeds{impl_->data->qvel[impl_->leftQvel], impl_->data->qvel[impl_->rightQvel]};
}

double MujocoPlant::yawRateRadps() const {
    // The free joint's angular velocity is in the body frame; its world z component is the third
    // row of the body's rotation matrix applied to it.
    const mjtNum* q = impl_->data->qpos + impl_->freeQpos + 3;
    const mjtNum* w = impl_->data->qvel + impl_->freeQvel + 3;
    const double r20 = 2.0 * (q[1] * q[3] - q[0] * q[2]);
    const double r21 = 2.0 * (q[2] * q[3] + q[0] * q[1]);
    const double r22 = 1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]);
    return r20 * w[0] + r21 * w[1] + r22 * w[2];
}

int MujocoPlant::physicsWarnings() const {
    int count = 0;
    for (const mjWarningStat& warning : impl_->data->warning) count += warning.number;
    return count;
}

const std::string& MujocoPlant::mjcf() const { return impl_->xml; }

}  // namespace hal::host
