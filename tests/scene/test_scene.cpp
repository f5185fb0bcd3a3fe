// Scene parsing: defaults, overrides, the resolved scene round trip, and every kind of bad input.
#include <gtest/gtest.h>

#include <fstream>

#include "scene/scene.hpp"

using crackle::scene::parse_scene;
using crackle::scene::SceneError;

namespace {
std::string error_of(const std::string& text, const std::vector<std::string>& ov = {}) {
  try {
    parse_scene(text, "bad.toml", ov);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scene, EmptyFileGivesDefaults) {
  const auto d = parse_scene("", "empty.toml");
  EXPECT_DOUBLE_EQ(d.specimen.length, 200.0);
  EXPECT_EQ(d.integrator.scheme, "gear5");
  EXPECT_TRUE(d.effects.bonded_contacts);
}

TEST(Scene, ValuesAndIntegersAsReals) {
  const auto d = parse_scene("[specimen]\nlength = 50\nheight = 20.5\n[breaking]\nm = 6\n", "a.toml");
  EXPECT_DOUBLE_EQ(d.specimen.length, 50.0);
  EXPECT_DOUBLE_EQ(d.specimen.height, 20.5);
  EXPECT_DOUBLE_EQ(d.breaking.m, 6.0);
}

TEST(Scene, OverridesWinAndBareWordsAreStrings) {
  const auto d = parse_scene("[breaking]\nm = 2\n", "a.toml",
                             {"breaking.m=4", "integrator.scheme=verlet", "effects.friction=false"});
  EXPECT_DOUBLE_EQ(d.breaking.m, 4.0);
  EXPECT_EQ(d.integrator.scheme, "verlet");
  EXPECT_FALSE(d.effects.friction);
}

TEST(Scene, ResolvedSceneRoundTrips) {
  auto d = parse_scene("[specimen]\nlength = 33.25\n[contact]\nskin = 0.125\n", "a.toml",
                       {"breaking.theta_unit=radian", "output.force_every=7"});
  const std::string text = crackle::scene::to_toml(d);
  auto e = parse_scene(text, "resolved.toml");
  e.source = d.source;
  EXPECT_EQ(crackle::scene::to_toml(e), text);
  EXPECT_DOUBLE_EQ(e.specimen.length, 33.25);
  EXPECT_DOUBLE_EQ(e.specimen.min_edge, 1e-6);
  EXPECT_EQ(e.breaking.theta_unit, "radian");
  EXPECT_EQ(e.output.force_every, 7);
}

TEST(SceneErrors, SyntaxErrorNamesFileAndLine) {
  const auto msg = error_of("[run]\nname = \"x\"\n[specimen\nlength = 3\n");
  EXPECT_NE(msg.find("bad.toml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("syntax error"), std::string::npos) << msg;
}

TEST(SceneErrors, WrongTypeNamesKeyLineAndExpectation) {
  const auto msg = error_of("[specimen]\n\nlength = \"long\"\n");
  EXPECT_NE(msg.find("bad.toml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("specimen.length"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected a number"), std::string::npos) << msg;
}

TEST(SceneErrors, UnknownKeyAndSection) {
  auto msg = error_of("[breaking]\nm = 2\nlamda_eps = 0.1\n");
  EXPECT_NE(msg.find("bad.toml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key 'breaking.lamda_eps'"), std::string::npos) << msg;
  msg = error_of("[braking]\nm = 2\n");
  EXPECT_NE(msg.find("unknown section 'braking'"), std::string::npos) << msg;
  msg = error_of("", {"breaking.mm=3"});
  EXPECT_NE(msg.find("unknown key 'breaking.mm'"), std::string::npos) << msg;
}

TEST(SceneErrors, OutOfRangeAndBadChoice) {
  auto msg = error_of("[breaking]\nm = -3\n");
  EXPECT_NE(msg.find("breaking.m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[0.5, 1000]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("got -3"), std::string::npos) << msg;
  msg = error_of("[integrator]\nscheme = \"rk4\"\n");
  EXPECT_NE(msg.find("\"gear5\" | \"verlet\""), std::string::npos) << msg;
  msg = error_of("", {"render.width=641"});
  EXPECT_NE(msg.find("render.width"), std::string::npos) << msg;
  EXPECT_NE(msg.find("even"), std::string::npos) << msg;
  msg = error_of("", {"integrator.dt=-1"});
  EXPECT_NE(msg.find("--set integrator.dt=-1"), std::string::npos) << msg;
}

TEST(SceneErrors, MissingFile) {
  try {
    crackle::scene::load_scene("/nonexistent/scene.toml");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.toml: cannot open"), std::string::npos);
  }
}

TEST(Scene, ShippedScenesParse) {
  for (const char* f : {"demo.toml", "three_point_bending_stretching.toml", "three_point_bending_bending.toml"})
    EXPECT_NO_THROW(crackle::scene::load_scene(std::string(CRACKLE_SOURCE_DIR) + "/scenes/" + f)) << f;
}

TEST(Scene, DocsListEveryKey) {
  // docs/scenes.md embeds the generated key table; it must be current.
  std::ifstream in(std::string(CRACKLE_SOURCE_DIR) + "/docs/scenes.md");
  ASSERT_TRUE(in) << "docs/scenes.md missing";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find(crackle::scene::keys_markdown()), std::string::npos)
      << "docs/scenes.md is out of date: regenerate with `crackle scene --keys-markdown`";
}
