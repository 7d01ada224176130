#include <gtest/gtest.h>

#include <functional>

#include "monoquad/common/input_guard.h"
#include "monoquad/common/params.h"

using namespace monoquad::common;

namespace {
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ParamError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Params, ReadsNestedValuesAndDefaults) {
  auto src = YamlParamSource::fromString("filter:\n  beta: 0.05\n  on: true\n  list: [1, 2, 3]\n  mode: fast\n");
  ParamReader r(src, "filter");
  EXPECT_DOUBLE_EQ(r.getDouble("beta", 1.0, Range::positive()), 0.05);
  EXPECT_DOUBLE_EQ(r.getDouble("zeta", 0.01), 0.01);
  EXPECT_TRUE(r.getBool("on", false));
  EXPECT_EQ(r.getDoubleList("list", {}, 3).size(), 3u);
  EXPECT_EQ(r.getString("mode", "slow", {"slow", "fast"}), "fast");
  const std::string s = r.summary();
  EXPECT_NE(s.find("filter/beta: 0.05\n"), std::string::npos);
  EXPECT_NE(s.find("filter/zeta: 0.01 (default)"), std::string::npos);
}

TEST(Params, RejectsBadValuesNamingTheParameter) {
  auto src = YamlParamSource::fromString("a:\n  neg: -1\n  word: abc\n  list: [1, 2]\n  nan: .nan\n  frac: 1.5\n");
  ParamReader r(src, "a");
  EXPECT_NE(errorOf([&] { r.getDouble("neg", 1.0, Range::positive()); }).find("'a/neg'"), std::string::npos);
  EXPECT_NE(errorOf([&] { r.getDouble("word", 1.0); }).find("'a/word' must be a number"), std::string::npos);
  EXPECT_NE(errorOf([&] { r.getDoubleList("list", {}, 3); }).find("'a/list' must have 3"), std::string::npos);
  EXPECT_NE(errorOf([&] { r.getDouble("nan", 1.0); }).find("'a/nan' is not a finite"), std::string::npos);
  EXPECT_NE(errorOf([&] { r.getInt("frac", 1); }).find("'a/frac' must be an integer"), std::string::npos);
  EXPECT_NE(errorOf([&] { r.requireDouble("missing"); }).find("'a/missing' is missing"), std::string::npos);
  EXPECT_NE(errorOf([&] { r.getString("word", "x", {"x", "y"}); }).find("must be one of: x, y"), std::string::npos);
}

TEST(Params, MalformedOrMissingFile) {
  EXPECT_NE(errorOf([] { YamlParamSource::fromFile("/nonexistent/x.yaml"); }).find("cannot read"), std::string::npos);
  EXPECT_NE(errorOf([] { YamlParamSource::fromString("a: [1, 2"); }).find("malformed YAML"), std::string::npos);
}

TEST(RejectCounter, CountsAndReportsFirstOnce) {
  RejectCounter c;
  EXPECT_TRUE(c.reject("nan"));
  EXPECT_FALSE(c.reject("nan"));
  EXPECT_TRUE(c.reject("stale"));
  EXPECT_EQ(c.total(), 3u);
  EXPECT_EQ(c.count("nan"), 2u);
  EXPECT_EQ(c.summary(), "nan: 2, stale: 1");
}
