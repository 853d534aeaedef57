// SPDX-License-Identifier: MIT
// The generated MJCF world: floor, obstacles, walls and the built-in differential-drive robot.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "hal_host/mujoco_plant.hpp"
#include "mujoco_options.hpp"

namespace hal::host {

namespace {

std::string num(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.10g", value);
    return text;
}

std::string xmlEscaped(const std::string& text) {
    std::string out;
    for (const char c : text) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

bool positive(double value) { return std::isfinite(value) && value > 0.0; }

constexpr double kWheelMassFraction = 0.05;
constexpr double kWheelHalfWidthM = 0.02;

/// The built-in wheel's inertia about its axle: a solid disc of 5 % of the robot's mass.
double builtInWheelInertia(const MujocoRobotParams& p) {
    return 0.5 * kWheelMassFraction * p.massKg * p.geometry.wheelRadiusM * p.geometry.wheelRadiusM;
}

std::string checkParams(const MujocoRobotParams& p) {
    if (!positive(p.geometry.wheelBaseM)) return "wheel base must be > 0";
    if (!positive(p.geometry.wheelRadiusM)) return "wheel radius must be > 0";
    if (!positive(p.massKg)) return "robot mass must be > 0";
    if (!positive(p.robotRadiusM)) return "robot radius must be > 0";
    if (!positive(p.actuatorGain)) return "actuator gain must be > 0";
    if (!positive(p.maxTorqueNm)) return "motor torque limit must be > 0";
    if (!positive(p.friction)) return "wheel friction must be > 0";
    if (!std::isfinite(p.motorInertiaKgm2) || p.motorInertiaKgm2 < 0.0) return "motor inertia must be >= 0";
    if (!positive(p.timestepS) || p.timestepS > 0.05) return "physics timestep must be in (0, 0.05] s";
    if (p.mjcfPath.empty()) {
        // The explicit integrator and the built-in robot's free-spinning wheel servo: stable for
        // h kv / I < 2, with a margin.
        const double wheelInertia = builtInWheelInertia(p) + p.motorInertiaKgm2;
        if (p.timestepS * p.actuatorGain / wheelInertia >= 1.8) {
            return "physics timestep " + num(p.timestepS) + " s too long for the wheel servo: needs < " +
                   num(1.8 * wheelInertia / p.actuatorGain) + " s (or more motor inertia, or less gain)";
        }
    }
    return {};
}

// The built-in robot, its chassis frame at the axle midpoint (x forward, z up), wheel centres at
// height r. Every size derives from the parameters:
//   chassis  mass m - 2 m_w as an explicit inertial, a solid box 2R long, b wide, 0.2 m high
//            (the visible box; it collides with nothing), centre of mass 3 cm behind and 5 cm
//            above the axle;
//   wheels   solid discs of radius r, 4 cm wide, mass m_w = 5 % of m each, at y = +-b/2, hinge
//            axis +y (positive spin rolls forward). The disc (a cylinder) is drawn; the floor
//            touches a sphere of radius r, whose single contact point under the axle is a
//            tyre's contact patch centre: a rigid cylinder touches at its two rim edges, which
//            scrub in every turn (1.2 m off after 20 s of figure-eight) and double the contacts.
//            Sliding friction `friction` against the floor (priority 1: the wheel's friction is
//            the contact's);
//   casters  a frictionless sphere (condim 1) of radius 0.4 r, max(0.8 R, b/2) behind the axle,
//            carries the rear: the centre of mass 3 cm behind the axle puts ~14 % of the weight
//            on it, the rest gives the wheels their grip. The same sphere as far in front, 5 mm
//            above the floor, is the anti-tip skid that catches the chassis when hard braking
//            pitches it forward. The lever is b/2 rather than inside the footprint: at 0.12 m the
//            motors' reaction torque lifts the wheels off the floor when they accelerate at the
//            torque limit. (Two casters on the floor would share the weight equally with the
//            wheels, a soft contact's load being set by its penetration, and halve the traction.)
//   footprint the collision cylinder of radius R around the axle midpoint, 2 cm to 32 cm above
//            the floor: it touches only obstacles and walls, as a bumper: friction 0.3 and an
//            overdamped contact (damping ratio 2), which absorbs an impact. With MuJoCo's
//            default (critically damped, friction 1) a 0.5 m/s impact rebounds and the friction
//            at the bumper lifts the wheels: the contact flickers (14 contact events for one).
//   motors   velocity actuators on the hinges, torque kv (ctrl - spin rate) clamped to
//            +-maxTorque, ctrl = target spin rate [rad/s]; the rotor's reflected inertia
//            motorInertia is the hinge's armature.
// Collision bits: floor contype 1 / conaffinity 0; wheels and casters 0 / 1 (touch the floor
// only); obstacles and walls 2 / 0; footprint 0 / 2 (touches obstacles and walls only).
void appendBuiltInRobotBody(const MujocoRobotParams& p, std::string& xml) {
    const double r = p.geometry.wheelRadiusM;
    const double b = p.geometry.wheelBaseM;
    const double radius = p.robotRadiusM;
    const double wheelMass = kWheelMassFraction * p.massKg;
    const double chassisMass = p.massKg - 2.0 * wheelMass;
    const double lx = 2.0 * radius;
    const double ly = b;
    const double lz = 0.2;
    const double ixx = chassisMass * (ly * ly + lz * lz) / 12.0;
    const double iyy = chassisMass * (lx * lx + lz * lz) / 12.0;
    const double izz = chassisMass * (lx * lx + ly * ly) / 12.0;
    const double wheelHalfWidth = kWheelHalfWidthM;
    const double wheelIyy = builtInWheelInertia(p);  // a solid disc about its axle
    const double wheelIxx = wheelMass * (3.0 * r * r + 4.0 * wheelHalfWidth * wheelHalfWidth) / 12.0;
    const double casterRadius = 0.4 * r;
    const double casterX = std::max(0.8 * radius, 0.5 * b);
    const double casterZ = casterRadius - r;
    const double comX = -0.03;
    const double antiTipGap = 0.005;
    const double footprintHalfHeight = 0.15;
    const double footprintZ = 0.02 + footprintHalfHeight - r;

    xml += "    <body name=\"robot\" pos=\"0 0 " + num(r) + "\">\n";
    xml += "      <freejoint name=\"robot_free\"/>\n";
    xml += "      <inertial pos=\"" + num(comX) + " 0 0.05\" mass=\"" + num(chassisMass) + "\" diaginertia=\"" +
           num(ixx) + " " + num(iyy) + " " + num(izz) + "\"/>\n";
    xml += "      <geom name=\"chassis\" type=\"box\" size=\"" + num(lx / 2) + " " + num(ly / 2 - 0.03) + " " +
           num(lz / 2) + "\" pos=\"0 0 0.05\" contype=\"0\" conaffinity=\"0\" group=\"1\"/>\n";
    xml += "      <geom name=\"footprint\" type=\"cylinder\" size=\"" + num(radius) + " " + num(footprintHalfHeight) +
           "\" pos=\"0 0 " + num(footprintZ) +
           "\" contype=\"0\" conaffinity=\"2\" priority=\"1\" friction=\"0.3 0.005 0.0001\" solref=\"0.02 2\" "
           "group=\"2\"/>\n";
    xml += "      <geom name=\"caster\" type=\"sphere\" size=\"" + num(casterRadius) + "\" pos=\"" + num(-casterX) +
           " 0 " + num(casterZ) + "\" contype=\"0\" conaffinity=\"1\" condim=\"1\" priority=\"2\"/>\n";
    xml += "      <geom name=\"anti_tip\" type=\"sphere\" size=\"" + num(casterRadius) + "\" pos=\"" + num(casterX) +
           " 0 " + num(casterZ + antiTipGap) + "\" contype=\"0\" conaffinity=\"1\" condim=\"1\" priority=\"2\"/>\n";
    for (const char* side : {"left", "right"}) {
        const double y = side[0] == 'l' ? b / 2 : -b / 2;
        xml += "      <body name=\"" + std::string(side) + "_wheel_body\" pos=\"0 " + num(y) + " 0\">\n";
        xml += "        <joint name=\"" + std::string(side) + "_wheel\" type=\"hinge\" axis=\"0 1 0\" armature=\"" +
               num(p.motorInertiaKgm2) + "\"/>\n";
        xml += "        <inertial pos=\"0 0 0\" mass=\"" + num(wheelMass) + "\" diaginertia=\"" + num(wheelIxx) + " " +
               num(wheelIyy) + " " + num(wheelIxx) + "\"/>\n";
        xml += "        <geom name=\"" + std::string(side) + "_wheel_tyre\" type=\"cylinder\" size=\"" + num(r) + " " +
               num(wheelHalfWidth) + "\" zaxis=\"0 1 0\" contype=\"0\" conaffinity=\"0\" group=\"1\"/>\n";
        xml += "        <geom name=\"" + std::string(side) + "_wheel_contact\" type=\"sphere\" size=\"" + num(r) +
               "\" contype=\"0\" conaffinity=\"1\" condim=\"3\" priority=\"1\" friction=\"" + num(p.friction) +
               " 0.005 0.0001\" group=\"2\"/>\n";
        xml += "      </body>\n";
    }
    xml += "    </body>\n";
}

void appendBuiltInActuators(const MujocoRobotParams& p, std::string& xml) {
    xml += "  <actuator>\n";
    for (const char* side : {"left", "right"}) {
        xml += "    <velocity name=\"" + std::string(side) + "_motor\" joint=\"" + std::string(side) +
               "_wheel\" kv=\"" + num(p.actuatorGain) + "\" forcelimited=\"true\" forcerange=\"" + num(-p.maxTorqueNm) +
               " " + num(p.maxTorqueNm) + "\"/>\n";
    }
    xml += "  </actuator>\n";
}

}  // namespace

std::string mjcfWorld(const MujocoRobotParams& params, const std::vector<MujocoObstacle>& obstacles,
                      const std::vector<MujocoWall>& walls, std::string& error) {
    error = checkParams(params);
    if (!error.empty()) return {};
    std::string include;
    if (!params.mjcfPath.empty()) {
        std::error_code ec;
        const std::filesystem::path path = std::filesystem::absolute(params.mjcfPath, ec);
        if (ec || !std::filesystem::is_regular_file(path, ec)) {
            error = "robot MJCF " + params.mjcfPath + ": no such file";
            return {};
        }
        include = path.string();
    }

    std::string xml = "<mujoco model=\"earshot\">\n";
    xml += "  <option timestep=\"" + num(params.timestepS) + "\" integrator=\"" + mujoco_options::kIntegrator +
           "\" solver=\"Newton\" iterations=\"" + std::to_string(mujoco_options::kSolverIterations) +
           "\" tolerance=\"" + num(mujoco_options::kSolverTolerance) + "\"/>\n";
    xml += "  <worldbody>\n";
    xml += "    <geom name=\"earshot_floor\" type=\"plane\" size=\"0 0 1\" contype=\"1\" conaffinity=\"0\"/>\n";
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
        const MujocoObstacle& o = obstacles[i];
        if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.radiusM)) {
            error = "obstacle " + std::to_string(i) + ": non-finite position or radius";
            return {};
        }
        if (o.radiusM <= params.robotRadiusM + 0.01) {
            error = "obstacle " + std::to_string(i) + ": radius " + num(o.radiusM) +
                    " m must exceed the robot radius " + num(params.robotRadiusM) +
                    " m + 0.01 (obstacle radii include the robot's size)";
            return {};
        }
        xml += "    <geom name=\"earshot_obstacle_" + std::to_string(i) + "\" type=\"cylinder\" size=\"" +
               num(o.radiusM - params.robotRadiusM) + " 0.5\" pos=\"" + num(o.x) + " " + num(o.y) +
               " 0.5\" contype=\"2\" conaffinity=\"0\"/>\n";
    }
    for (std::size_t i = 0; i < walls.size(); ++i) {
        const MujocoWall& w = walls[i];
        const double dx = w.x1 - w.x0;
        const double dy = w.y1 - w.y0;
        const double length = std::hypot(dx, dy);
        if (!std::isfinite(length) || !std::isfinite(w.x0) || !std::isfinite(w.y0)) {
            error = "wall " + std::to_string(i) + ": non-finite end points";
            return {};
        }
        if (length < 1e-6 || !positive(w.halfThicknessM)) {
            error = "wall " + std::to_string(i) + ": zero length or half-thickness";
            return {};
        }
        const double angle = std::atan2(dy, dx);
        xml += "    <geom name=\"earshot_wall_" + std::to_string(i) + "\" type=\"box\" size=\"" + num(length / 2) +
               " " + num(w.halfThicknessM) + " 0.5\" pos=\"" + num(0.5 * (w.x0 + w.x1)) + " " +
               num(0.5 * (w.y0 + w.y1)) + " 0.5\" quat=\"" + num(std::cos(angle / 2)) + " 0 0 " +
               num(std::sin(angle / 2)) + "\" contype=\"2\" conaffinity=\"0\"/>\n";
    }
    if (include.empty()) appendBuiltInRobotBody(params, xml);
    xml += "  </worldbody>\n";
    if (include.empty()) {
        appendBuiltInActuators(params, xml);
    } else {
        xml += "  <include file=\"" + xmlEscaped(include) + "\"/>\n";
    }
    xml += "</mujoco>\n";
    return xml;
}

}  // namespace hal::host
