// Setpoint scripts of the mission node (config/missions/<scenario>.yaml): a timed sequence
// relative to the hold point where the controller took over, with smooth position, velocity
// and acceleration for the controller's feed-forward.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "monoquad/common/params.h"
#include "monoquad/control/position_controller.h"

namespace monoquad {
namespace control {

// Rest-to-rest motion over a length L at cruise speed V with raised-cosine speed ramps of
// `ramp_time` (continuous acceleration, bounded jerk): duration L/V + ramp_time.
struct SmoothProfile {
  double length = 0.0, speed = 1.0, ramp_time = 1.0;
  SmoothProfile() = default;
  SmoothProfile(double length, double speed, double ramp_time);
  double duration() const;
  // Distance s, speed ds/dt, acceleration d2s/dt2 at time tau since the start.
  void sample(double tau, double& s, double& v, double& a) const;
};

class SetpointScript {
 public:
  // Reads mission/... parameters (see config/missions/*.yaml); throws common::ParamError.
  static SetpointScript load(common::ParamReader& reader);

  // Setpoint at script time t >= 0, relative to the hold point (p = 0, heading 0 at t = 0).
  PositionSetpoint at(double t) const;
  double duration() const { return duration_; }
  const std::string& name() const { return name_; }
  double startDelay() const { return start_delay_; }

  struct Segment {
    Eigen::Vector3d start = Eigen::Vector3d::Zero();
    Eigen::Vector3d unit = Eigen::Vector3d::UnitX();
    SmoothProfile profile;
    double t_start = 0.0;
  };
  // Waypoints [x, y, z, dwell] relative to the hold point; a zero dwell blends the corner
  // with the next segment when `blend` (the next segment starts during this one's ramp-down).
  void setWaypoints(const std::vector<Eigen::Vector4d>& waypoints, double speed, double ramp_time,
                    bool blend);
  // A closed curve flown from the last waypoint after the waypoints, its phase theta running
  // `laps` x 2 pi at 2 pi / period with smooth ramps (rest to rest):
  //   kFigure8 (lemniscate of Gerono): x = A_x sin(theta), y = A_y sin(theta) cos(theta);
  //   kCircle: x = A_x (cos(theta) - 1), y = A_y sin(theta) (radius A_x = A_y, counter-clockwise).
  enum class Pattern { kNone, kFigure8, kCircle };
  void setPattern(Pattern pattern, double amplitude_x, double amplitude_y, double period, double laps,
                  double ramp_time);
  void setEndHold(double seconds) { end_hold_ = seconds; updateDuration(); }

 private:
  void updateDuration();

  std::string name_ = "hold";
  double start_delay_ = 0.0;
  std::vector<Segment> segments_;
  double waypoints_end_ = 0.0;
  Eigen::Vector3d last_point_ = Eigen::Vector3d::Zero();
  Pattern pattern_ = Pattern::kNone;
  double pattern_ax_ = 0.0, pattern_ay_ = 0.0;
  SmoothProfile pattern_phase_;
  double end_hold_ = 0.0;
  double duration_ = 0.0;
};

}  // namespace control
}  // namespace monoquad
