// IMU samples, VO poses and VO status into the position fuser: any stream, its output stays
// finite and its covariances have a non-negative diagonal.
#include <Eigen/Geometry>

#include "fuzz_input.h"
#include "monoquad/fusion/position_fuser.h"

using monoquad::fuzz::FuzzInput;
using monoquad::fuzz::require;
namespace fusion = monoquad::fusion;

namespace {
constexpr int kMaxOps = 4000;

Eigen::Quaterniond quaternion(FuzzInput& in) {
  // Tag 3 (zero) on all four gives the zero quaternion; plain values are rarely unit, so a
  // flag normalises it (finite ones only) to reach the filter beyond the input checks.
  Eigen::Quaterniond q(in.number(-1, 1), in.number(-1, 1), in.number(-1, 1), in.number(-1, 1));
  if (in.flag() && q.coeffs().allFinite() && q.norm() > 1e-3) q.normalize();
  return q;
}

void check(const fusion::PositionFuser& fuser) {
  const fusion::FuserOutput out = fuser.output();
  if (out.valid) {
    require(out.p_ES.allFinite() && out.v_ES.allFinite() && out.a_ES.allFinite(), "fuser state finite");
    require(out.cov_p.allFinite() && out.cov_v.allFinite(), "fuser covariance finite");
    require(out.cov_p.diagonal().minCoeff() >= 0.0 && out.cov_v.diagonal().minCoeff() >= 0.0,
            "fuser covariance diagonal non-negative");
    require(out.q_ES.coeffs().allFinite() && out.gyro_S.allFinite(), "fuser orientation finite");
  }
  const fusion::FuserStatus st = fuser.status();
  require(std::isfinite(st.scale) && std::isfinite(st.scale_variance) && std::isfinite(st.position_std),
          "fuser status finite");
}
}  // namespace

// Ops: 0-4 an IMU sample, 5-6 a VO pose, 7 a VO status, 8 an IMU timeout, 9 a reset.
MONOQUAD_FUZZ_TARGET(fuser) {
  FuzzInput in(data, size);
  fusion::PositionFuser fuser;
  double t = 0.0;
  for (int op = 0; op < kMaxOps && !in.done(); ++op) {
    const int kind = in.u8() % 10;
    if (kind <= 4) {
      t += in.number(-0.01, 0.02);
      fusion::ImuSample imu;
      imu.t = t;
      imu.q_ES = quaternion(in);
      imu.gyro_S = Eigen::Vector3d(in.number(-5, 5), in.number(-5, 5), in.number(-5, 5));
      imu.accel_S = Eigen::Vector3d(in.number(-20, 20), in.number(-20, 20), in.number(-20, 20));
      fuser.addImu(imu);
    } else if (kind <= 6) {
      fusion::VoSample vo;
      vo.t = t - in.number(0, 0.3);
      vo.pbar_VS = Eigen::Vector3d(in.number(-5, 5), in.number(-5, 5), in.number(-5, 5));
      vo.q_VS = quaternion(in);
      vo.has_cov = in.flag();
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) vo.cov_VS(i, j) = i == j ? in.number(-1e-3, 1e-2) : in.number(-1e-3, 1e-3);
      }
      fuser.addVo(vo);
    } else if (kind == 7) {
      fuser.addVoStatus(t - in.number(0, 0.3), static_cast<fusion::VoStage>(in.u8() % 5), in.u8() % 4,
                        in.number(-1, 10));
    } else if (kind == 8) {
      fuser.reportImuTimeout(in.number(0, 2));
    } else {
      fuser.reset();
    }
    if (!std::isfinite(t)) t = 0.0;
    fuser.takeVoResetRequest();
    fuser.takeLogMessages();
    check(fuser);
  }
  return 0;
}
