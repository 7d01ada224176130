// The airframe: mass, inertia and geometry from the URDF (config/airframe.urdf, the single
// source of truth), propulsion constants from config/propulsion.yaml.
#pragma once

#include <array>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "monoquad/common/params.h"

namespace monoquad {
namespace common {

class AirframeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Per-rotor propulsion model, thesis (3.16), (3.17).
struct Propulsion {
  double c_T = 0.0;                  // [N]
  double c_o = 0.0;                  // PWM offset, normalised
  double c_Q = 0.0;                  // [m] reaction torque per thrust
  double motor_time_constant = 0.0;  // [s]
  // [V] bus voltage the fit holds at: the ESC's command scales the voltage on the motor, so the
  // rotor sees delta * V_bus / nominal_voltage (docs/power.md).
  double nominal_voltage = 11.1;

  // T = c_T (delta - c_o)^2 for delta >= c_o, else 0. thesis (3.16)
  double thrust(double delta) const;
  // Inverse of thrust(): delta = sqrt(T / c_T) + c_o, thesis (3.37); T <= 0 gives c_o.
  double deltaForThrust(double thrust) const;
  double maxThrust() const { return thrust(1.0); }
};

struct Rotor {
  std::string link;        // URDF link name, rotor_1 .. rotor_4
  Eigen::Vector3d p_BR;    // hub position in base_link [m]
  int spin = 1;            // +1 counter-clockwise seen from above (omega along +z_S), -1 clockwise
};

struct Airframe {
  double mass = 0.0;                        // [kg]
  Eigen::Matrix3d J_S = Eigen::Matrix3d::Zero();  // inertia about the CoM, base_link axes [kg m^2]
  Eigen::Vector3d p_B_com = Eigen::Vector3d::Zero();  // centre of mass in base_link [m]
  std::array<Rotor, 4> rotors;
  double arm_length = 0.0;                  // mean hub distance from the CoM in the rotor plane [m]
  Eigen::Isometry3d T_S_imu = Eigen::Isometry3d::Identity();     // base_link <- imu
  Eigen::Isometry3d T_S_camera = Eigen::Isometry3d::Identity();  // base_link <- camera (optical)
  Propulsion propulsion;

  // Body moments from rotor thrusts, M = A T: rows roll, pitch, yaw. Built from the rotor
  // positions and spins; for the x layout it equals B C of thesis (3.22) to (3.24).
  Eigen::Matrix<double, 3, 4> momentMatrix() const;
  // [M; T_total] = mixer() T, thesis (3.35) with the 1/4 folded into the last row.
  Eigen::Matrix4d mixer() const;
  double weight(double g) const { return mass * g; }
};

// Parses the URDF text and the propulsion parameters; throws AirframeError naming what is
// missing or malformed.
Airframe parseAirframe(const std::string& urdf_xml, const ParamSource& propulsion);
// Reads both files; throws AirframeError (missing file, malformed XML, bad values).
Airframe loadAirframe(const std::string& urdf_path, const std::string& propulsion_yaml_path);

}  // namespace common
}  // namespace monoquad
