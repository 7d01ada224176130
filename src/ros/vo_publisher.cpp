#include "monoquad/ros/vo_publisher.h"

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <monoquad/MapPoints.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <boost/make_shared.hpp>

#include "monoquad/ros/ros_conversions.h"

namespace monoquad {
namespace ros_nodes {

using namespace ros_conv;

VoPublisher::VoPublisher(ros::NodeHandle& nh, const std::string& vision_frame) : vision_frame_(vision_frame) {
  pose_pub_ = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("vo/pose", 10);
  status_pub_ = nh.advertise<monoquad::VoStatus>("vo/status", 10);
  map_pub_ = nh.advertise<monoquad::MapPoints>("vo/map", 2);
  points_pub_ = nh.advertise<sensor_msgs::PointCloud2>("vo/points", 2);
}

void VoPublisher::publishPose(double stamp, const Eigen::Isometry3d& T_VS,
                              const Eigen::Matrix<double, 6, 6>& covariance) {
  // Shared pointers: a subscriber in the same nodelet manager gets the message itself.
  geometry_msgs::PoseWithCovarianceStampedPtr msg(new geometry_msgs::PoseWithCovarianceStamped);
  geometry_msgs::PoseWithCovarianceStamped& pose = *msg;
  pose.header.stamp = ros::Time(stamp);
  pose.header.frame_id = vision_frame_;
  pose.pose.pose = toPoseMsg(T_VS.translation(), Eigen::Quaterniond(T_VS.linear()).normalized());
  setCovarianceBlock(pose.pose.covariance, covariance);
  pose_pub_.publish(msg);
}

void VoPublisher::publishMap(double stamp, const std::vector<MapPointOut>& points) {
  monoquad::MapPointsPtr map_msg(new monoquad::MapPoints);
  monoquad::MapPoints& map = *map_msg;
  map.header.stamp = ros::Time(stamp);
  map.header.frame_id = vision_frame_;
  map.points.resize(points.size());
  sensor_msgs::PointCloud2 cloud;
  cloud.header = map.header;
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  modifier.setPointCloud2FieldsByString(1, "xyz");
  modifier.resize(points.size());
  sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  for (std::size_t i = 0; i < points.size(); ++i, ++x, ++y, ++z) {
    const MapPointOut& p = points[i];
    monoquad::MapPoint& m = map.points[i];
    m.id = p.id;
    m.position = toPointMsg(p.p_V);
    setCovarianceBlock(m.covariance, p.cov_V);
    m.n_observations = p.n_observations;
    *x = static_cast<float>(p.p_V.x());
    *y = static_cast<float>(p.p_V.y());
    *z = static_cast<float>(p.p_V.z());
  }
  map_pub_.publish(map_msg);
  points_pub_.publish(cloud);
}

void VoPublisher::publishStatus(double stamp, monoquad::VoStatus status) {
  status.header.stamp = ros::Time(stamp);
  status.header.frame_id = vision_frame_;
  status_pub_.publish(boost::make_shared<monoquad::VoStatus>(std::move(status)));
}

}  // namespace ros_nodes
}  // namespace monoquad
