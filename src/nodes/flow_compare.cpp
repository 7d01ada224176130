// flow_compare BAG [OUT.yaml]: the optical-flow velocity side by side on recorded data
// (docs/flow.md "Side by side on a recorded flight"). From a bag recorded with flow:=true
// (record.launch: flow_camera/image_raw + camera_info, imu/data, range, vo/pose, fusion/state,
// odom, ground_truth/odom) it runs, on the same frames with the same gyro and range:
//   - monoquad's flow processing (flow::OpticalFlow, config/flow.yaml: exact derotation);
//   - the PX4Flow-style reference (thesis 3.5.4: the same measured mean flow, first-order gyro
//     compensation at the image centre, flow::px4flowCameraVelocity);
// and compares their horizontal body velocity, the VO's (differenced vo/pose, metric by the
// fuser's converged scale, into S by the VO's own orientation; over 25 ms and 100 ms) and the
// fuser's (odom: with the flow fused) with the
// ground truth's. Prints a table; OUT.yaml gets the figures. Topics are matched by their
// relative names, so a namespaced stack's bag works as well.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Range.h>

#include "monoquad/FusionState.h"
#include "monoquad/common/airframe.h"
#include "monoquad/common/params.h"
#include "monoquad/flow/optical_flow.h"
#include "monoquad/flow/px4flow_reference.h"
#include "monoquad/ros/ros_conversions.h"
#include "monoquad/ros/ros_params.h"

namespace {

using namespace monoquad;
using ros_conv::toEigen;

// A topic recorded as "/ns/flow_camera/image_raw" or "/flow_camera/image_raw" is "flow_camera/image_raw".
bool isTopic(const std::string& recorded, const std::string& relative) {
  return recorded.size() >= relative.size() + 1 &&
         recorded.compare(recorded.size() - relative.size(), relative.size(), relative) == 0 &&
         recorded[recorded.size() - relative.size() - 1] == '/';
}

struct Stamped3 {
  double t;
  Eigen::Vector3d v;
};

struct VoPose {
  double t;
  Eigen::Vector3d p_V;
  Eigen::Quaterniond q_VS;
};

struct ScaleSample {
  double t;
  bool usable;  // HEALTHY with a converged scale, not bridging on flow
  double scale;
  std::uint32_t origin_resets;
};

// Linear interpolation of a sorted series at t; none outside it or across a gap > max_gap.
std::optional<Eigen::Vector3d> interpolate(const std::vector<Stamped3>& s, double t, double max_gap) {
  const auto it = std::lower_bound(s.begin(), s.end(), t, [](const Stamped3& a, double x) { return a.t < x; });
  if (it == s.end() || it == s.begin()) {
    if (it != s.end() && std::abs(it->t - t) < 1e-9) return it->v;
    return std::nullopt;
  }
  const Stamped3& b = *it;
  const Stamped3& a = *(it - 1);
  if (b.t - a.t > max_gap) return std::nullopt;
  const double w = (t - a.t) / (b.t - a.t);
  return Eigen::Vector3d((1.0 - w) * a.v + w * b.v);
}

// Horizontal (body x, y) velocity errors of one method.
struct ErrorStats {
  std::vector<double> e;  // [m/s] |v_xy - v_true_xy|
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  void add(const Eigen::Vector2d& err) {
    e.push_back(err.norm());
    sum += err;
  }
  double mean() const { return e.empty() ? 0.0 : std::accumulate(e.begin(), e.end(), 0.0) / e.size(); }
  double rms() const {
    double s = 0.0;
    for (double x : e) s += x * x;
    return e.empty() ? 0.0 : std::sqrt(s / e.size());
  }
  double percentile(double q) const {
    if (e.empty()) return 0.0;
    std::vector<double> c = e;
    const std::size_t k = std::min(c.size() - 1, static_cast<std::size_t>(q * c.size()));
    std::nth_element(c.begin(), c.begin() + k, c.end());
    return c[k];
  }
  double max() const { return e.empty() ? 0.0 : *std::max_element(e.begin(), e.end()); }
  Eigen::Vector2d bias() const { return e.empty() ? Eigen::Vector2d::Zero() : Eigen::Vector2d(sum / e.size()); }
};

int run(const std::string& bag_path, const std::string& out_path) {
  std::vector<sensor_msgs::Image::ConstPtr> frames;
  std::optional<sensor_msgs::CameraInfo> info;
  std::vector<Stamped3> gyro, truth_v_S, odom_v_S;
  std::vector<std::pair<double, double>> ranges;
  std::vector<VoPose> vo;
  std::vector<ScaleSample> scales;
  rosbag::Bag bag;
  bag.open(bag_path, rosbag::bagmode::Read);
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    const std::string& topic = m.getTopic();
    if (isTopic(topic, "flow_camera/image_raw")) {
      if (auto img = m.instantiate<sensor_msgs::Image>()) frames.push_back(img);
    } else if (isTopic(topic, "flow_camera/camera_info")) {
      if (!info) {
        if (auto ci = m.instantiate<sensor_msgs::CameraInfo>()) info = *ci;
      }
    } else if (isTopic(topic, "imu/data")) {
      auto imu = m.instantiate<sensor_msgs::Imu>();
      if (imu && imu->angular_velocity_covariance[0] >= 0.0) {
        gyro.push_back({imu->header.stamp.toSec(), toEigen(imu->angular_velocity)});
      }
    } else if (isTopic(topic, "range")) {
      auto r = m.instantiate<sensor_msgs::Range>();
      if (r && std::isfinite(r->range)) ranges.emplace_back(r->header.stamp.toSec(), r->range);
    } else if (isTopic(topic, "ground_truth/odom")) {
      if (auto o = m.instantiate<nav_msgs::Odometry>()) truth_v_S.push_back({o->header.stamp.toSec(), toEigen(o->twist.twist.linear)});
    } else if (isTopic(topic, "odom") && !isTopic(topic, "ground_truth/odom")) {
      if (auto o = m.instantiate<nav_msgs::Odometry>()) odom_v_S.push_back({o->header.stamp.toSec(), toEigen(o->twist.twist.linear)});
    } else if (isTopic(topic, "vo/pose")) {
      if (auto p = m.instantiate<geometry_msgs::PoseWithCovarianceStamped>()) {
        const auto& q = p->pose.pose.orientation;
        vo.push_back({p->header.stamp.toSec(), toEigen(p->pose.pose.position), Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized()});
      }
    } else if (isTopic(topic, "fusion/state")) {
      if (auto s = m.instantiate<monoquad::FusionState>()) {
        const bool usable = s->phase == monoquad::FusionState::PHASE_HEALTHY && s->scale_converged && !s->flow_bridging;
        scales.push_back({s->header.stamp.toSec(), usable, s->scale, s->origin_reset_count});
      }
    }
  }
  bag.close();
  const auto by_t = [](const auto& a, const auto& b) { return a.t < b.t; };
  std::sort(gyro.begin(), gyro.end(), by_t);
  std::sort(truth_v_S.begin(), truth_v_S.end(), by_t);
  std::sort(odom_v_S.begin(), odom_v_S.end(), by_t);
  std::sort(vo.begin(), vo.end(), by_t);
  std::sort(scales.begin(), scales.end(), by_t);
  std::sort(ranges.begin(), ranges.end());
  std::sort(frames.begin(), frames.end(),
            [](const auto& a, const auto& b) { return a->header.stamp < b->header.stamp; });
  if (frames.empty() || !info || gyro.empty() || truth_v_S.empty()) {
    std::cerr << "flow_compare: " << bag_path << " lacks flow_camera/image_raw, flow_camera/camera_info, imu/data or "
              << "ground_truth/odom (record with flow:=true)" << std::endl;
    return 1;
  }

  // The flow node's parameters and camera mounting, as the node reads them.
  common::YamlParamSource yaml = common::YamlParamSource::fromFile(ros_nodes::packageFile("config/flow.yaml"));
  common::ParamReader reader(yaml);
  flow::FlowParams params = flow::FlowParams::fromParams(reader);
  const double max_range_age = reader.getDouble("max_range_age", 0.2, common::Range::positive());
  const Eigen::Isometry3d T_S_camera = common::loadAirframe(ros_nodes::packageFile("config/airframe.urdf"),
                                                            ros_nodes::packageFile("config/propulsion.yaml"))
                                           .T_S_camera;
  params.R_SC = T_S_camera.linear();
  params.p_SC = T_S_camera.translation();
  params.camera = flow::Intrinsics{info->K[0], info->K[4], info->K[2], info->K[5], static_cast<int>(info->width),
                                   static_cast<int>(info->height)};
  flow::OpticalFlow of(params);

  constexpr double kTruthGap = 0.01;  // [s] ground truth comes at 400 Hz
  ErrorStats flow_err, px4_err, vo_err, vo4_err, odom_err;
  std::optional<double> last_t;
  int frames_used = 0, no_velocity = 0;
  for (const auto& img : frames) {
    const double t = img->header.stamp.toSec();
    if (img->encoding != "mono8" || img->step != img->width) continue;
    // The node's inputs: the mean gyro over the frame interval, the newest range before the frame.
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    int n = 0;
    for (const auto& g : gyro) {
      if (last_t && g.t > *last_t && g.t <= t) {
        w += g.v;
        ++n;
      }
    }
    if (n > 0) w /= n;
    std::optional<double> range;
    for (auto it = ranges.rbegin(); it != ranges.rend(); ++it) {
      if (it->first < t - 1e-6) {
        if (t - it->first <= max_range_age) range = it->second;
        break;
      }
    }
    const cv::Mat image(img->height, img->width, CV_8UC1, const_cast<std::uint8_t*>(img->data.data()), img->step);
    const flow::FlowResult r = of.update(image, t, w, range);
    if (r.status != flow::FlowStatus::BadInput) last_t = t;
    ++frames_used;
    if (!r.v_S || !range) {
      ++no_velocity;
      continue;
    }
    const std::optional<Eigen::Vector3d> truth = interpolate(truth_v_S, t - 0.5 * r.dt, kTruthGap);
    if (!truth) continue;
    flow_err.add(r.v_S->head<2>() - truth->head<2>());
    const Eigen::Vector2d v_C =
        flow::px4flowCameraVelocity(r.flow_px, params.R_SC.transpose() * w, r.dt, params.camera.fx, *range);
    const Eigen::Vector3d v_S_px4 = params.R_SC * Eigen::Vector3d(v_C.x(), v_C.y(), 0.0);
    px4_err.add(v_S_px4.head<2>() - truth->head<2>());
  }

  // The VO's velocity: poses `step` frames apart in one map (1: consecutive, 25 ms at 40 Hz;
  // 4: 100 ms, less noise, more lag), metric by the fuser's converged scale.
  const auto scaleAt = [&scales](double t) {
    return std::lower_bound(scales.begin(), scales.end(), t, [](const ScaleSample& s, double x) { return s.t < x; });
  };
  const auto voVelocity = [&](std::size_t step, ErrorStats& err) {
    for (std::size_t i = step; i < vo.size(); ++i) {
      const VoPose& a = vo[i - step];
      const VoPose& b = vo[i];
      const double dt = b.t - a.t;
      if (dt <= 0.0 || dt > 0.04 * step) continue;  // a gap: a blackout or dropped frames
      const auto sa = scaleAt(a.t);
      const auto sb = scaleAt(b.t);
      if (sa == scales.end() || sb == scales.end() || !sa->usable || !sb->usable || sa->origin_resets != sb->origin_resets) {
        continue;
      }
      const std::optional<Eigen::Vector3d> truth = interpolate(truth_v_S, 0.5 * (a.t + b.t), kTruthGap);
      if (!truth) continue;
      const Eigen::Quaterniond q_mid = a.q_VS.slerp(0.5, b.q_VS);
      const Eigen::Vector3d v_S = q_mid.conjugate() * ((b.p_V - a.p_V) / dt) / sb->scale;
      err.add(v_S.head<2>() - truth->head<2>());
    }
  };
  voVelocity(1, vo_err);
  voVelocity(4, vo4_err);
  for (const auto& o : odom_v_S) {
    if (const auto truth = interpolate(truth_v_S, o.t, kTruthGap)) odom_err.add(o.v.head<2>() - truth->head<2>());
  }

  const std::vector<std::pair<std::string, const ErrorStats*>> rows = {
      {"flow (monoquad)", &flow_err}, {"flow (PX4Flow-style)", &px4_err}, {"VO (25 ms difference)", &vo_err},
      {"VO (100 ms difference)", &vo4_err},
      {"fuser (odom)", &odom_err}};
  std::printf("flow_compare %s: %d flow frames, %d without a velocity (quality, range)\n", bag_path.c_str(),
              frames_used, no_velocity);
  std::printf("horizontal body velocity error against the ground truth [m/s]\n");
  std::printf("%-22s %7s %8s %8s %8s %8s %9s %9s\n", "method", "n", "mean", "rms", "p95", "max", "bias_x", "bias_y");
  for (const auto& [name, s] : rows) {
    std::printf("%-22s %7zu %8.4f %8.4f %8.4f %8.4f %9.4f %9.4f\n", name.c_str(), s->e.size(), s->mean(), s->rms(),
                s->percentile(0.95), s->max(), s->bias().x(), s->bias().y());
  }
  if (!out_path.empty()) {
    std::ofstream out(out_path);
    out << "bag: " << bag_path << "\nflow_frames: " << frames_used << "\nframes_without_velocity: " << no_velocity << "\n";
    const char* keys[] = {"flow", "px4flow", "vo_25ms", "vo_100ms", "fuser"};
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const ErrorStats& s = *rows[i].second;
      out << keys[i] << ": {n: " << s.e.size() << ", mean: " << s.mean() << ", rms: " << s.rms()
          << ", p95: " << s.percentile(0.95) << ", max: " << s.max() << ", bias_x: " << s.bias().x()
          << ", bias_y: " << s.bias().y() << "}\n";
    }
    if (!out) {
      std::cerr << "flow_compare: cannot write " << out_path << std::endl;
      return 1;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::cerr << "usage: flow_compare BAG [OUT.yaml]  (a bag recorded with sim_flight.launch flow:=true bag:=...)" << std::endl;
    return 2;
  }
  try {
    return run(argv[1], argc == 3 ? argv[2] : "");
  } catch (const std::exception& e) {
    std::cerr << "flow_compare: " << e.what() << std::endl;
    return 1;
  }
}
