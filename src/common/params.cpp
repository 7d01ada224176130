#include "monoquad/common/params.h"

#include <cmath>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace monoquad {
namespace common {

struct YamlParamSource::Impl {
  YAML::Node root;

  // Follows "a/b/c" through nested maps; an undefined node when any part is missing.
  YAML::Node find(const std::string& name) const {
    YAML::Node node;
    node.reset(root);
    std::stringstream parts(name);
    std::string key;
    while (std::getline(parts, key, '/')) {
      if (key.empty()) continue;
      if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
      const YAML::Node& parent = node;  // const lookup never inserts the key
      const YAML::Node child = parent[key];
      if (!child.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
      node.reset(child);
    }
    return node;
  }
};

YamlParamSource::YamlParamSource(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
YamlParamSource::YamlParamSource(const YamlParamSource& other)
    : impl_(std::make_unique<Impl>(Impl{YAML::Clone(other.impl_->root)})) {}
YamlParamSource& YamlParamSource::operator=(const YamlParamSource& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(Impl{YAML::Clone(other.impl_->root)});
  return *this;
}
YamlParamSource::~YamlParamSource() = default;

YamlParamSource YamlParamSource::fromFile(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  try {
    impl->root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ParamError("cannot read parameter file '" + path + "'");
  } catch (const YAML::Exception& e) {
    throw ParamError("malformed YAML in '" + path + "': " + e.what());
  }
  return YamlParamSource(std::move(impl));
}

YamlParamSource YamlParamSource::fromString(const std::string& text) {
  auto impl = std::make_unique<Impl>();
  try {
    impl->root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ParamError(std::string("malformed YAML: ") + e.what());
  }
  return YamlParamSource(std::move(impl));
}

bool YamlParamSource::has(const std::string& name) const { return impl_->find(name).IsDefined(); }

namespace {
template <typename T>
bool readScalar(const YAML::Node& node, const std::string& name, const char* type, T& value) {
  if (!node.IsDefined()) return false;
  try {
    if (!node.IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "not a scalar");
    value = node.as<T>();
  } catch (const YAML::Exception&) {
    throw ParamError("parameter '" + name + "' must be " + type);
  }
  return true;
}
}  // namespace

bool YamlParamSource::getDouble(const std::string& name, double& value) const {
  return readScalar(impl_->find(name), name, "a number", value);
}
bool YamlParamSource::getBool(const std::string& name, bool& value) const {
  return readScalar(impl_->find(name), name, "true or false", value);
}
bool YamlParamSource::getString(const std::string& name, std::string& value) const {
  return readScalar(impl_->find(name), name, "a string", value);
}
bool YamlParamSource::getDoubleList(const std::string& name, std::vector<double>& value) const {
  const YAML::Node node = impl_->find(name);
  if (!node.IsDefined()) return false;
  if (!node.IsSequence()) throw ParamError("parameter '" + name + "' must be a list of numbers");
  value.clear();
  for (const auto& item : node) {
    try {
      value.push_back(item.as<double>());
    } catch (const YAML::Exception&) {
      throw ParamError("parameter '" + name + "' must be a list of numbers");
    }
  }
  return true;
}

bool Range::contains(double v) const {
  const bool above = lo_open ? v > lo : v >= lo;
  const bool below = hi_open ? v < hi : v <= hi;
  return above && below;
}

std::string Range::describe() const {
  std::ostringstream out;
  out << (lo_open || std::isinf(lo) ? "(" : "[") << lo << ", " << hi
      << (hi_open || std::isinf(hi) ? ")" : "]");
  return out.str();
}

ParamReader::ParamReader(const ParamSource& source, std::string prefix)
    : source_(source), prefix_(std::move(prefix)) {}

std::string ParamReader::fullName(const std::string& name) const {
  return prefix_.empty() ? name : prefix_ + "/" + name;
}

void ParamReader::record(const std::string& name, const std::string& value, bool is_default) {
  read_.emplace_back(name, value + (is_default ? " (default)" : ""));
}

double ParamReader::checkNumber(const std::string& name, double v, const Range& range) const {
  if (!std::isfinite(v)) throw ParamError("parameter '" + name + "' is not a finite number");
  if (!range.contains(v)) {
    std::ostringstream out;
    out << "parameter '" << name << "' = " << v << " is outside its allowed range "
        << range.describe();
    throw ParamError(out.str());
  }
  return v;
}

namespace {
std::string toText(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}
std::string toText(const std::vector<double>& v) {
  std::ostringstream out;
  out << "[";
  for (std::size_t i = 0; i < v.size(); ++i) out << (i ? ", " : "") << v[i];
  out << "]";
  return out.str();
}
}  // namespace

double ParamReader::getDouble(const std::string& name, double fallback, const Range& range) {
  const std::string full = fullName(name);
  double v = fallback;
  const bool found = source_.getDouble(full, v);
  checkNumber(full, v, range);
  record(full, toText(v), !found);
  return v;
}

double ParamReader::requireDouble(const std::string& name, const Range& range) {
  const std::string full = fullName(name);
  if (!source_.has(full)) throw ParamError("required parameter '" + full + "' is missing");
  return getDouble(name, 0.0, range);
}

int ParamReader::getInt(const std::string& name, int fallback, const Range& range) {
  const std::string full = fullName(name);
  double v = fallback;
  const bool found = source_.getDouble(full, v);
  checkNumber(full, v, range);
  if (std::floor(v) != v) throw ParamError("parameter '" + full + "' must be an integer");
  record(full, toText(v), !found);
  return static_cast<int>(v);
}

bool ParamReader::getBool(const std::string& name, bool fallback) {
  const std::string full = fullName(name);
  bool v = fallback;
  const bool found = source_.getBool(full, v);
  record(full, v ? "true" : "false", !found);
  return v;
}

std::string ParamReader::getString(const std::string& name, const std::string& fallback,
                                   const std::vector<std::string>& allowed) {
  const std::string full = fullName(name);
  std::string v = fallback;
  const bool found = source_.getString(full, v);
  if (!allowed.empty()) {
    bool ok = false;
    std::string list;
    for (const auto& a : allowed) {
      ok = ok || a == v;
      list += (list.empty() ? "" : ", ") + a;
    }
    if (!ok) throw ParamError("parameter '" + full + "' = '" + v + "' must be one of: " + list);
  }
  record(full, "'" + v + "'", !found);
  return v;
}

std::string ParamReader::requireString(const std::string& name,
                                       const std::vector<std::string>& allowed) {
  const std::string full = fullName(name);
  if (!source_.has(full)) throw ParamError("required parameter '" + full + "' is missing");
  return getString(name, "", allowed);
}

std::vector<double> ParamReader::getDoubleList(const std::string& name,
                                               const std::vector<double>& fallback,
                                               std::size_t size, const Range& each) {
  const std::string full = fullName(name);
  std::vector<double> v = fallback;
  const bool found = source_.getDoubleList(full, v);
  if (size != 0 && v.size() != size) {
    throw ParamError("parameter '" + full + "' must have " + std::to_string(size) +
                     " elements, has " + std::to_string(v.size()));
  }
  for (std::size_t i = 0; i < v.size(); ++i) checkNumber(full + "[" + std::to_string(i) + "]", v[i], each);
  record(full, toText(v), !found);
  return v;
}

std::vector<double> ParamReader::requireDoubleList(const std::string& name, std::size_t size,
                                                   const Range& each) {
  const std::string full = fullName(name);
  if (!source_.has(full)) throw ParamError("required parameter '" + full + "' is missing");
  return getDoubleList(name, {}, size, each);
}

std::string ParamReader::summary() const {
  std::ostringstream out;
  for (const auto& [name, value] : read_) out << "  " << name << ": " << value << "\n";
  return out.str();
}

}  // namespace common
}  // namespace monoquad
