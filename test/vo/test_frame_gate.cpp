// FrameGate: every bad input of issue 13 (no CameraInfo, NaN in CameraInfo, wrong encoding,
// wrong size, short data, time going backwards, repeated frames, no IMU orientation around it)
// is rejected with one first-of-kind flag and a count, and never becomes a frame; good input
// of every supported encoding becomes the same mono8 frame.
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "monoquad/vo/frame_gate.h"
#include "vo_test_util.h"

using namespace monoquad::vo;
using monoquad::vo::test::defaultSimCamera;
using monoquad::vo::test::toInfo;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

struct TestImage {
  std::vector<std::uint8_t> bytes;
  ImageView view;
};

// A gradient image of the info's size in `encoding` with `channels` bytes per pixel.
TestImage makeImage(const CameraInfo& info, double stamp, const std::string& encoding = "mono8", int channels = 1) {
  TestImage img;
  img.bytes.resize(static_cast<std::size_t>(info.width) * info.height * channels);
  for (int v = 0; v < info.height; ++v) {
    for (int u = 0; u < info.width; ++u) {
      for (int c = 0; c < channels; ++c) {
        img.bytes[(static_cast<std::size_t>(v) * info.width + u) * channels + c] = static_cast<std::uint8_t>((u + v) % 251);
      }
    }
  }
  img.view.stamp = stamp;
  img.view.width = info.width;
  img.view.height = info.height;
  img.view.encoding = encoding;
  img.view.step = static_cast<std::size_t>(info.width) * channels;
  img.view.data = img.bytes.data();
  img.view.size = img.bytes.size();
  return img;
}

class FrameGateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    info_ = toInfo(defaultSimCamera());
    ASSERT_FALSE(gate_.setCameraInfo(info_, 0.0));
    ASSERT_FALSE(gate_.addOrientation(0.0, Eigen::Quaterniond::Identity()));
  }
  // The image is rejected as `kind`, first time flagged, and counted.
  void expectRejected(const ImageView& view, const std::string& kind) {
    const auto before = gate_.rejects().total();
    const auto out = gate_.gate(view);
    ASSERT_TRUE(std::holds_alternative<Rejection>(out)) << kind;
    const auto& r = std::get<Rejection>(out);
    EXPECT_EQ(r.kind, kind);
    EXPECT_EQ(r.first, gate_.rejects().count(kind) == 1);
    EXPECT_EQ(gate_.rejects().total(), before + 1);
  }
  GatedFrame expectAccepted(const ImageView& view) {
    auto out = gate_.gate(view);
    EXPECT_TRUE(std::holds_alternative<GatedFrame>(out))
        << (std::holds_alternative<Rejection>(out) ? std::get<Rejection>(out).kind : "");
    return std::holds_alternative<GatedFrame>(out) ? std::get<GatedFrame>(out) : GatedFrame();
  }

  CameraInfo info_;
  FrameGate gate_;
};

TEST_F(FrameGateTest, NoCameraInfo) {
  FrameGate fresh;
  ASSERT_FALSE(fresh.addOrientation(0.0, Eigen::Quaterniond::Identity()));
  const auto out = fresh.gate(makeImage(info_, 0.01).view);
  ASSERT_TRUE(std::holds_alternative<Rejection>(out));
  EXPECT_EQ(std::get<Rejection>(out).kind, "image before any valid camera_info");
  EXPECT_TRUE(std::get<Rejection>(out).first);
}

TEST_F(FrameGateTest, InvalidCameraInfoKeepsTheCamera) {
  const auto camera = gate_.camera();
  CameraInfo nan_info = info_;
  nan_info.K[0] = kNan;
  const auto r1 = gate_.setCameraInfo(nan_info, 1.0);
  ASSERT_TRUE(r1);
  EXPECT_TRUE(r1->first);
  CameraInfo nan_d = info_;
  nan_d.D[1] = kNan;
  const auto r2 = gate_.setCameraInfo(nan_d, 1.1);
  ASSERT_TRUE(r2);
  EXPECT_FALSE(r2->first);  // same kind: counted, not logged again
  CameraInfo bad_model = info_;
  bad_model.distortion_model = "rational_polynomial";
  EXPECT_TRUE(gate_.setCameraInfo(bad_model, 1.2));
  CameraInfo zero_size = info_;
  zero_size.width = 0;
  EXPECT_TRUE(gate_.setCameraInfo(zero_size, 1.3));
  EXPECT_EQ(gate_.camera(), camera);
  EXPECT_EQ(gate_.rejects().total(), 4u);
  expectAccepted(makeImage(info_, 0.01).view);  // the old camera still serves
}

TEST_F(FrameGateTest, ChangedCameraInfoReplacesTheCamera) {
  const auto camera = gate_.camera();
  EXPECT_FALSE(gate_.setCameraInfo(info_, 1.0));
  EXPECT_EQ(gate_.camera(), camera);  // the same fields: the same camera (no new map)
  CameraInfo other = info_;
  other.K[0] *= 1.01;
  EXPECT_FALSE(gate_.setCameraInfo(other, 1.0));
  EXPECT_NE(gate_.camera(), camera);
}

TEST_F(FrameGateTest, WrongSizeEncodingAndShortData) {
  CameraInfo small = info_;
  small.width = 320;
  small.height = 240;
  expectRejected(makeImage(small, 0.01).view, "image size differs from camera_info");
  expectRejected(makeImage(info_, 0.02, "mono16", 2).view, "unsupported image encoding");
  expectRejected(makeImage(info_, 0.03, "yuv422", 2).view, "unsupported image encoding");
  TestImage shorter = makeImage(info_, 0.04);
  shorter.view.size -= 1;
  expectRejected(shorter.view, "image data shorter than its size");
  TestImage narrow_step = makeImage(info_, 0.05, "bgr8", 3);
  narrow_step.view.step = static_cast<std::size_t>(info_.width);  // mono8's step for bgr8 data
  expectRejected(narrow_step.view, "image data shorter than its size");
  TestImage null_data = makeImage(info_, 0.06);
  null_data.view.data = nullptr;
  expectRejected(null_data.view, "image data shorter than its size");
  ImageView nan_stamp = makeImage(info_, kNan).view;
  expectRejected(nan_stamp, "image stamp not finite");
  EXPECT_EQ(gate_.rejects().total(), 7u);
}

TEST_F(FrameGateTest, TimeBackwardsAndRepeatedFrames) {
  expectAccepted(makeImage(info_, 0.050).view);
  expectRejected(makeImage(info_, 0.050).view, "image repeated stamp");
  expectRejected(makeImage(info_, 0.025).view, "image time going backwards");
  expectAccepted(makeImage(info_, 0.075).view);
  // Far back: a replay or a restarted simulation. The orientations go with the old clock.
  EXPECT_FALSE(gate_.addOrientation(-5.0, Eigen::Quaterniond::Identity()));
  const GatedFrame restarted = expectAccepted(makeImage(info_, -4.99).view);
  EXPECT_TRUE(restarted.restart);
  EXPECT_EQ(gate_.rejects().total(), 2u);
}

TEST_F(FrameGateTest, OrientationChecks) {
  EXPECT_TRUE(gate_.addOrientation(0.01, Eigen::Quaterniond(kNan, 0, 0, 0)));
  EXPECT_TRUE(gate_.addOrientation(0.01, Eigen::Quaterniond(2, 0, 0, 0)));  // not unit
  EXPECT_TRUE(gate_.addOrientation(0.01, Eigen::Quaterniond::Identity(), false));  // marked by the filter
  EXPECT_TRUE(gate_.addOrientation(0.0, Eigen::Quaterniond::Identity()));  // repeated stamp
  EXPECT_TRUE(gate_.addOrientation(-0.5, Eigen::Quaterniond::Identity()));  // backwards
  EXPECT_EQ(gate_.rejects().total(), 5u);
  // Slerped between the samples around the stamp.
  const Eigen::Quaterniond q_later(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  ASSERT_FALSE(gate_.addOrientation(0.020, q_later));
  const auto mid = gate_.orientationAt(0.015);
  ASSERT_TRUE(std::holds_alternative<Eigen::Quaterniond>(mid));
  EXPECT_TRUE(std::get<Eigen::Quaterniond>(mid).isApprox(Eigen::Quaterniond(Eigen::AngleAxisd(0.225, Eigen::Vector3d::UnitZ())), 1e-12));
  const auto exact = gate_.orientationAt(0.020);
  ASSERT_TRUE(std::holds_alternative<Eigen::Quaterniond>(exact));
  EXPECT_TRUE(std::get<Eigen::Quaterniond>(exact).isApprox(q_later));
  // After the newest sample: the frame waits, until the camera is max_orientation_wait ahead.
  EXPECT_TRUE(std::holds_alternative<WaitForOrientation>(gate_.orientationAt(0.021)));
  EXPECT_FALSE(gate_.checkWait(0.021, 0.5));
  const auto gave_up = gate_.checkWait(0.021, 0.6);
  ASSERT_TRUE(gave_up);
  EXPECT_EQ(gave_up->kind, "image without an imu/data orientation after it");
  // A gap in the IMU stream around the frame.
  ASSERT_FALSE(gate_.addOrientation(0.3, q_later));
  const auto in_gap = gate_.orientationAt(0.2);
  ASSERT_TRUE(std::holds_alternative<Rejection>(in_gap));
  EXPECT_EQ(std::get<Rejection>(in_gap).kind, "image in an imu/data gap");
  // Before the first sample.
  FrameGate late_imu;
  ASSERT_FALSE(late_imu.addOrientation(1.0, Eigen::Quaterniond::Identity()));
  const auto early = late_imu.orientationAt(0.5);
  ASSERT_TRUE(std::holds_alternative<Rejection>(early));
  EXPECT_EQ(std::get<Rejection>(early).kind, "image before the first imu/data orientation");
  EXPECT_EQ(gate_.rejects().total(), 7u);
}

TEST_F(FrameGateTest, EveryEncodingGivesTheSameMono8) {
  const GatedFrame mono = expectAccepted(makeImage(info_, 0.01).view);
  ASSERT_EQ(mono.mono8.type(), CV_8UC1);
  ASSERT_EQ(mono.mono8.cols, info_.width);
  ASSERT_EQ(mono.mono8.rows, info_.height);
  double t = 0.02;
  for (const auto& [encoding, channels] : std::vector<std::pair<std::string, int>>{
           {"bgr8", 3}, {"rgb8", 3}, {"bgra8", 4}, {"rgba8", 4}}) {
    const GatedFrame f = expectAccepted(makeImage(info_, t, encoding, channels).view);
    ASSERT_EQ(f.mono8.type(), CV_8UC1) << encoding;
    EXPECT_EQ(cv::norm(f.mono8, mono.mono8, cv::NORM_INF), 0.0) << encoding;  // grey in, same grey out
    t += 0.01;
  }
  // A padded row (step > width) is read row by row.
  TestImage padded = makeImage(info_, t);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(info_.width + 16) * info_.height, 0);
  for (int v = 0; v < info_.height; ++v) {
    std::copy_n(&padded.bytes[static_cast<std::size_t>(v) * info_.width], info_.width, &bytes[v * (info_.width + 16)]);
  }
  padded.view.step = info_.width + 16;
  padded.view.data = bytes.data();
  padded.view.size = bytes.size();
  EXPECT_EQ(cv::norm(expectAccepted(padded.view).mono8, mono.mono8, cv::NORM_INF), 0.0);
  // The frame owns its pixels: the message may go away.
  const TestImage message = makeImage(info_, t + 0.01);
  EXPECT_NE(expectAccepted(message.view).mono8.data, message.bytes.data());
  EXPECT_EQ(gate_.rejects().total(), 0u);
}

}  // namespace
