#include "sacrwb/core/config.h"

#include <gtest/gtest.h>

#include "sacrwb/core/error.h"

namespace sacrwb {
namespace {

struct Inner {
  double rate = 0.5;
  std::int64_t count = 3;
  bool on = true;
  std::string kind = "a";
  void visit(config::Visitor& v) {
    v.real("rate", rate, 0.0, 1.0, "A rate.");
    v.integer("count", count, 1, 10, "A count.");
    v.flag("on", on, "A flag.");
    v.choice("kind", kind, {"a", "b"}, "A kind.");
  }
};

struct Root {
  Inner inner;
  void visit(config::Visitor& v) { v.section("inner", inner, "The inner section."); }
};

std::string error_of(const std::string& toml) {
  Root r;
  try {
    config::load_toml_string(toml, "test.toml", config::visitor_of(r));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, LoadsValues) {
  Root r;
  config::load_toml_string("[inner]\nrate = 0.25\ncount = 7\non = false\nkind = \"b\"\n", "t",
                           config::visitor_of(r));
  EXPECT_DOUBLE_EQ(r.inner.rate, 0.25);
  EXPECT_EQ(r.inner.count, 7);
  EXPECT_FALSE(r.inner.on);
  EXPECT_EQ(r.inner.kind, "b");
}

TEST(Config, IntegerAcceptedForReal) {
  Root r;
  config::load_toml_string("[inner]\nrate = 1\n", "t", config::visitor_of(r));
  EXPECT_DOUBLE_EQ(r.inner.rate, 1.0);
}

TEST(Config, UnknownKeyNamesFileLineAndKey) {
  const std::string e = error_of("[inner]\nrate = 0.2\nrat = 0.3\n");
  EXPECT_NE(e.find("test.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("inner.rat"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(Config, UnknownSectionIsAnError) {
  const std::string e = error_of("[outer]\nx = 1\n");
  EXPECT_NE(e.find("test.toml:1"), std::string::npos) << e;
  EXPECT_NE(e.find("outer"), std::string::npos) << e;
}

TEST(Config, WrongTypeNamesLine) {
  const std::string e = error_of("[inner]\n\ncount = \"many\"\n");
  EXPECT_NE(e.find("test.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("inner.count"), std::string::npos) << e;
  EXPECT_NE(e.find("integer"), std::string::npos) << e;
}

TEST(Config, OutOfRangeNamesValueAndRange) {
  const std::string e = error_of("[inner]\nrate = 1.5\n");
  EXPECT_NE(e.find("test.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("1.5"), std::string::npos) << e;
  EXPECT_NE(e.find("[0.0, 1.0]"), std::string::npos) << e;
}

TEST(Config, BadChoiceListsAllowed) {
  const std::string e = error_of("[inner]\nkind = \"c\"\n");
  EXPECT_NE(e.find("a, b"), std::string::npos) << e;
}

TEST(Config, OverrideAppliesAndChecks) {
  Root r;
  const auto v = config::visitor_of(r);
  config::apply_override("inner.count=9", v);
  EXPECT_EQ(r.inner.count, 9);
  EXPECT_THROW(config::apply_override("inner.count=11", v), ConfigError);
  EXPECT_THROW(config::apply_override("inner.count=abc", v), ConfigError);
  EXPECT_THROW(config::apply_override("inner.nothing=1", v), ConfigError);
  EXPECT_THROW(config::apply_override("novalue", v), ConfigError);
}

TEST(Config, ResolvedTomlRoundTrips) {
  Root a;
  a.inner.rate = 0.125;
  a.inner.kind = "b";
  const std::string text = config::to_toml(config::visitor_of(a));
  EXPECT_NE(text.find("# A rate."), std::string::npos);
  Root b;
  config::load_toml_string(text, "resolved", config::visitor_of(b));
  EXPECT_DOUBLE_EQ(b.inner.rate, 0.125);
  EXPECT_EQ(b.inner.kind, "b");
}

TEST(Config, SyntaxErrorNamesLine) {
  const std::string e = error_of("[inner]\nrate = = 2\n");
  EXPECT_NE(e.find("test.toml:2"), std::string::npos) << e;
}

}  // namespace
}  // namespace sacrwb
