#pragma once

namespace monoquad {
namespace common {

constexpr double kGravity = 9.80665;  // standard gravity [m/s^2]; g_E = [0, 0, -kGravity]
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace common
}  // namespace monoquad
