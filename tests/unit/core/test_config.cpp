#include <gtest/gtest.h>

#include "solver/core/config.hpp"

using core::Config;
using core::ConfigError;
using core::Range;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Config, ReadsTypedValuesAndFillsDefaults) {
  Config c = Config::parse("[a]\nx = 2\ny = 1.5\nw = \"roe\"\n", "t.toml");
  auto root = c.root();
  auto a = root.sub("a", "A section");
  EXPECT_DOUBLE_EQ(a.number("x", std::nullopt, Range::positive(), "x"), 2.0);
  EXPECT_DOUBLE_EQ(a.number("y", 3.0, Range::any(), "y"), 1.5);
  EXPECT_EQ(a.integer("n", 7, Range::at_least(1), "n"), 7);
  EXPECT_EQ(a.choice("w", {"roe", "hllc"}, "hllc", "flux"), "roe");
  a.finish();
  root.finish();
  const auto* r = c.resolved()["a"].as_table();
  ASSERT_NE(r, nullptr);
  EXPECT_EQ((*r)["n"].value<int64_t>(), 7);
  EXPECT_EQ((*r)["w"].value<std::string>(), "roe");
}

TEST(Config, UnknownKeySuggestsNearest) {
  Config c = Config::parse("[a]\nreynolds = 1\nreynlods = 2\n", "t.toml");
  auto root = c.root();
  auto a = root.sub("a", "");
  a.number("reynolds", 1.0, Range::any(), "");
  const std::string msg = error_of([&] { a.finish(); });
  EXPECT_NE(msg.find("t.toml:3:1: a.reynlods: unknown key (did you mean 'reynolds'?)"),
            std::string::npos)
      << msg;
}

TEST(Config, WrongTypeNamesKeyAndPosition) {
  Config c = Config::parse("[a]\nx = \"fast\"\n", "t.toml");
  auto a = c.root().sub("a", "");
  const std::string msg = error_of([&] { a.number("x", 1.0, Range::positive(), ""); });
  EXPECT_NE(msg.find("t.toml:2:5: a.x: expected a number, got a string; allowed: > 0"),
            std::string::npos)
      << msg;
}

TEST(Config, OutOfRangeAndRequired) {
  Config c = Config::parse("[a]\nx = -1\n", "t.toml");
  auto a = c.root().sub("a", "");
  EXPECT_NE(error_of([&] {
              a.number("x", 1.0, Range::positive(), "");
            }).find("a.x: value -1 is out of range; allowed: > 0"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              a.number("y", std::nullopt, Range::positive(), "");
            }).find("a.y: required key is missing"),
            std::string::npos);
}

TEST(Config, ChoiceRejectsUnknownWord) {
  Config c = Config::parse("[t]\nscheme = \"bdf3\"\n", "t.toml");
  auto t = c.root().sub("t", "");
  const std::string msg = error_of([&] { t.choice("scheme", {"bdf1", "bdf2"}, std::nullopt, ""); });
  EXPECT_NE(msg.find("unknown value \"bdf3\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("allowed: bdf1, bdf2"), std::string::npos) << msg;
}

TEST(Config, MalformedTomlGivesLineAndColumn) {
  const std::string msg = error_of([] { Config::parse("[a]\nx = = 3\n", "bad.toml"); });
  EXPECT_NE(msg.find("bad.toml:2:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("malformed TOML"), std::string::npos) << msg;
}

TEST(Config, MissingFile) {
  const std::string msg = error_of([] { Config::load("/nonexistent/x.toml"); });
  EXPECT_NE(msg.find("/nonexistent/x.toml: cannot open"), std::string::npos) << msg;
}

TEST(Config, OverridesAreValidatedLikeTheFile) {
  Config c = Config::parse("[mesh]\nlevel = 1\n", "t.toml");
  c.set_override("mesh.level=2");
  c.set_override("mesh.name=fine");
  auto m = c.root().sub("mesh", "");
  EXPECT_EQ(m.integer("level", 1, Range::closed(0, 3), ""), 2);
  EXPECT_EQ(m.string("name", "", ""), "fine");
  c.set_override("mesh.level=9");
  auto m2 = c.root().sub("mesh", "");
  const std::string msg = error_of([&] { m2.integer("level", 1, Range::closed(0, 3), ""); });
  EXPECT_NE(msg.find("--set mesh.level=9: mesh.level: value 9 is out of range; allowed: [0, 3]"),
            std::string::npos)
      << msg;
  EXPECT_NE(error_of([&] { c.set_override("nokey"); }).find("expected key.path=value"),
            std::string::npos);
}

// A relative path in the file is relative to the config file; one given by --set is relative
// to the working directory, and the error says which.
TEST(Config, MissingFileNamesItsBase) {
  Config c = Config::parse("[mesh]\nfile = \"nope.msh\"\n", "/some/dir/t.toml");
  auto m = c.root().sub("mesh", "");
  const std::string in_file = error_of([&] { m.file("file", std::nullopt, true, ""); });
  EXPECT_NE(in_file.find("relative to the config file"), std::string::npos) << in_file;
  c.set_override("mesh.file=nope2.msh");
  auto m2 = c.root().sub("mesh", "");
  const std::string in_set = error_of([&] { m2.file("file", std::nullopt, true, ""); });
  EXPECT_NE(in_set.find("file 'nope2.msh' does not exist; allowed: an existing file (a --set "
                        "path is relative to the working directory)"),
            std::string::npos)
      << in_set;
}

TEST(Config, NumbersArrayChecksEachElement) {
  Config c = Config::parse("v = [1, 2.5, -3]\n", "t.toml");
  auto r = c.root();
  const std::string msg =
      error_of([&] { r.numbers("v", std::nullopt, Range::non_negative(), ""); });
  EXPECT_NE(msg.find("element 2 = -3 is out of range"), std::string::npos) << msg;
}

TEST(Config, EditDistanceAndNearest) {
  EXPECT_EQ(core::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(core::nearest("mahc", {"mach", "reynolds"}), "mach");
  EXPECT_EQ(core::nearest("zzzzzz", {"mach", "reynolds"}), "");
}

TEST(Config, DocRendering) {
  std::vector<core::KeyDoc> d{{"flow", "table", "", "", "Freestream"},
                              {"flow.mach", "float", "", "> 0", "Mach number"},
                              {"flow.alpha_deg", "float", "0", "any", "angle of attack, degrees"}};
  const std::string s = core::render_config_doc(d);
  EXPECT_NE(s.find("## `[flow]`"), std::string::npos);
  EXPECT_NE(s.find("| `flow.mach` | float | **required** | > 0 | Mach number |"), std::string::npos)
      << s;
}
