// Shared fixtures of the camera renderer tests: a distortion-free pinhole and settings without
// noise, vignetting or blur (the image is the radiance).
#pragma once

#include "monoquad/sim/camera_model.h"
#include "monoquad/sim/camera_renderer.h"

namespace monoquad {
namespace sim {
namespace testing {

inline CameraModel pinhole(int w, int h, double f) {
  CameraModel c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = f;
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  c.distortion_model = "plumb_bob";
  c.D = {0, 0, 0, 0, 0};
  c.validate();
  return c;
}

inline RenderSettings cleanSettings() {
  RenderSettings s;
  s.read_noise = 0;
  s.shot_noise = 0;
  s.vignetting_exponent = 0;
  s.subframes = 1;
  return s;
}

}  // namespace testing
}  // namespace sim
}  // namespace monoquad
