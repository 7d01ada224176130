#include "monoquad/power/power_system.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace monoquad {
namespace power {

namespace {
using common::ParamReader;
using common::Range;

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

// A source E behind R: the bus voltage where it delivers `power`, the upper root of
// v (E - v) / R = P, or its maximum-power point E / 2 when it cannot (a brown-out).
struct Thevenin {
  double E = 0.0, G = 0.0;  // [V], [S]
  double voltageFor(double power, double& delivered) const {
    const double disc = E * E - 4.0 * power / G;
    if (disc < 0.0) {
      delivered = 0.25 * G * E * E;
      return 0.5 * E;
    }
    delivered = power;
    return 0.5 * (E + std::sqrt(disc));
  }
};
}  // namespace

RotorLoadParams RotorLoadParams::fromParams(ParamReader& r) {
  RotorLoadParams p;
  p.full_power = r.getDouble("full_power", p.full_power, Range::positive());
  p.rotor_inertia = r.getDouble("rotor_inertia", p.rotor_inertia, Range::nonNegative());
  p.full_speed = r.getDouble("full_speed", p.full_speed, Range::positive());
  p.motor_efficiency = r.getDouble("motor_efficiency", p.motor_efficiency, Range{0.0, 1.0, true, false});
  p.avionics_power = r.getDouble("avionics_power", p.avionics_power, Range::nonNegative());
  return p;
}

double loadPower(const RotorLoadParams& load, const RotorArray& speed, const RotorArray& speed_rate) {
  const double inertial_gain = load.rotor_inertia * load.full_speed * load.full_speed / load.motor_efficiency;
  double p = load.avionics_power;
  for (int i = 0; i < 4; ++i) {
    const double s = std::max(speed[i], 0.0);
    p += load.full_power * s * s * s + inertial_gain * s * std::max(speed_rate[i], 0.0);
  }
  return p;
}

double TetherParams::area() const { return swgArea(gauge_swg).value_or(0.0); }
double TetherParams::resistance() const { return wireResistance(area(), 2.0 * length, copper); }
double TetherParams::copperMass() const { return power::copperMass(area(), 2.0 * length, copper); }

TetherMechanics TetherParams::mechanics() const {
  TetherMechanics m;
  m.length = length;
  m.mass_per_length = copperMass() / length + insulation_mass_per_length;
  m.drag_per_length = drag_per_length;
  m.anchor_E = anchor_E;
  return m;
}

std::string sourceName(Source s) {
  switch (s) {
    case Source::kBattery: return "battery";
    case Source::kTether: return "tether";
    case Source::kIdeal: break;
  }
  return "ideal";
}

std::string converterStateName(ConverterState s) {
  switch (s) {
    case ConverterState::kOn: return "on";
    case ConverterState::kReset: return "reset";
    case ConverterState::kSupplyLost: return "lost";
    case ConverterState::kNone: break;
  }
  return "none";
}

PowerParams PowerParams::fromParams(const common::ParamSource& source, double nominal_voltage) {
  PowerParams p;
  p.nominal_voltage = nominal_voltage;
  ParamReader top(source, "power");
  const std::string model = top.getString("model", "ideal", {"ideal", "battery", "tether"});
  p.source = model == "battery" ? Source::kBattery : model == "tether" ? Source::kTether : Source::kIdeal;
  ParamReader load(source, "power/load");
  p.load = RotorLoadParams::fromParams(load);
  if (p.source == Source::kBattery) {
    ParamReader battery(source, "power/battery");
    p.battery = LipoParams::fromParams(battery);
  }
  if (p.source == Source::kTether) {
    ParamReader t(source, "power/tether");
    TetherParams& tp = p.tether;
    tp.supply_voltage = t.getDouble("supply_voltage", tp.supply_voltage, Range::positive());
    tp.gauge_swg = t.getInt("gauge_swg", tp.gauge_swg);
    tp.length = t.getDouble("length", tp.length, Range::positive());
    tp.copper.resistivity = t.getDouble("resistivity", tp.copper.resistivity, Range::positive());
    tp.copper.density = t.getDouble("density", tp.copper.density, Range::positive());
    tp.insulation_mass_per_length = t.getDouble("insulation_mass_per_length", tp.insulation_mass_per_length, Range::nonNegative());
    tp.drag_per_length = t.getDouble("drag_per_length", tp.drag_per_length, Range::nonNegative());
    const std::vector<double> anchor = t.getDoubleList("anchor", {0.0, 0.0, 0.0}, 3);
    tp.anchor_E = Eigen::Vector3d(anchor[0], anchor[1], anchor[2]);
    ParamReader c(source, "power/tether/converter");
    ConverterParams& cp = tp.converter;
    cp.output_voltage = c.getDouble("output_voltage", cp.output_voltage, Range::positive());
    cp.efficiency = c.getDouble("efficiency", cp.efficiency, Range{0.0, 1.0, true, false});
    cp.power_limit = c.getDouble("power_limit", cp.power_limit, Range::positive());
    cp.trip_current = c.getDouble("trip_current", cp.trip_current, Range::positive());
    cp.reset_time = c.getDouble("reset_time", cp.reset_time, Range::nonNegative());
    cp.min_input_voltage = c.getDouble("min_input_voltage", cp.min_input_voltage, Range::positive());
    cp.diode_drop = c.getDouble("diode_drop", cp.diode_drop, Range::nonNegative());
    cp.diode_resistance = c.getDouble("diode_resistance", cp.diode_resistance, Range::nonNegative());
    cp.series_resistance = c.getDouble("series_resistance", cp.series_resistance, Range::nonNegative());
    if (cp.diode_resistance + cp.series_resistance <= 0.0) {
      throw PowerConfigError("parameter 'power/tether/converter/series_resistance': the converter path needs a resistance > 0");
    }
    if (t.getBool("backup", true)) {
      ParamReader b(source, "power/backup_battery");
      tp.backup = LipoParams::fromParams(b);
    }
  }
  return p;
}

void PowerParams::validate(double hover_power) const {
  if (source == Source::kBattery) {
    const LipoBattery full(battery);
    const double p_max = maxTransferPower(full.ocvAt(1.0), battery.internal_resistance);
    if (p_max < hover_power) {
      throw PowerConfigError("parameter 'power/battery/internal_resistance': " + fmt(battery.internal_resistance) +
                             " ohm lets the pack deliver at most " + fmt(p_max) + " W, hover needs " + fmt(hover_power) + " W");
    }
  }
  if (source != Source::kTether) return;
  const TetherParams& t = tether;
  const ConverterParams& c = t.converter;
  if (!swgArea(t.gauge_swg)) {
    throw PowerConfigError("parameter 'power/tether/gauge_swg': SWG " + std::to_string(t.gauge_swg) +
                           " is not in thesis table 7.1 (10 to 35)");
  }
  if (t.supply_voltage <= c.min_input_voltage) {
    throw PowerConfigError("parameter 'power/tether/supply_voltage': " + fmt(t.supply_voltage) +
                           " V is not above the converter's under-voltage lockout " + fmt(c.min_input_voltage) + " V");
  }
  if (c.diode_drop >= c.output_voltage) {
    throw PowerConfigError("parameter 'power/tether/converter/diode_drop': " + fmt(c.diode_drop) +
                           " V leaves no bus voltage from the converter's " + fmt(c.output_voltage) + " V");
  }
  if (c.power_limit < hover_power) {
    throw PowerConfigError("parameter 'power/tether/converter/power_limit': " + fmt(c.power_limit) +
                           " W is below the hover power " + fmt(hover_power) + " W");
  }
  const double hover_current = hover_power / (c.output_voltage - c.diode_drop);
  if (c.trip_current <= hover_current) {
    throw PowerConfigError("parameter 'power/tether/converter/trip_current': " + fmt(c.trip_current) +
                           " A trips at the hover current " + fmt(hover_current) + " A");
  }
  const double input = c.output_voltage * hover_current / c.efficiency;
  const double p_max = maxPowerAboveVoltage(t.supply_voltage, t.resistance(), c.min_input_voltage);
  if (p_max < input) {
    throw PowerConfigError("parameter 'power/tether/gauge_swg': SWG " + std::to_string(t.gauge_swg) + " over " +
                           fmt(t.length) + " m (loop " + fmt(t.resistance()) + " ohm) delivers at most " + fmt(p_max) +
                           " W above the converter's " + fmt(c.min_input_voltage) + " V lockout from " +
                           fmt(t.supply_voltage) + " V; hover needs " + fmt(input) +
                           " W: a thicker gauge, a shorter power/tether/length or a higher power/tether/supply_voltage");
  }
}

PowerSystem::PowerSystem(const PowerParams& params, double hover_power) : params_(params) {
  params_.validate(hover_power);
  if (params_.source == Source::kBattery) battery_.emplace(params_.battery);
  if (params_.source == Source::kTether) {
    if (params_.tether.backup) {
      battery_.emplace(*params_.tether.backup);
    }
    state_.converter = ConverterState::kOn;
  }
  if (battery_) {
    state_.soc = battery_->soc();
    state_.charge = battery_->charge();
    state_.capacity = battery_->params().capacity;
  }
  state_.bus_voltage = busVoltage(0.0);
}

bool PowerSystem::converterOn() const {
  return params_.source == Source::kTether && supply_present_ && !reset_until_;
}

PowerSystem::Solution PowerSystem::solve(double power) const {
  Solution s;
  if (params_.source == Source::kIdeal) {
    s.v_bus = params_.nominal_voltage;
    s.delivered = power;
    return s;
  }
  std::optional<Thevenin> bat, conv;
  if (battery_) bat = Thevenin{battery_->ocv(), 1.0 / battery_->params().internal_resistance};
  if (converterOn()) {
    const ConverterParams& c = params_.tether.converter;
    conv = Thevenin{c.output_voltage - c.diode_drop, 1.0 / (c.diode_resistance + c.series_resistance)};
  }
  auto finish = [&](const Thevenin& th) {
    s.v_bus = th.voltageFor(power, s.delivered);
    if (bat) s.i_battery = (bat->E - s.v_bus) * bat->G;
    if (conv) s.i_converter = std::max(0.0, (conv->E - s.v_bus) * conv->G);
  };
  if (bat && conv) {
    Thevenin both{(bat->E * bat->G + conv->E * conv->G) / (bat->G + conv->G), bat->G + conv->G};
    finish(both);
    if ((conv->E - s.v_bus) >= 0.0) return s;
    s = Solution{};  // the diode blocks: the battery alone is above the converter
    finish(*bat);
    return s;
  }
  if (bat) finish(*bat);
  else if (conv) finish(*conv);
  return s;  // no source: a dead bus
}

double PowerSystem::busVoltage(double power) const { return solve(power).v_bus; }

void PowerSystem::tripConverter() {
  if (params_.source != Source::kTether || reset_until_) return;
  reset_until_ = t_ + params_.tether.converter.reset_time;
  ++state_.converter_trips;
}

void PowerSystem::setSupplyPresent(bool present) { supply_present_ = present; }

const PowerState& PowerSystem::step(double power, double dt) {
  if (reset_until_ && t_ >= *reset_until_ - 1e-12) reset_until_.reset();
  Solution s = solve(power);
  if (converterOn()) {
    const ConverterParams& c = params_.tether.converter;
    const double input = c.output_voltage * s.i_converter / c.efficiency;
    const std::optional<double> v_in = loadEndVoltage(params_.tether.supply_voltage, params_.tether.resistance(), input);
    if (s.i_converter > c.trip_current || !v_in || *v_in < c.min_input_voltage) {
      tripConverter();  // over-current, or the input below its lockout: the converter shuts down
      s = solve(power);
    } else {
      state_.converter_input_voltage = *v_in;
      state_.tether_current = (params_.tether.supply_voltage - *v_in) / params_.tether.resistance();
    }
  }
  if (!converterOn()) {
    state_.converter_input_voltage = supply_present_ ? params_.tether.supply_voltage : 0.0;
    state_.tether_current = 0.0;
  }
  if (battery_) battery_->step(s.i_battery, dt);
  t_ += dt;
  state_.bus_voltage = s.v_bus;
  state_.demand_power = power;
  state_.load_power = s.delivered;
  state_.load_current = s.v_bus > 0.0 ? s.delivered / s.v_bus : 0.0;
  state_.battery_current = s.i_battery;
  state_.converter_current = s.i_converter;
  if (battery_) {
    state_.soc = battery_->soc();
    state_.charge = battery_->charge();
  }
  if (params_.source == Source::kTether) {
    state_.converter = !supply_present_ ? ConverterState::kSupplyLost
                       : reset_until_   ? ConverterState::kReset
                                        : ConverterState::kOn;
  }
  return state_;
}

}  // namespace power
}  // namespace monoquad
