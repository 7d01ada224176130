#include <gtest/gtest.h>

#include <functional>

#include <cmath>
#include <fstream>
#include <sstream>

#include "monoquad/common/airframe.h"
#include "monoquad/common/constants.h"

using namespace monoquad::common;

namespace {
const std::string kUrdf = std::string(MONOQUAD_SOURCE_DIR) + "/config/airframe.urdf";
const std::string kProp = std::string(MONOQUAD_SOURCE_DIR) + "/config/propulsion.yaml";

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const AirframeError& e) {
    return e.what();
  }
  return "";
}
std::string readFile(const std::string& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
}  // namespace

TEST(Airframe, ReadsBackWhatTheUrdfSays) {
  const Airframe a = loadAirframe(kUrdf, kProp);
  EXPECT_DOUBLE_EQ(a.mass, 0.6);
  EXPECT_DOUBLE_EQ(a.J_S(0, 0), 1.5e-3);
  EXPECT_DOUBLE_EQ(a.J_S(1, 1), 1.7e-3);
  EXPECT_DOUBLE_EQ(a.J_S(2, 2), 2.6e-3);
  EXPECT_TRUE(a.rotors[0].p_BR.isApprox(Eigen::Vector3d(0.088388, 0.088388, 0.02)));
  EXPECT_TRUE(a.rotors[2].p_BR.isApprox(Eigen::Vector3d(-0.088388, -0.088388, 0.02)));
  // 250 mm motor to motor on the diagonal.
  EXPECT_NEAR((a.rotors[0].p_BR - a.rotors[2].p_BR).norm(), 0.25, 1e-4);
  EXPECT_NEAR(a.arm_length, 0.125, 1e-4);
  EXPECT_EQ(a.rotors[0].spin, -1);
  EXPECT_EQ(a.rotors[1].spin, 1);
  // Camera looks down: optical z is -z of base_link.
  EXPECT_TRUE((a.T_S_camera.linear() * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitZ(), 1e-9));
  EXPECT_TRUE((a.T_S_camera.linear() * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitX(), 1e-9));
  EXPECT_NEAR(a.T_S_camera.translation().z(), -0.03, 1e-12);
}

TEST(Airframe, ThrustToWeightAndHover) {
  const Airframe a = loadAirframe(kUrdf, kProp);
  const double tw = 4.0 * a.propulsion.maxThrust() / a.weight(kGravity);
  EXPECT_GT(tw, 3.3);
  EXPECT_GT(a.propulsion.maxThrust() / kGravity, 0.5);  // over 500 g per rotor
  const double hover = a.propulsion.deltaForThrust(a.weight(kGravity) / 4.0);
  EXPECT_NEAR(a.propulsion.thrust(hover), a.weight(kGravity) / 4.0, 1e-12);
  EXPECT_GT(hover, 0.4);
  EXPECT_LT(hover, 0.7);
}

TEST(Airframe, MomentMatrixIsThesisBC) {
  // thesis (3.22)-(3.24): M = B C T.
  const Airframe a = loadAirframe(kUrdf, kProp);
  Eigen::Matrix3d B = Eigen::Vector3d(std::sqrt(2.0) / 2 * a.arm_length, std::sqrt(2.0) / 2 * a.arm_length,
                                      a.propulsion.c_Q).asDiagonal();
  Eigen::Matrix<double, 3, 4> C;
  C << 1, -1, -1, 1, -1, -1, 1, 1, 1, -1, 1, -1;
  EXPECT_TRUE(a.momentMatrix().isApprox(B * C, 1e-5));
}

TEST(Airframe, MissingOrMalformedGivesClearError) {
  EXPECT_NE(errorOf([] { loadAirframe("/nonexistent.urdf", kProp); }).find("cannot read URDF file"), std::string::npos);
  EXPECT_NE(errorOf([] { loadAirframe(kUrdf, "/nonexistent.yaml"); }).find("cannot read parameter file"), std::string::npos);
  const auto prop = YamlParamSource::fromFile(kProp);
  EXPECT_NE(errorOf([&] { parseAirframe("<robot name='x'><link", prop); }).find("malformed URDF"), std::string::npos);
  std::string no_mass = readFile(kUrdf);
  no_mass.replace(no_mass.find("<mass value=\"0.6\"/>"), 20, "<mass value=\"-1\"/>");
  EXPECT_NE(errorOf([&] { parseAirframe(no_mass, prop); }).find("mass must be positive"), std::string::npos);
  std::string no_rotor = readFile(kUrdf);
  no_rotor.replace(no_rotor.find("rotor_4\"><visual>"), 7, "rotor_9");
  no_rotor.replace(no_rotor.find("<child link=\"rotor_4\"/>"), 23, "<child link=\"rotor_9\"/>");
  EXPECT_NE(errorOf([&] { parseAirframe(no_rotor, prop); }).find("no link 'rotor_4'"), std::string::npos);
  const auto bad = YamlParamSource::fromString("propulsion: {c_T: -1, c_o: 0, c_Q: 0.01, motor_time_constant: 0.02, rotor_spin: [1,1,1,1]}");
  EXPECT_NE(errorOf([&] { parseAirframe(readFile(kUrdf), bad); }).find("'propulsion/c_T'"), std::string::npos);
}
