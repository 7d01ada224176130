#include "monoquad/common/airframe.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

namespace monoquad {
namespace common {

double Propulsion::thrust(double delta) const {
  const double d = delta - c_o;
  return d > 0.0 ? c_T * d * d : 0.0;
}

double Propulsion::deltaForThrust(double thrust) const {
  return thrust > 0.0 ? std::sqrt(thrust / c_T) + c_o : c_o;
}

Eigen::Matrix<double, 3, 4> Airframe::momentMatrix() const {
  // Moment of rotor i about the CoM: r_i x (0, 0, T_i) = (y_i T_i, -x_i T_i), plus the yaw
  // reaction torque -spin_i c_Q T_i (the motor spins the rotor one way, the body the other).
  Eigen::Matrix<double, 3, 4> A;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d r = rotors[i].p_BR - p_B_com;
    A(0, i) = r.y();
    A(1, i) = -r.x();
    A(2, i) = -rotors[i].spin * propulsion.c_Q;
  }
  return A;
}

Eigen::Matrix4d Airframe::mixer() const {
  Eigen::Matrix4d m;
  m.topRows<3>() = momentMatrix();
  m.row(3).setOnes();
  return m;
}

namespace {

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  T.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y,
                                  pose.rotation.z).normalized().toRotationMatrix();
  return T;
}

// Pose of `link` in the root link, composed along the joint chain.
Eigen::Isometry3d poseInRoot(const urdf::ModelInterface& model, const std::string& link) {
  auto l = model.getLink(link);
  if (!l) throw AirframeError("URDF has no link '" + link + "'");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  while (l->parent_joint) {
    T = toIsometry(l->parent_joint->parent_to_joint_origin_transform) * T;
    l = model.getLink(l->parent_joint->parent_link_name);
  }
  return T;
}

}  // namespace

Airframe parseAirframe(const std::string& urdf_xml, const ParamSource& propulsion_source) {
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_xml);
  if (!model) throw AirframeError("malformed URDF: urdfdom could not parse it");
  auto base = model->getLink("base_link");
  if (!base) throw AirframeError("URDF has no link 'base_link'");
  if (!base->inertial) throw AirframeError("URDF link 'base_link' has no <inertial>");

  Airframe a;
  const auto& in = *base->inertial;
  a.mass = in.mass;
  if (!(a.mass > 0.0) || !std::isfinite(a.mass)) throw AirframeError("URDF base_link mass must be positive");
  a.J_S << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a.J_S);
  if (!a.J_S.allFinite() || eig.eigenvalues().minCoeff() <= 0.0) {
    throw AirframeError("URDF base_link inertia must be positive definite");
  }
  a.p_B_com = toIsometry(in.origin).translation();

  ParamReader reader(propulsion_source, "propulsion");
  try {
    a.propulsion.c_T = reader.requireDouble("c_T", Range::positive());
    a.propulsion.c_o = reader.requireDouble("c_o", Range{0.0, 1.0, false, true});
    a.propulsion.c_Q = reader.requireDouble("c_Q", Range::positive());
    a.propulsion.motor_time_constant = reader.requireDouble("motor_time_constant", Range::nonNegative());
    a.propulsion.nominal_voltage = reader.getDouble("nominal_voltage", a.propulsion.nominal_voltage, Range::positive());
    const auto spin = reader.requireDoubleList("rotor_spin", 4, Range::closed(-1.0, 1.0));
    double arm_sum = 0.0;
    for (int i = 0; i < 4; ++i) {
      Rotor& r = a.rotors[i];
      r.link = "rotor_" + std::to_string(i + 1);
      r.p_BR = poseInRoot(*model, r.link).translation();
      if (std::abs(spin[i]) != 1.0) throw ParamError("parameter 'propulsion/rotor_spin' entries must be -1 or 1");
      r.spin = static_cast<int>(spin[i]);
      arm_sum += (r.p_BR - a.p_B_com).head<2>().norm();
    }
    a.arm_length = arm_sum / 4.0;
  } catch (const ParamError& e) {
    throw AirframeError(std::string("propulsion parameters: ") + e.what());
  }
  if (std::abs(a.mixer().determinant()) < 1e-9) {
    throw AirframeError("rotor layout gives a singular mixer: check rotor positions and spins");
  }
  a.T_S_imu = poseInRoot(*model, "imu");
  a.T_S_camera = poseInRoot(*model, "camera");
  return a;
}

Airframe loadAirframe(const std::string& urdf_path, const std::string& propulsion_yaml_path) {
  std::ifstream file(urdf_path);
  if (!file) throw AirframeError("cannot read URDF file '" + urdf_path + "'");
  std::stringstream text;
  text << file.rdbuf();
  try {
    return parseAirframe(text.str(), YamlParamSource::fromFile(propulsion_yaml_path));
  } catch (const ParamError& e) {
    throw AirframeError(e.what());
  } catch (const AirframeError& e) {
    throw AirframeError(std::string(e.what()) + " (" + urdf_path + ")");
  }
}

}  // namespace common
}  // namespace monoquad
