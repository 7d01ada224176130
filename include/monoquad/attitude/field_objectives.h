// The equations of the thesis' orientation fusion (chapter 4.3), one function each, so every
// one can be checked against a unit test. Quaternions are common::Quat [w, x, y, z] = [q0..q3];
// q_ES rotates sensor (body) vectors into the earth frame E (z up), as everywhere in monoquad.
//
// Corrections of the thesis (derived and tested in test/attitude/test_field_objectives.cpp,
// listed in docs/attitude.md):
//  - (4.5)/(4.6)/(4.7): with g_E = [0, 0, -1] and a_S the accelerometer reading (specific
//    force, +1 g along z at rest), the thesis' objective is minimised upside down. The
//    reference field is what the accelerometer reads at rest, d_E = -g_E = [0, 0, 1]; the
//    objective and the Jacobian change sign.
//  - (4.9): the x-axis of V in E is R_ES R_VS^T e_x (q_ES (x) q_VS^* (x) x_E (x) q_VS (x) q_ES^*);
//    the thesis' order R_VS^T R_ES e_x is not a vector of E and mixes tilt into the heading error.
//  - (4.10): the projection is normalised by sqrt(x1^2 + x2^2), not by x1^2 + x2^2.
#pragma once

#include <Eigen/Core>

#include "monoquad/common/rotation.h"

namespace monoquad {
namespace attitude {

using common::Quat;
using Matrix34 = Eigen::Matrix<double, 3, 4>;

// qdot = 1/2 q_ES (x) [0, omega_S]. thesis (4.1)
Quat gyroDerivative(const Quat& q_ES, const Eigen::Vector3d& omega_S);

// Gravity-field objective f_g = q_ES^* (x) d_E (x) q_ES - a_S with d_E = [0, 0, 1] (sign
// corrected) and a_S the normalised accelerometer reading. thesis (4.5), (4.6)
Eigen::Vector3d gravityObjective(const Quat& q_ES, const Eigen::Vector3d& a_S);
// d f_g / d q. thesis (4.7), sign corrected with (4.6)
Matrix34 gravityJacobian(const Quat& q_ES);

// x-axis of the vision frame V expressed in E, from the filter's q_ES and the vision
// orientation q_ES_vision (= q_EV (x) q_VS, V aligned to E). thesis (4.9), order corrected
Eigen::Vector3d visionAxis_E(const Quat& q_ES, const Quat& q_ES_vision);
// Unit projection of x_V onto the x_E-y_E plane; returns false when x_V is (nearly)
// vertical and has no heading. thesis (4.10), normalisation corrected
bool projectToHorizontal(const Eigen::Vector3d& x_V, Eigen::Vector3d& proj_E);
// The vision field in S: x_VS = q_ES^* (x) proj[x_V] (x) q_ES. thesis (4.11)
Eigen::Vector3d visionField_S(const Quat& q_ES, const Eigen::Vector3d& proj_E);
// Vision-field objective f_V = q_ES^* (x) x_E (x) q_ES - x_VS. thesis (4.8), (4.12)
Eigen::Vector3d visionObjective(const Quat& q_ES, const Eigen::Vector3d& x_VS);
// d f_V / d q. thesis (4.13)
Matrix34 visionJacobian(const Quat& q_ES);

// Error direction Delta f = J^T f. thesis (4.4)
inline Quat errorDirection(const Matrix34& J, const Eigen::Vector3d& f) { return J.transpose() * f; }

// The part of a quaternion-space gradient tangent to the unit sphere at q: the radial part
// only changes |q| (removed by normalisation) but, near 180 deg of error, dominates |grad| and
// would shrink the normalised step (4.16) to a crawl.
Quat tangentialPart(const Quat& q, const Quat& grad);

// Normalised error direction grad / |grad|, thesis (4.16), for errors above `knee` [rad];
// below it grad / |grad at knee|, proportional to the error (|J^T f| = 4 sin(angle / 2) for a
// single field), so a small error is corrected in proportion instead of bang-bang.
Quat saturatedDirection(const Quat& grad, double knee);

// Angular error in S of a quaternion-rate error: omega_eps = 2 q_ES^* (x) qdot_eps (vector
// part; the scalar part is the radial component, removed by normalisation). thesis (4.21)
Eigen::Vector3d angularError_S(const Quat& q_ES, const Quat& qdot_eps);

// Quaternion of a rotation by `angle` [rad] about the earth z axis (gravity): the only
// rotation the vision field may apply.
Quat headingRotation(double angle);

}  // namespace attitude
}  // namespace monoquad
