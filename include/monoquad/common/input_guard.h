// Counting of rejected inputs: every node drops malformed input (NaN, wrong size, time going
// backwards, ...) and must say so once, clearly, and count every occurrence.
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace monoquad {
namespace common {

class RejectCounter {
 public:
  // Counts one rejected input of `kind`; returns true on the first one of that kind, so the
  // caller logs it once.
  bool reject(const std::string& kind);
  std::uint64_t total() const { return total_; }
  std::uint64_t count(const std::string& kind) const;
  const std::map<std::string, std::uint64_t>& byKind() const { return counts_; }
  // "kind: n, kind: n" (empty when nothing was rejected).
  std::string summary() const;

 private:
  std::map<std::string, std::uint64_t> counts_;
  std::uint64_t total_ = 0;
};

}  // namespace common
}  // namespace monoquad
