#include "monoquad/common/input_guard.h"

#include <sstream>

namespace monoquad {
namespace common {

bool RejectCounter::reject(const std::string& kind) {
  ++total_;
  return ++counts_[kind] == 1;
}

std::uint64_t RejectCounter::count(const std::string& kind) const {
  auto it = counts_.find(kind);
  return it == counts_.end() ? 0 : it->second;
}

std::string RejectCounter::summary() const {
  std::ostringstream out;
  for (auto it = counts_.begin(); it != counts_.end(); ++it) {
    if (it != counts_.begin()) out << ", ";
    out << it->first << ": " << it->second;
  }
  return out.str();
}

}  // namespace common
}  // namespace monoquad
