// Random vectors drawn in a fixed order. C++ leaves the order in which function arguments are
// evaluated unspecified: Eigen::Vector3d(d(rng), d(rng), d(rng)) draws z first with GCC on
// x86-64 and x first on arm64, so one seed gave two different runs. These draw the components
// last to first, the order the x86-64 builds used, so the figures measured there stay.
#pragma once

#include <Eigen/Core>

namespace monoquad {
namespace common {

template <int N, class Distribution, class Rng>
Eigen::Matrix<double, N, 1> randomVector(Distribution& distribution, Rng& rng) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = N - 1; i >= 0; --i) v(i) = distribution(rng);
  return v;
}

template <class Distribution, class Rng>
Eigen::Vector3d randomVector3(Distribution& distribution, Rng& rng) {
  return randomVector<3>(distribution, rng);
}

}  // namespace common
}  // namespace monoquad
