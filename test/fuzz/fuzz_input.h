// The fuzz targets' input: a byte stream read front to back (test/fuzz/make_seeds.py writes
// seeds in the same layout). Past its end every read gives zero, so any prefix is an input.
// number() mixes the values that break numerical code (NaN, infinities, huge, subnormal)
// into plain values of a realistic range, so short inputs reach both.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <string>

namespace monoquad {
namespace fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool done() const { return pos_ >= size_; }
  std::uint8_t u8() { return done() ? 0 : data_[pos_++]; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() { return u16() | (static_cast<std::uint32_t>(u16()) << 16); }
  bool flag() { return u8() & 1; }

  // Tag byte, then: 0 NaN, 1 +inf, 2 -inf, 3 zero, 4 1e300, 5 -1e300, 6 eight raw bytes,
  // 7 the smallest subnormal, 8 -1; any other tag a u16 spread over [lo, hi].
  double number(double lo, double hi) {
    switch (u8() % 16) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return std::numeric_limits<double>::infinity();
      case 2: return -std::numeric_limits<double>::infinity();
      case 3: return 0.0;
      case 4: return 1e300;
      case 5: return -1e300;
      case 6: {
        std::uint64_t bits = 0;
        for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(u8()) << (8 * i);
        double v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
      }
      case 7: return std::numeric_limits<double>::denorm_min();
      case 8: return -1.0;
      default: return lo + (hi - lo) * u16() / 65535.0;
    }
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// A broken promise of the code under test (a NaN output, a non-unit quaternion): abort, so
// libFuzzer and the replay test report it with the input.
inline void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz: violated: %s\n", what);
    std::abort();
  }
}

// The targets by name, for the replay test (test_fuzz) that runs them without libFuzzer.
using Target = std::function<int(const std::uint8_t*, std::size_t)>;
inline std::map<std::string, Target>& targets() {
  static std::map<std::string, Target> registry;
  return registry;
}
struct Registration {
  Registration(const char* name, Target target) { targets()[name] = std::move(target); }
};

}  // namespace fuzz
}  // namespace monoquad

// MONOQUAD_FUZZ_TARGET(name) { ... } defines the target's body over (data, size): libFuzzer's
// entry point in a fuzzer build (MONOQUAD_LIBFUZZER), a registered function otherwise.
#ifdef MONOQUAD_LIBFUZZER
#define MONOQUAD_FUZZ_TARGET(name)                                                   \
  static int fuzz_##name(const std::uint8_t* data, std::size_t size);              \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    return fuzz_##name(data, size);                                                 \
  }                                                                                 \
  static int fuzz_##name(const std::uint8_t* data, std::size_t size)
#else
#define MONOQUAD_FUZZ_TARGET(name)                                                  \
  static int fuzz_##name(const std::uint8_t* data, std::size_t size);             \
  static const ::monoquad::fuzz::Registration registration_##name(#name, fuzz_##name); \
  static int fuzz_##name(const std::uint8_t* data, std::size_t size)
#endif
