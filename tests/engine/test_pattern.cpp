// Stimulation patterns: window edges and wrap-around, the left leg at +180°, the
// "fescycle.pattern/1" and "/2" file formats and their rejections, exact round trips,
// the edge ramp and unlinked legs.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "pattern/pattern.h"

namespace {

using fes::MuscleGroup;
using fes::Pattern;

constexpr double kDeg = std::numbers::pi / 180.0;

std::string patternJson(const std::string& muscles, const std::string& extra = "") {
  return R"({"format": "fescycle.pattern/1", "name": "t", )" + extra + R"("muscles": [)" + muscles +
         "]}";
}

std::string errorOf(const std::string& text) {
  const auto result = fes::parsePattern(text, "patterns/t.json");
  EXPECT_FALSE(result.ok()) << "accepted: " << text;
  return result.ok() ? std::string() : result.error();
}

TEST(Pattern, MuscleGroupNames) {
  for (const MuscleGroup g :
       {MuscleGroup::quadriceps, MuscleGroup::hamstrings, MuscleGroup::gluteus_maximus}) {
    EXPECT_EQ(fes::muscleGroupFromString(fes::toString(g)), g);
  }
  EXPECT_STREQ(fes::toString(MuscleGroup::gluteus_maximus), "gluteus_maximus");
  EXPECT_FALSE(fes::muscleGroupFromString("Quadriceps").has_value());
  EXPECT_FALSE(fes::muscleGroupFromString("").has_value());
}

TEST(Pattern, WrapDegrees) {
  EXPECT_EQ(fes::wrapDegrees(0.0), 0.0);
  EXPECT_EQ(fes::wrapDegrees(360.0), 0.0);
  EXPECT_EQ(fes::wrapDegrees(725.0), 5.0);
  EXPECT_EQ(fes::wrapDegrees(-90.0), 270.0);
  const double tiny = fes::wrapDegrees(-1e-15);  // rounds to 360 before the fix-up
  EXPECT_GE(tiny, 0.0);
  EXPECT_LT(tiny, 360.0);
}

TEST(Pattern, InsideWindowWithoutWrap) {
  EXPECT_TRUE(fes::insideWindow(100, 200, 100.0));  // on inclusive
  EXPECT_TRUE(fes::insideWindow(100, 200, 150.0));
  EXPECT_TRUE(fes::insideWindow(100, 200, 199.999));
  EXPECT_FALSE(fes::insideWindow(100, 200, 200.0));  // off exclusive
  EXPECT_FALSE(fes::insideWindow(100, 200, 99.999));
  EXPECT_FALSE(fes::insideWindow(100, 200, 0.0));
  EXPECT_TRUE(fes::insideWindow(100, 200, 100.0 + 720.0));
  EXPECT_TRUE(fes::insideWindow(0, 10, 0.0));
  EXPECT_FALSE(fes::insideWindow(0, 10, 359.999));
}

TEST(Pattern, InsideWindowWrapsPastZero) {
  EXPECT_TRUE(fes::insideWindow(300, 40, 300.0));  // on inclusive
  EXPECT_TRUE(fes::insideWindow(300, 40, 359.999));
  EXPECT_TRUE(fes::insideWindow(300, 40, 0.0));
  EXPECT_TRUE(fes::insideWindow(300, 40, 360.0));
  EXPECT_TRUE(fes::insideWindow(300, 40, 39.999));
  EXPECT_FALSE(fes::insideWindow(300, 40, 40.0));  // off exclusive
  EXPECT_FALSE(fes::insideWindow(300, 40, 299.999));
  EXPECT_FALSE(fes::insideWindow(300, 40, 180.0));
  EXPECT_TRUE(fes::insideWindow(300, 40, -60.0));    // = 300
  EXPECT_TRUE(fes::insideWindow(300, 40, -340.0));   // = 20
  EXPECT_FALSE(fes::insideWindow(300, 40, -320.0));  // = 40
  // on == off is empty, never full
  for (double a = 0.0; a < 360.0; a += 7.5) EXPECT_FALSE(fes::insideWindow(40, 40, a));
}

Pattern twoMusclePattern() {
  Pattern p;
  p.name = "two";
  p.muscles = {{MuscleGroup::quadriceps, 300.0, 40.0, 0.7},
               {MuscleGroup::hamstrings, 100.0, 200.0, 1.0}};
  return p;
}

TEST(Pattern, RightIntensityInsideTheWindowOnly) {
  const Pattern p = twoMusclePattern();
  EXPECT_DOUBLE_EQ(p.rightIntensity(MuscleGroup::quadriceps, 0.0), 0.7);
  EXPECT_DOUBLE_EQ(p.rightIntensity(MuscleGroup::quadriceps, 320.0 * kDeg), 0.7);
  EXPECT_DOUBLE_EQ(p.rightIntensity(MuscleGroup::quadriceps, -20.0 * kDeg), 0.7);
  EXPECT_DOUBLE_EQ(p.rightIntensity(MuscleGroup::quadriceps, 41.0 * kDeg), 0.0);
  EXPECT_DOUBLE_EQ(p.rightIntensity(MuscleGroup::quadriceps, 299.0 * kDeg), 0.0);
  EXPECT_DOUBLE_EQ(p.rightIntensity(MuscleGroup::hamstrings, 150.0 * kDeg), 1.0);
  EXPECT_DOUBLE_EQ(p.rightIntensity(MuscleGroup::hamstrings, 150.0 * kDeg + 4.0 * std::numbers::pi),
                   1.0);
  EXPECT_DOUBLE_EQ(p.rightIntensity(MuscleGroup::hamstrings, 250.0 * kDeg), 0.0);
  // a muscle without a window is never stimulated
  for (double a = 0.0; a < 360.0; a += 1.0) {
    EXPECT_EQ(p.rightIntensity(MuscleGroup::gluteus_maximus, a * kDeg), 0.0);
  }
  ASSERT_NE(p.window(MuscleGroup::hamstrings), nullptr);
  EXPECT_EQ(p.window(MuscleGroup::hamstrings)->on_deg, 100.0);
  EXPECT_EQ(p.window(MuscleGroup::gluteus_maximus), nullptr);
}

TEST(Pattern, LeftLegIsTheRightLegRotatedBy180) {
  const Pattern p = twoMusclePattern();
  int left_on = 0;
  for (int i = 0; i < 3600; ++i) {
    const double theta = (i * 0.1 + 0.05) * kDeg;  // between window edges
    for (const MuscleGroup g : {MuscleGroup::quadriceps, MuscleGroup::hamstrings}) {
      EXPECT_EQ(p.leftIntensity(g, theta), p.rightIntensity(g, theta + std::numbers::pi))
          << "theta " << theta / kDeg;
      if (p.leftIntensity(g, theta) > 0.0) ++left_on;
    }
  }
  EXPECT_EQ(left_on, 1000 + 1000);  // 100° of each window, both legs
  // the left quadriceps window is [120°, 220°): edges checked just inside and outside
  EXPECT_DOUBLE_EQ(p.leftIntensity(MuscleGroup::quadriceps, 120.001 * kDeg), 0.7);
  EXPECT_DOUBLE_EQ(p.leftIntensity(MuscleGroup::quadriceps, 119.999 * kDeg), 0.0);
  EXPECT_DOUBLE_EQ(p.leftIntensity(MuscleGroup::quadriceps, 219.999 * kDeg), 0.7);
  EXPECT_DOUBLE_EQ(p.leftIntensity(MuscleGroup::quadriceps, 220.001 * kDeg), 0.0);
  EXPECT_DOUBLE_EQ(p.leftIntensity(MuscleGroup::quadriceps, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(p.leftIntensity(MuscleGroup::hamstrings, 300.0 * kDeg), 1.0);
  EXPECT_DOUBLE_EQ(p.leftIntensity(MuscleGroup::hamstrings, 10.0 * kDeg), 1.0);
}

TEST(PatternFile, DefaultResourceLoads) {
  const auto result = fes::loadPattern(std::string(FES_RESOURCES_DIR) + "/patterns/default.json");
  ASSERT_TRUE(result.ok()) << result.error();
  const Pattern& p = result.value();
  EXPECT_EQ(p.name, "default");
  EXPECT_FALSE(p.description.empty());
  ASSERT_EQ(p.muscles.size(), 2u);
  ASSERT_NE(p.window(MuscleGroup::quadriceps), nullptr);
  ASSERT_NE(p.window(MuscleGroup::hamstrings), nullptr);
  EXPECT_EQ(fes::validatePattern(p, "x"), "");
  // the placeholder angles; the integrator tunes them, so only plausibility is fixed here:
  // quadriceps around the top of the stroke, hamstrings after the front of the stroke
  EXPECT_GT(p.rightIntensity(MuscleGroup::quadriceps, 0.0), 0.0);
  EXPECT_EQ(p.rightIntensity(MuscleGroup::quadriceps, 180.0 * kDeg), 0.0);
  EXPECT_EQ(p.rightIntensity(MuscleGroup::hamstrings, 0.0), 0.0);
}

TEST(PatternFile, ParsesFieldsAndDefaults) {
  const auto result =
      fes::parsePattern(patternJson(R"({"name": "quadriceps", "on_deg": 300, "off_deg": 40.5},
                     {"name": "gluteus_maximus", "on_deg": 10, "off_deg": 90, "intensity": 0.25})",
                                    R"("description": "d", )"),
                        "t");
  ASSERT_TRUE(result.ok()) << result.error();
  const Pattern& p = result.value();
  EXPECT_EQ(p.name, "t");
  EXPECT_EQ(p.description, "d");
  ASSERT_EQ(p.muscles.size(), 2u);
  EXPECT_EQ(p.muscles[0].muscle, MuscleGroup::quadriceps);
  EXPECT_EQ(p.muscles[0].on_deg, 300.0);
  EXPECT_EQ(p.muscles[0].off_deg, 40.5);
  EXPECT_EQ(p.muscles[0].intensity, 1.0);  // default
  EXPECT_EQ(p.muscles[1].muscle, MuscleGroup::gluteus_maximus);
  EXPECT_EQ(p.muscles[1].intensity, 0.25);
}

TEST(PatternFile, ThreeSixtyMeansZero) {
  const auto result = fes::parsePattern(
      patternJson(R"({"name": "hamstrings", "on_deg": 270, "off_deg": 360})"), "t");
  ASSERT_TRUE(result.ok()) << result.error();
  EXPECT_EQ(result->muscles[0].off_deg, 0.0);
  const std::string e =
      errorOf(patternJson(R"({"name": "hamstrings", "on_deg": 360, "off_deg": 0})"));
  EXPECT_NE(e.find("on_deg = off_deg = 0"), std::string::npos) << e;
}

TEST(PatternFile, Rejections) {
  struct Case {
    std::string text;
    std::string expected;
  };
  const std::string q = R"("name": "quadriceps")";
  const Case cases[] = {
      {R"({"name": "t", "muscles": []})", R"(missing required field "format")"},
      {R"({"format": "fescycle.pattern/3", "name": "t", "muscles": []})",
       R"(format = "fescycle.pattern/3" is not supported; expected "fescycle.pattern/1" or "fescycle.pattern/2")"},
      {R"({"format": "fescycle.setup/1", "name": "t", "muscles": []})", "is not supported"},
      {patternJson(""), "muscles must list at least one muscle window"},
      {R"({"format": "fescycle.pattern/1", "name": "t"})", R"(missing required field "muscles")"},
      {R"({"format": "fescycle.pattern/1", "muscles": []})", R"(missing required field "name")"},
      {patternJson("", R"("name2": 1, )"), R"(unknown field "name2")"},
      {patternJson("{" + q + R"(, "on": 1, "on_deg": 1, "off_deg": 2})"),
       R"(unknown field "muscles[0].on"; did you mean "muscles[0].on_deg"?)"},
      {patternJson(R"({"name": "quadricep", "on_deg": 1, "off_deg": 2})"),
       R"(muscles[0].name = "quadricep" is not a stimulated muscle group; did you mean "quadriceps"?)"},
      {patternJson("{" + q + R"(, "on_deg": 361, "off_deg": 2})"),
       "patterns/t.json: muscles[0].on_deg = 361 is outside the allowed range [0, 360] deg"},
      {patternJson("{" + q + R"(, "on_deg": 1, "off_deg": -0.5})"),
       "muscles[0].off_deg = -0.5 is outside the allowed range [0, 360] deg"},
      {patternJson("{" + q + R"(, "on_deg": "1", "off_deg": 2})"),
       "muscles[0].on_deg must be a number in [0, 360] deg, got string \"1\""},
      {patternJson("{" + q + R"(, "off_deg": 2})"),
       R"(missing required field "muscles[0].on_deg")"},
      {patternJson("{" + q + R"(, "on_deg": 1, "off_deg": 2, "intensity": 1.5})"),
       "muscles[0].intensity = 1.5 is outside the allowed range [0, 1]"},
      {patternJson("{" + q + R"(, "on_deg": 1, "off_deg": 2, "intensity": -0.1})"),
       "muscles[0].intensity = -0.1 is outside the allowed range [0, 1]"},
      {patternJson("{" + q + R"(, "on_deg": 40, "off_deg": 40})"),
       "muscles[0] (quadriceps): on_deg = off_deg = 40 deg is ambiguous"},
      {patternJson("{" + q + R"(, "on_deg": 300, "off_deg": 40}, {"name": "hamstrings",
                   "on_deg": 1, "off_deg": 2}, {)" +
                   q + R"(, "on_deg": 10, "off_deg": 20})"),
       R"(muscles[2].name = "quadriceps" repeats muscles[0]; a muscle may appear at most once)"},
      {patternJson("{" + q + R"(, "on_deg": 1, "on_deg": 5, "off_deg": 2})"),
       R"(field "muscles[0].on_deg" appears more than once)"},
      {patternJson("{" + q + R"(, "on_deg": 1, "off_deg": 2)"), "not valid JSON"},
      {patternJson("42"), "muscles[0] must be an object"},
  };
  for (const Case& c : cases) {
    const std::string e = errorOf(c.text);
    EXPECT_NE(e.find(c.expected), std::string::npos)
        << "message: " << e << "\nexpected: " << c.expected;
    EXPECT_EQ(e.rfind("patterns/t.json: ", 0), 0u) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << "one line: " << e;
  }
}

TEST(PatternFile, ValidateRejectsBadStructs) {
  Pattern p = twoMusclePattern();
  EXPECT_EQ(fes::validatePattern(p, "code"), "");
  p.muscles[1].off_deg = 360.0;  // the struct holds [0, 360): 360 must be written as 0
  EXPECT_NE(fes::validatePattern(p, "code").find("muscles[1].off_deg = 360 is outside the allowed "
                                                 "range [0, 360) deg"),
            std::string::npos);
  p.muscles[1].off_deg = std::nan("");
  EXPECT_NE(fes::validatePattern(p, "code").find("muscles[1].off_deg = nan"), std::string::npos);
  p = twoMusclePattern();
  p.name.clear();
  EXPECT_NE(fes::validatePattern(p, "code").find("name must not be empty"), std::string::npos);
}

TEST(PatternFile, RoundTripIsExactAndDeterministic) {
  Pattern p;
  p.name = "odd digits";
  p.description = "made by a test: \"quotes\" and ° survive";
  p.muscles = {{MuscleGroup::gluteus_maximus, 123.456789012345, 0.1 + 0.2, 1.0 / 3.0},
               {MuscleGroup::quadriceps, 359.99999999999994, 1e-9, 0.0}};
  ASSERT_EQ(fes::validatePattern(p, "x"), "");
  const std::string text = fes::toJson(p);
  const auto back = fes::parsePattern(text, "x");
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back.value(), p);
  EXPECT_EQ(fes::toJson(back.value()), text);
  // fixed key order
  EXPECT_LT(text.find("\"format\""), text.find("\"name\""));
  EXPECT_LT(text.find("\"name\""), text.find("\"description\""));
  EXPECT_LT(text.find("\"description\""), text.find("\"muscles\""));
  EXPECT_LT(text.find("\"on_deg\""), text.find("\"off_deg\""));
  EXPECT_LT(text.find("\"off_deg\""), text.find("\"intensity\""));

  const auto file = fes::loadPattern(std::string(FES_RESOURCES_DIR) + "/patterns/default.json");
  ASSERT_TRUE(file.ok()) << file.error();
  const auto again = fes::parsePattern(fes::toJson(file.value()), "x");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.value(), file.value());
}

TEST(PatternFile, MissingFileNamesThePath) {
  const auto result = fes::loadPattern("/nonexistent/p.json");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().rfind("/nonexistent/p.json: ", 0), 0u) << result.error();
}

}  // namespace

namespace {

// The ramp by hand: a window ON 100, OFF 200 (width 100) with a 20-degree ramp rises
// linearly from 0 at 100 to full at 120 and falls from full at 180 to 0 at 200.
TEST(PatternRamp, RisesAfterOnAndFallsBeforeOff) {
  const fes::StimulationWindow w{MuscleGroup::hamstrings, 100.0, 200.0, 0.8, 20.0};
  EXPECT_DOUBLE_EQ(fes::windowIntensity(w, 100.0), 0.0);
  EXPECT_DOUBLE_EQ(fes::windowIntensity(w, 105.0), 0.8 * 0.25);
  EXPECT_DOUBLE_EQ(fes::windowIntensity(w, 110.0), 0.8 * 0.5);
  EXPECT_DOUBLE_EQ(fes::windowIntensity(w, 120.0), 0.8);
  EXPECT_DOUBLE_EQ(fes::windowIntensity(w, 150.0), 0.8);
  EXPECT_DOUBLE_EQ(fes::windowIntensity(w, 190.0), 0.8 * 0.5);
  EXPECT_DOUBLE_EQ(fes::windowIntensity(w, 200.0), 0.0);
  EXPECT_DOUBLE_EQ(fes::windowIntensity(w, 99.0), 0.0);
  // across 0: ON 350, OFF 30 (width 40), ramp 10: full from 0 to 20
  const fes::StimulationWindow wrap{MuscleGroup::quadriceps, 350.0, 30.0, 1.0, 10.0};
  EXPECT_DOUBLE_EQ(fes::windowIntensity(wrap, 355.0), 0.5);
  EXPECT_DOUBLE_EQ(fes::windowIntensity(wrap, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(fes::windowIntensity(wrap, 25.0), 0.5);
  // a ramp longer than half the window is capped there: a triangle peaking mid-window
  const fes::StimulationWindow narrow{MuscleGroup::quadriceps, 0.0, 40.0, 1.0, 90.0};
  EXPECT_DOUBLE_EQ(fes::windowIntensity(narrow, 20.0), 1.0);
  EXPECT_DOUBLE_EQ(fes::windowIntensity(narrow, 10.0), 0.5);
  EXPECT_DOUBLE_EQ(fes::windowIntensity(narrow, 30.0), 0.5);
  // the legs: right at the crank angle, left half a turn later
  const Pattern p{"r", {w}, "", {}};
  EXPECT_DOUBLE_EQ(p.rightIntensity(MuscleGroup::hamstrings, 110 * kDeg), 0.8 * 0.5);
  EXPECT_NEAR(p.leftIntensity(MuscleGroup::hamstrings, 290 * kDeg), 0.8 * 0.5, 1e-12);
}

TEST(PatternFile, Version2HoldsRampsAndUnlinkedLegs) {
  // square linked windows stay format /1, so every learned pattern's file is unchanged
  Pattern p{"p", {{MuscleGroup::quadriceps, 300, 60, 1.0}}, "", {}};
  EXPECT_NE(fes::toJson(p).find("\"fescycle.pattern/1\""), std::string::npos);
  EXPECT_EQ(fes::toJson(p).find("ramp_deg"), std::string::npos);
  p.muscles[0].ramp_deg = 15.0;
  p.left_muscles = {{MuscleGroup::quadriceps, 310, 70, 0.9, 5.0}};
  const std::string text = fes::toJson(p);
  EXPECT_NE(text.find("\"fescycle.pattern/2\""), std::string::npos);
  const auto back = fes::parsePattern(text, "x");
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back.value(), p);
  EXPECT_EQ(fes::toJson(back.value()), text);
  // /1 refuses the /2 fields, naming the format that allows them
  EXPECT_NE(errorOf(patternJson(R"({"name": "quadriceps", "on_deg": 1, "off_deg": 9,
                                    "ramp_deg": 3})"))
                .find("needs \"format\": \"fescycle.pattern/2\""),
            std::string::npos);
  EXPECT_NE(errorOf(patternJson(R"({"name": "quadriceps", "on_deg": 1, "off_deg": 9})",
                                R"("left_muscles": [], )"))
                .find("needs \"format\": \"fescycle.pattern/2\""),
            std::string::npos);
  const auto v2 = [](const std::string& body) {
    return R"({"format": "fescycle.pattern/2", "name": "t", )" + body + "}";
  };
  EXPECT_EQ(errorOf(v2(R"("muscles": [{"name": "quadriceps", "on_deg": 1, "off_deg": 9,
                          "ramp_deg": 91}])")),
            "patterns/t.json: muscles[0].ramp_deg = 91 is outside the allowed range [0, 90] deg");
  EXPECT_EQ(errorOf(v2(R"("muscles": [{"name": "quadriceps", "on_deg": 1, "off_deg": 9}],
                          "left_muscles": [{"name": "quadriceps", "on_deg": 400, "off_deg": 9}])")),
            "patterns/t.json: left_muscles[0].on_deg = 400 is outside the allowed range [0, 360] "
            "deg");
  EXPECT_NE(errorOf(v2(R"("muscles": [{"name": "quadriceps", "on_deg": 1, "off_deg": 9}],
                          "left_muscles": [])"))
                .find("left_muscles is empty"),
            std::string::npos);
}

}  // namespace
