// Two parameter sources as one: a value in `top` (a scenario's power block) hides the same name
// in `base` (config/power.yaml).
#pragma once

#include <string>
#include <vector>

#include "monoquad/common/params.h"

namespace monoquad {
namespace power {

class OverlayParamSource : public common::ParamSource {
 public:
  OverlayParamSource(const common::ParamSource& top, const common::ParamSource& base) : top_(top), base_(base) {}
  bool has(const std::string& n) const override { return top_.has(n) || base_.has(n); }
  bool getDouble(const std::string& n, double& v) const override { return pick(n).getDouble(n, v); }
  bool getBool(const std::string& n, bool& v) const override { return pick(n).getBool(n, v); }
  bool getString(const std::string& n, std::string& v) const override { return pick(n).getString(n, v); }
  bool getDoubleList(const std::string& n, std::vector<double>& v) const override { return pick(n).getDoubleList(n, v); }

 private:
  const common::ParamSource& pick(const std::string& n) const { return top_.has(n) ? top_ : base_; }
  const common::ParamSource& top_;
  const common::ParamSource& base_;
};

}  // namespace power
}  // namespace monoquad
