// bench_attitude_replay: accuracy of the attitude filter on recorded or synthetic data, with a
// plain gyro integration from the true initial attitude as the same-run baseline.
//
//   bench_attitude_replay [--params file.yaml]                 synthetic figure8 + handheld
//   bench_attitude_replay --write-dataset out.csv [--trajectory figure8|handheld]
//                         [--duration 120] [--bias-deg 0] [--seed 1]
//   bench_attitude_replay --csv-in data.csv --csv-out estimate.csv [--params file.yaml]
//
// Dataset CSV (one row per IMU sample): t, gx, gy, gz [rad/s], ax, ay, az [m/s^2], true
// qw, qx, qy, qz (q_ES), vo (1 when a VO orientation arrived before this sample), vo_t (its
// image stamp), vo_qw, vo_qx, vo_qy, vo_qz (q_VS). Estimate CSV: t, qw, qx, qy, qz, bx, by, bz,
// aligned (1 once V -> E is learnt: scripts/compare_attitude.py aligns the references there).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "../attitude/imu_simulation.h"
#include "monoquad/attitude/attitude_filter.h"
#include "monoquad/attitude/field_objectives.h"
#include "monoquad/common/params.h"

using namespace monoquad;
using namespace monoquad::attitude;
using namespace monoquad::attitude::testing;
using common::kRadToDeg;

namespace {

struct Row {
  ImuSample imu;
  bool vo = false;
  VoSample vision{};
};

std::vector<Row> merge(const std::vector<ImuSample>& imu, const std::vector<VoSample>& vo) {
  std::vector<Row> rows;
  std::size_t j = 0;
  for (const ImuSample& s : imu) {
    Row r{s};
    // At most one VO sample per IMU row; VO runs 10 times slower.
    if (j < vo.size() && vo[j].t_arrival <= s.t) {
      r.vo = true;
      r.vision = vo[j++];
    }
    rows.push_back(r);
  }
  return rows;
}

std::vector<Row> readCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::vector<Row> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == 't') continue;  // header
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    Row r;
    double vo = 0.0;
    ss >> r.imu.t >> r.imu.gyro_S[0] >> r.imu.gyro_S[1] >> r.imu.gyro_S[2] >> r.imu.accel_S[0] >>
        r.imu.accel_S[1] >> r.imu.accel_S[2] >> r.imu.q_ES_true[0] >> r.imu.q_ES_true[1] >>
        r.imu.q_ES_true[2] >> r.imu.q_ES_true[3] >> vo >> r.vision.t_stamp >> r.vision.q_VS[0] >>
        r.vision.q_VS[1] >> r.vision.q_VS[2] >> r.vision.q_VS[3];
    if (!ss) throw std::runtime_error("malformed row in " + path + ": " + line);
    r.vo = vo > 0.5;
    rows.push_back(r);
  }
  return rows;
}

void writeDataset(const std::string& path, const std::vector<Row>& rows) {
  std::ofstream out(path);
  out << "t,gx,gy,gz,ax,ay,az,qw,qx,qy,qz,vo,vo_t,vo_qw,vo_qx,vo_qy,vo_qz\n";
  out.precision(10);
  for (const Row& r : rows) {
    const Quat& q = r.imu.q_ES_true;
    const Quat v = r.vo ? r.vision.q_VS : common::quatIdentity();
    out << r.imu.t << ',' << r.imu.gyro_S[0] << ',' << r.imu.gyro_S[1] << ',' << r.imu.gyro_S[2]
        << ',' << r.imu.accel_S[0] << ',' << r.imu.accel_S[1] << ',' << r.imu.accel_S[2] << ','
        << q[0] << ',' << q[1] << ',' << q[2] << ',' << q[3] << ',' << (r.vo ? 1 : 0) << ','
        << (r.vo ? r.vision.t_stamp : 0.0) << ',' << v[0] << ',' << v[1] << ',' << v[2] << ','
        << v[3] << '\n';
  }
}

struct Stats {
  RunResult result;
  double ns_per_step = 0.0;
};

Stats runRows(const AttitudeParams& p, const std::vector<Row>& rows, bool vision,
              std::ofstream* estimate_out) {
  AttitudeFilter f(p);
  Stats s;
  const auto t0 = std::chrono::steady_clock::now();
  for (const Row& r : rows) {
    if (vision && r.vo) f.addVision(r.vision.t_stamp, r.vision.q_VS);
    f.addImu(r.imu.t, r.imu.gyro_S, r.imu.accel_S);
    s.result.t.push_back(r.imu.t);
    s.result.err.push_back(eulerError(f.q_ES(), r.imu.q_ES_true));
    if (estimate_out) {
      const Quat& q = f.q_ES();
      const Eigen::Vector3d& b = f.gyroBias_S();
      *estimate_out << r.imu.t << ',' << q[0] << ',' << q[1] << ',' << q[2] << ',' << q[3] << ','
                    << b[0] << ',' << b[1] << ',' << b[2] << ',' << (f.visionAligned() ? 1 : 0) << '\n';
    }
  }
  s.ns_per_step = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                  static_cast<double>(rows.size());
  s.result.final_bias = f.gyroBias_S();
  return s;
}

// Baseline: gyro integration from the true initial attitude, no correction at all.
RunResult gyroOnly(const std::vector<Row>& rows) {
  RunResult r;
  Quat q = rows.front().imu.q_ES_true;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (k > 0) {
      const double dt = rows[k].imu.t - rows[k - 1].imu.t;
      q = common::quatNormalized(q + gyroDerivative(q, rows[k].imu.gyro_S) * dt);
    }
    r.t.push_back(rows[k].imu.t);
    r.err.push_back(eulerError(q, rows[k].imu.q_ES_true));
  }
  return r;
}

void report(const std::string& name, const std::vector<Row>& rows, const AttitudeParams& p,
            const Eigen::Vector3d* true_bias, double skip) {
  const RunResult base = gyroOnly(rows);
  for (bool vision : {true, false}) {
    const Stats s = runRows(p, rows, vision, nullptr);
    const RunResult& r = s.result;
    std::printf("%-10s vision=%-3s roll/pitch/yaw RMS %.3f %.3f %.3f deg, |yaw| end %.3f deg, "
                "tilt max %.2f deg",
                name.c_str(), vision ? "on" : "off", r.rms(0, skip) * kRadToDeg,
                r.rms(1, skip) * kRadToDeg, r.rms(2, skip) * kRadToDeg,
                std::abs(r.err.back()[2]) * kRadToDeg,
                std::max(r.maxAbs(0, skip), r.maxAbs(1, skip)) * kRadToDeg);
    if (true_bias) std::printf(", bias err %.4f rad/s", (r.final_bias - *true_bias).norm());
    std::printf(", %.0f ns/step\n", s.ns_per_step);
  }
  std::printf("%-10s baseline gyro-only roll/pitch/yaw RMS %.3f %.3f %.3f deg\n", name.c_str(),
              base.rms(0, skip) * kRadToDeg, base.rms(1, skip) * kRadToDeg,
              base.rms(2, skip) * kRadToDeg);
}

}  // namespace

int main(int argc, char** argv) {
  std::string params_path, csv_in, csv_out, write_path, trajectory = "figure8";
  double duration = 120.0, bias_deg = -1.0, skip = 5.0;
  unsigned seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--params") params_path = v;
    else if (a == "--csv-in") csv_in = v;
    else if (a == "--csv-out") csv_out = v;
    else if (a == "--write-dataset") write_path = v;
    else if (a == "--trajectory") trajectory = v;
    else if (a == "--duration") duration = std::stod(v);
    else if (a == "--bias-deg") bias_deg = std::stod(v);
    else if (a == "--seed") seed = static_cast<unsigned>(std::stoul(v));
    else if (a == "--skip") skip = std::stod(v);
    else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  AttitudeParams p;
  if (!params_path.empty()) {
    const auto src = common::YamlParamSource::fromFile(params_path);
    common::ParamReader reader(src);
    p = loadAttitudeParams(reader);
  }
  const Eigen::Vector3d gyro_bias =
      bias_deg >= 0.0 ? Eigen::Vector3d::Constant(bias_deg * common::kDegToRad) : kGyroBias;
  auto make = [&](const std::string& name) {
    const TrajectoryPtr tr = name == "handheld" ? handheld(seed + 6) : figure8();
    VoModel vo;
    vo.emulator.seed = seed + 1;
    return merge(simulateImu(*tr, duration, imuWithGyroBias(gyro_bias), seed), simulateVo(*tr, duration, vo));
  };
  if (!write_path.empty()) {
    writeDataset(write_path, make(trajectory));
    std::printf("wrote %s (%s, %.0f s, gyro bias %.3f deg/s per axis)\n", write_path.c_str(),
                trajectory.c_str(), duration, gyro_bias[0] * kRadToDeg);
    return 0;
  }
  if (!csv_in.empty()) {
    const std::vector<Row> rows = readCsv(csv_in);
    std::ofstream out(csv_out.empty() ? "/dev/null" : csv_out);
    out.precision(10);
    runRows(p, rows, true, &out);
    report(csv_in, rows, p, nullptr, skip);
    return 0;
  }
  for (const std::string name : {"figure8", "handheld"}) {
    report(name, make(name), p, &gyro_bias, skip);
  }
  return 0;
}
