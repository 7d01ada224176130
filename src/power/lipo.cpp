#include "monoquad/power/lipo.h"

#include <algorithm>
#include <string>

namespace monoquad {
namespace power {

namespace {
constexpr double kSecondsPerHour = 3600.0;
constexpr double kMilli = 1e-3;

// Linear interpolation in an ascending table, clamped at its ends.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double v) {
  if (v <= x.front()) return y.front();
  if (v >= x.back()) return y.back();
  const auto hi = std::upper_bound(x.begin(), x.end(), v);
  const std::size_t i = static_cast<std::size_t>(hi - x.begin());
  const double s = (v - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + s * (y[i] - y[i - 1]);
}

void requireAscending(const std::vector<double>& v, const std::string& name) {
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (!(v[i] > v[i - 1])) throw common::ParamError("parameter '" + name + "' must be strictly ascending");
  }
}
}  // namespace

LipoParams LipoParams::fromParams(common::ParamReader& reader) {
  using common::Range;
  LipoParams p;
  p.cells = reader.getInt("cells", p.cells, Range::closed(1, 12));
  p.capacity = reader.getDouble("capacity_mah", p.capacity / kMilli, Range::positive()) * kMilli;
  p.internal_resistance = reader.getDouble("internal_resistance", p.internal_resistance, Range::positive());
  p.initial_soc = reader.getDouble("initial_soc", p.initial_soc, Range::unit());
  p.soc_points = reader.getDoubleList("soc_points", p.soc_points, 0, Range::unit());
  p.cell_ocv = reader.getDoubleList("cell_ocv", p.cell_ocv, 0, Range::closed(2.5, 4.35));
  const std::string prefix = reader.prefix().empty() ? "" : reader.prefix() + "/";
  if (p.soc_points.size() < 2 || p.soc_points.size() != p.cell_ocv.size()) {
    throw common::ParamError("parameters '" + prefix + "soc_points' and '" + prefix +
                             "cell_ocv' must have the same length, at least 2");
  }
  requireAscending(p.soc_points, prefix + "soc_points");
  requireAscending(p.cell_ocv, prefix + "cell_ocv");
  return p;
}

LipoBattery::LipoBattery(const LipoParams& params) : params_(params), soc_(params.initial_soc) {}

double LipoBattery::ocvAt(double soc) const {
  return params_.cells * interpolate(params_.soc_points, params_.cell_ocv, soc);
}

double LipoBattery::ocv() const { return ocvAt(soc_); }

double LipoBattery::socForOcv(double pack_voltage) const {
  return interpolate(params_.cell_ocv, params_.soc_points, pack_voltage / params_.cells);
}

void LipoBattery::step(double current, double dt) {
  setSoc(soc_ - current * dt / (kSecondsPerHour * params_.capacity));
}

void LipoBattery::setSoc(double soc) { soc_ = std::clamp(soc, 0.0, 1.0); }

}  // namespace power
}  // namespace monoquad
