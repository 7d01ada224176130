// Replays every checked-in input of the fuzz targets (fuzz_input.h registers them): the seed
// corpora and the inputs of the crashes found and fixed, so a regression fails the tests
// without clang or libFuzzer.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fuzz_input.h"

namespace fs = std::filesystem;

namespace {
std::vector<fs::path> inputs(const std::string& target) {
  std::vector<fs::path> files;
  for (const char* kind : {"corpus", "regressions"}) {
    const fs::path dir = fs::path(MONOQUAD_SOURCE_DIR) / "test/fuzz" / kind / target;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_regular_file()) files.push_back(e.path());
    }
  }
  if (target == "params") {  // the tree's own parameter files are the parameter reader's seeds
    for (const auto& e : fs::directory_iterator(fs::path(MONOQUAD_SOURCE_DIR) / "config")) {
      if (e.path().extension() == ".yaml") files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}
}  // namespace

TEST(FuzzReplay, EveryTargetHasSeeds) {
  const auto& targets = monoquad::fuzz::targets();
  EXPECT_EQ(targets.size(), 5u);
  for (const auto& [name, run] : targets) EXPECT_FALSE(inputs(name).empty()) << name;
}

TEST(FuzzReplay, CheckedInInputsRunClean) {
  for (const auto& [name, run] : monoquad::fuzz::targets()) {
    for (const fs::path& file : inputs(name)) {
      std::ifstream f(file, std::ios::binary);
      const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      SCOPED_TRACE(file.string());
      // A broken promise aborts (fuzz::require): the test binary dies naming the input.
      EXPECT_EQ(run(bytes.data(), bytes.size()), 0);
    }
  }
}
