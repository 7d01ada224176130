// accel_calibration: estimates the accelerometer's bias and per-axis scale from static poses
// (attitude::calibrateAccelerometer, docs/user_guide.md "Calibration"). The user holds the IMU
// still in each pose (each axis up, then down); the node takes a pose once the gyro and the
// accelerometer have been quiet for ~hold_time, prints what is still missing, and after ~poses
// poses prints the calibration and writes it as YAML to ~output.
//   in: imu/data_raw (sensor_msgs/Imu: angular_velocity [rad/s], linear_acceleration [m/s^2])
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <utility>

#include <ros/ros.h>
#include <sensor_msgs/Imu.h>

#include "monoquad/attitude/accel_calibration.h"
#include "monoquad/ros/ros_params.h"

namespace monoquad {
namespace ros_nodes {
namespace {

using attitude::StillnessDetector;

std::string vec(const Eigen::Vector3d& v, int precision) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}

std::string yaml(const attitude::AccelCalibration& c, std::size_t poses, bool misalignment) {
  const Eigen::Matrix3d& K = c.model.inverse_scale;
  std::ostringstream s;
  s << std::setprecision(9);
  s << "# accelerometer calibration (rosrun monoquad accel_calibration): " << poses << " static poses, rms residual "
    << c.rms_residual << " m/s^2, largest " << c.max_residual << " m/s^2\n"
    << "# corrected specific force a = inverse_scale (f - bias); f = scale_matrix a + bias\n"
    << "accel_calibration:\n"
    << "  bias: [" << c.model.bias.x() << ", " << c.model.bias.y() << ", " << c.model.bias.z() << "]  # [m/s^2]\n"
    << "  scale: [" << c.model.scale().x() << ", " << c.model.scale().y() << ", " << c.model.scale().z() << "]\n"
    << "  misalignment: " << (misalignment ? "true" : "false") << "\n"
    << "  inverse_scale: [";
  for (int i = 0; i < 9; ++i) s << (i ? ", " : "") << K(i / 3, i % 3);
  s << "]  # row-major, lower triangular\n"
    << "  rms_residual: " << c.rms_residual << "  # [m/s^2]\n";
  return s.str();
}

class AccelCalibrationNode {
 public:
  AccelCalibrationNode(ros::NodeHandle& nh, const attitude::AccelCalibrationSettings& settings,
                       const attitude::StillnessSettings& stillness, int poses, std::string output)
      : settings_(settings), detector_(stillness), poses_wanted_(poses), output_(std::move(output)) {
    sub_ = nh.subscribe("imu/data_raw", 2000, &AccelCalibrationNode::imu, this);
    ROS_INFO("accel_calibration: hold the IMU still in %d poses (each axis up, then down; %.1f s each), "
             "reading %s", poses_wanted_, stillness.hold_time, sub_.getTopic().c_str());
  }

 private:
  void imu(const sensor_msgs::Imu& m) {
    if (done_) return;
    const Eigen::Vector3d w(m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z);
    const Eigen::Vector3d f(m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z);
    switch (detector_.add(m.header.stamp.toSec(), w, f)) {
      case StillnessDetector::Event::kPoseTaken: {
        const auto& p = detector_.poses().back();
        const std::string missing =
            attitude::missingGravityDirections(means(), settings_.min_axis_fraction * settings_.gravity);
        ROS_INFO("accel_calibration: pose %zu taken: mean f %s m/s^2 (|f| %.4f, variance %.2g, %d samples)%s%s",
                 detector_.poses().size(), vec(p.mean_specific_force, 4).c_str(), p.mean_specific_force.norm(),
                 p.accel_variance, p.samples, missing.empty() ? "" : "; still to point up: ", missing.c_str());
        if (static_cast<int>(detector_.poses().size()) >= poses_wanted_) solve();
        break;
      }
      case StillnessDetector::Event::kSamePose:
        ROS_WARN("accel_calibration: still again in pose %d's orientation: turn to a new one",
                 detector_.samePoseIndex() + 1);
        break;
      default:
        break;
    }
  }

  std::vector<Eigen::Vector3d> means() const {
    std::vector<Eigen::Vector3d> f;
    for (const auto& p : detector_.poses()) f.push_back(p.mean_specific_force);
    return f;
  }

  void solve() {
    const std::vector<Eigen::Vector3d> f = means();
    const auto result = attitude::calibrateAccelerometer(f, settings_);
    if (!result.calibration) {
      ROS_WARN("%s (waiting for more poses)", result.error.c_str());
      return;
    }
    done_ = true;
    const attitude::AccelCalibration& c = *result.calibration;
    const std::string text = yaml(c, f.size(), settings_.misalignment);
    std::printf("\naccelerometer bias %s m/s^2, scale %s, rms residual %.4f m/s^2 (largest %.4f), %d iterations\n\n%s\n",
                vec(c.model.bias, 4).c_str(), vec(c.model.scale(), 5).c_str(), c.rms_residual, c.max_residual,
                c.iterations, text.c_str());
    std::fflush(stdout);
    if (!output_.empty()) {
      std::ofstream out(output_);
      out << text;
      if (out) {
        ROS_INFO("accel_calibration: written to %s", output_.c_str());
      } else {
        ROS_ERROR("accel_calibration: could not write %s", output_.c_str());
      }
    }
    ros::shutdown();
  }

  attitude::AccelCalibrationSettings settings_;
  StillnessDetector detector_;
  int poses_wanted_;
  std::string output_;
  ros::Subscriber sub_;
  bool done_ = false;
};

int body() {
  ros::NodeHandle nh, pnh("~");
  RosParamSource source(pnh);
  common::ParamReader reader(source);
  attitude::AccelCalibrationSettings settings;
  settings.misalignment = reader.getBool("misalignment", false);
  settings.gravity = reader.getDouble("gravity", settings.gravity, common::Range::positive());
  settings.min_axis_fraction = reader.getDouble("min_axis_fraction", settings.min_axis_fraction, common::Range::closed(0.1, 0.95));
  attitude::StillnessSettings stillness;
  stillness.max_gyro_norm = reader.getDouble("max_gyro_norm", stillness.max_gyro_norm, common::Range::positive());
  stillness.max_accel_variance =
      reader.getDouble("max_accel_variance", stillness.max_accel_variance, common::Range::positive());
  stillness.hold_time = reader.getDouble("hold_time", stillness.hold_time, common::Range::positive());
  stillness.min_pose_angle = reader.getDouble("min_pose_angle", stillness.min_pose_angle, common::Range::closed(0.0, 3.0));
  const int poses = reader.getInt("poses", attitude::accelParameterCount(settings.misalignment),
                                  common::Range::closed(attitude::accelParameterCount(settings.misalignment), 100));
  const std::string output = reader.getString("output", "accel_calibration.yaml");
  printParams(reader);
  AccelCalibrationNode node(nh, settings, stillness, poses, output);
  ros::spin();
  return 0;
}

}  // namespace
}  // namespace ros_nodes
}  // namespace monoquad

int main(int argc, char** argv) {
  return monoquad::ros_nodes::runNode("accel_calibration", argc, argv, monoquad::ros_nodes::body);
}
