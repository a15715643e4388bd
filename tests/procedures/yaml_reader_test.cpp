// The YAML reader of every input file: each problem at its FILE:LINE:COL, worded one way, and
// reading carries on after it.
#include "procedures/yaml_reader/yaml_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hilt::yaml_reader {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// The problems recorded so far (empty when none).
std::vector<std::string> problems_of(const YamlReader& r) {
  try {
    r.throw_if_problems();
  } catch (const InputFileError& e) {
    return e.problems();
  }
  return {};
}

YAML::Node load(YamlReader& r, std::string_view text) {
  const std::optional<YAML::Node> root = r.load(text);
  EXPECT_TRUE(root.has_value()) << text;
  return root.value_or(YAML::Node());
}

enum class Colour { kRed, kGreen, kBlue };
constexpr std::array<Choice<Colour>, 3> kColours = {
    {{"red", Colour::kRed}, {"green", Colour::kGreen}, {"blue", Colour::kBlue}}};

TEST(YamlReader, SyntaxErrorKeepsTheParsersPosition) {
  YamlReader r("f.yaml", "the file");
  EXPECT_FALSE(r.load("a: [1, 2\n").has_value());
  EXPECT_THAT(problems_of(r), ElementsAre(HasSubstr("f.yaml:2:1: YAML syntax: ")));
}

TEST(YamlReader, UnknownAndDuplicateFieldsAtTheirKeys) {
  YamlReader r("f.yaml", "the file");
  const YAML::Node root = load(r, "b: 1\nzz: 2\nb: 3\n");
  EXPECT_TRUE(r.mapping(root, "", {"b", "a"}));
  EXPECT_THAT(problems_of(r),
              ElementsAre("f.yaml:2:1: unknown field 'zz' in the file (known: a, b)",
                          "f.yaml:3:1: duplicate field 'b' in the file"));
}

TEST(YamlReader, MissingRequiredFieldAtTheMapping) {
  YamlReader r("f.yaml", "the file");
  const YAML::Node root = load(r, "x: 1\nsection:\n  a: 1\n");
  double value = 7;
  EXPECT_FALSE(r.read(root["section"], "b", "section", value, kAnyNumber, Need::kRequired));
  EXPECT_FALSE(r.read(root["section"], "c", "section", value, kAnyNumber));  // optional: silent
  EXPECT_EQ(value, 7);                                                       // default kept
  EXPECT_THAT(problems_of(r), ElementsAre("f.yaml:3:3: section needs the field 'b'"));
}

TEST(YamlReader, KeyWithNothingIsAMappingWithoutFields) {
  YamlReader r("f.yaml", "the file");
  const YAML::Node root = load(r, "a: 1\nsection:\n");
  const YAML::Node section = r.field(root, "section", "", Need::kRequired);
  EXPECT_TRUE(r.mapping(section, "section", {"b"}));
  int value = 0;
  EXPECT_FALSE(r.read(section, "b", "section", value, {0, 9}, Need::kRequired));
  // At the key: yaml-cpp places an empty value where the next token starts (the end, here).
  EXPECT_THAT(problems_of(r), ElementsAre("f.yaml:2:1: section needs the field 'b'"));
}

TEST(YamlReader, NumbersWithRangeUnitAndSource) {
  YamlReader r("f.yaml", "the file");
  const YAML::Node root = load(r, "a: 61\nb: ten\nc: [1]\nd: .nan\ne: 12.5\n");
  double value = 0;
  const Range rate{0.1, 60, "deg/s", "ICD SET_SCHEME"};
  EXPECT_FALSE(r.read(root, "a", "", value, rate));
  EXPECT_FALSE(r.read(root, "b", "", value, rate));
  EXPECT_FALSE(r.read(root, "c", "", value, rate));
  EXPECT_FALSE(r.read(root, "d", "", value, rate));
  EXPECT_TRUE(r.read(root, "e", "", value, rate));
  EXPECT_DOUBLE_EQ(value, 12.5);
  EXPECT_THAT(
      problems_of(r),
      ElementsAre("f.yaml:1:4: a = 61 deg/s is outside 0.1 .. 60 deg/s (ICD SET_SCHEME)",
                  "f.yaml:2:4: b must be a number, not 'ten'", "f.yaml:3:4: c must be a number",
                  "f.yaml:4:4: d must be a number, not '.nan'"));
}

TEST(YamlReader, WholeNumbersAcceptHexAndExponentsButNotFractions) {
  YamlReader r("f.yaml", "the file");
  const YAML::Node root = load(r, "hex: 0x66\nexp: 1e3\nfrac: 2.5\nbig: 70000\n");
  int hex = 0, exp = 0, frac = 0, big = 0;
  EXPECT_TRUE(r.read(root, "hex", "m", hex, {0, 65535}));
  EXPECT_TRUE(r.read(root, "exp", "m", exp, {0, 65535}));
  EXPECT_FALSE(r.read(root, "frac", "m", frac, {0, 65535}));
  EXPECT_FALSE(r.read(root, "big", "m", big, {0, 65535}));
  EXPECT_EQ(hex, 0x66);
  EXPECT_EQ(exp, 1000);
  EXPECT_THAT(problems_of(r), ElementsAre("f.yaml:3:7: m.frac must be a whole number, not '2.5'",
                                          "f.yaml:4:6: m.big = 70000 is outside 0 .. 65535"));
}

TEST(YamlReader, BooleansTextsAndChoices) {
  YamlReader r("f.yaml", "the file");
  const YAML::Node root = load(r, "flag: maybe\nname: ''\ncolour: mauve\nok: green\n");
  bool flag = false;
  std::string name = "kept";
  Colour colour = Colour::kRed;
  EXPECT_FALSE(r.read(root, "flag", "", flag));
  EXPECT_FALSE(r.read(root, "name", "", name));
  EXPECT_FALSE(r.read(root, "colour", "", colour, kColours));
  EXPECT_TRUE(r.read(root, "ok", "", colour, kColours));
  EXPECT_EQ(colour, Colour::kGreen);
  EXPECT_EQ(name, "kept");
  EXPECT_THAT(problems_of(r),
              ElementsAre("f.yaml:1:7: flag must be true or false, not 'maybe'",
                          "f.yaml:2:7: name must be a non-empty text",
                          "f.yaml:3:9: colour must be red, green or blue, not 'mauve'"));
}

TEST(YamlReader, NotAMappingIsOneProblemAndNoCrash) {
  YamlReader r("f.yaml", "the file");
  const YAML::Node root = load(r, "section: 3\n");
  EXPECT_FALSE(r.mapping(root["section"], "section", {"a"}));
  double value = 0;
  // Indexing a scalar would throw in yaml-cpp: the reader reports nothing more.
  EXPECT_FALSE(r.read(root["section"], "a", "section", value, kAnyNumber, Need::kRequired));
  EXPECT_THAT(problems_of(r), ElementsAre("f.yaml:1:10: section must be a mapping of fields"));
}

TEST(YamlReader, UnreadableFileNamesItself) {
  try {
    read_input_file("/nonexistent/x.yaml", "thing file");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/x.yaml: cannot open thing file");
  }
}

}  // namespace
}  // namespace hilt::yaml_reader
