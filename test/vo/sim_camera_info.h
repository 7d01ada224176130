// The CameraInfo that the simulator publishes for its camera model (the VO tests' and
// benchmarks' way to build the VO's camera from the simulator's).
#pragma once

#include "monoquad/sim/camera_model.h"
#include "monoquad/vo/camera.h"

namespace monoquad {
namespace vo {
namespace test {

inline CameraInfo toInfo(const sim::CameraModel& c) {
  CameraInfo info;
  info.width = c.width;
  info.height = c.height;
  info.K = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
  info.distortion_model = c.distortion_model;
  info.D = c.D;
  return info;
}

}  // namespace test
}  // namespace vo
}  // namespace monoquad
