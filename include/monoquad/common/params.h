// Parameter loading with validation. Core modules read their parameters through a
// ParamReader over an abstract ParamSource: ROS nodes pass a source backed by the parameter
// server (include/monoquad/ros/ros_params.h), tests and tools a YAML file. Every bad value is rejected
// with a ParamError that names the parameter; every value read is listed by summary() so a
// node prints its configuration once at start-up.
#pragma once

#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace monoquad {
namespace common {

class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Raw values by name ("group/name"). Each getter returns false when the name is absent and
// throws ParamError when it is present with the wrong type.
class ParamSource {
 public:
  virtual ~ParamSource() = default;
  virtual bool has(const std::string& name) const = 0;
  virtual bool getDouble(const std::string& name, double& value) const = 0;
  virtual bool getBool(const std::string& name, bool& value) const = 0;
  virtual bool getString(const std::string& name, std::string& value) const = 0;
  virtual bool getDoubleList(const std::string& name, std::vector<double>& value) const = 0;
};

// A YAML document as a ParamSource; "a/b" addresses key b inside map a.
class YamlParamSource : public ParamSource {
 public:
  static YamlParamSource fromFile(const std::string& path);    // throws ParamError
  static YamlParamSource fromString(const std::string& text);  // throws ParamError
  YamlParamSource(const YamlParamSource&);
  YamlParamSource& operator=(const YamlParamSource&);
  ~YamlParamSource() override;

  bool has(const std::string& name) const override;
  bool getDouble(const std::string& name, double& value) const override;
  bool getBool(const std::string& name, bool& value) const override;
  bool getString(const std::string& name, std::string& value) const override;
  bool getDoubleList(const std::string& name, std::vector<double>& value) const override;

 private:
  struct Impl;
  explicit YamlParamSource(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Allowed interval of a numeric parameter.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range nonNegative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range unit() { return closed(0.0, 1.0); }
  bool contains(double v) const;
  std::string describe() const;
};

class ParamReader {
 public:
  // `prefix` is prepended to every name ("attitude" reads "attitude/beta").
  explicit ParamReader(const ParamSource& source, std::string prefix = "");

  // Each getter returns the value if present, else `fallback` (recorded as a default);
  // a value that is absent without a fallback (the required* forms), non-finite, out of
  // range, of the wrong type or not among `allowed` throws ParamError naming it.
  double getDouble(const std::string& name, double fallback, const Range& range = Range::any());
  double requireDouble(const std::string& name, const Range& range = Range::any());
  int getInt(const std::string& name, int fallback, const Range& range = Range::any());
  bool getBool(const std::string& name, bool fallback);
  std::string getString(const std::string& name, const std::string& fallback,
                        const std::vector<std::string>& allowed = {});
  std::string requireString(const std::string& name, const std::vector<std::string>& allowed = {});
  // `size` 0 accepts any length; `each` bounds every element.
  std::vector<double> getDoubleList(const std::string& name, const std::vector<double>& fallback,
                                    std::size_t size = 0, const Range& each = Range::any());
  std::vector<double> requireDoubleList(const std::string& name, std::size_t size = 0,
                                        const Range& each = Range::any());

  // "name: value" per parameter read, with "(default)" where the fallback was used.
  std::string summary() const;
  const std::string& prefix() const { return prefix_; }

 private:
  std::string fullName(const std::string& name) const;
  void record(const std::string& name, const std::string& value, bool is_default);
  double checkNumber(const std::string& name, double v, const Range& range) const;

  const ParamSource& source_;
  std::string prefix_;
  std::vector<std::pair<std::string, std::string>> read_;
};

}  // namespace common
}  // namespace monoquad
