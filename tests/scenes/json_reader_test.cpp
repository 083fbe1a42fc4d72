#include "scenes/json_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/eigen_matchers.h"

namespace palletlab::scenes {
namespace {

using ::testing::HasSubstr;
using testing::IsNear;

struct Example {
  double size_mm = 1.0;
  int count = 2;
  std::string name = "x";
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
};

Example ReadExample(const std::string& text) {
  const nlohmann::json root = ParseJsonText(text, "example.json");
  Example e;
  JsonObjectReader(root, {"example.json", ""})
      .Optional("size_mm", e.size_mm)
      .Optional("count", e.count)
      .Optional("name", e.name)
      .Optional("axis", e.axis)
      .Finish();
  return e;
}

std::string ErrorOf(const std::string& text) {
  try {
    ReadExample(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(JsonObjectReader, MissingKeysKeepDefaults) {
  const Example e = ReadExample(R"({"count": 5})");
  EXPECT_EQ(e.count, 5);
  EXPECT_EQ(e.size_mm, 1.0);
  EXPECT_EQ(e.name, "x");
}

TEST(JsonObjectReader, UnknownKeyIsAnErrorNamingFilePathAndKnownKeys) {
  const std::string error = ErrorOf(R"({"sise_mm": 3})");
  EXPECT_THAT(error, HasSubstr("example.json: /sise_mm: unknown key 'sise_mm'"));
  EXPECT_THAT(error, HasSubstr("size_mm"));
}

TEST(JsonObjectReader, WrongTypesNameTheExpectedType) {
  EXPECT_THAT(ErrorOf(R"({"size_mm": "3"})"),
              HasSubstr("/size_mm: expected a number, got a string"));
  EXPECT_THAT(ErrorOf(R"({"count": 2.5})"), HasSubstr("/count: expected an integer, got a number"));
  EXPECT_THAT(ErrorOf(R"({"axis": [0, 1]})"),
              HasSubstr("/axis: expected an array of 3 numbers, got an array of 2"));
  EXPECT_THAT(ErrorOf(R"({"axis": [0, "a", 1]})"), HasSubstr("/axis/1: expected a number"));
  EXPECT_THAT(ErrorOf(R"([1, 2])"),
              HasSubstr("example.json: top level: expected an object, got an array"));
}

TEST(JsonObjectReader, SyntaxErrorsNameTheFileAndOffset) {
  EXPECT_THAT(ErrorOf(R"({"count": )"), HasSubstr("example.json: not valid JSON (byte"));
}

TEST(JsonLocation, PointerTokensAreEscaped) {
  const JsonLocation at{"f.json", ""};
  EXPECT_EQ(at.Child("a/b").Child("c~d").Child(3).Describe(), "f.json: /a~1b/c~0d/3");
}

TEST(ReadJsonValue, IsometryRoundTripsAndRejectsNonRotations) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.rotate(Eigen::AngleAxisd(0.123456789, Eigen::Vector3d(1, 2, 3).normalized()));
  pose.translation() << 1.0 / 3.0, -2e-7, 650.0;
  Eigen::Isometry3d back;
  ReadJsonValue(nlohmann::json::parse(ToJson(pose).dump()), {"t.json", ""}, back);
  EXPECT_EQ(back.matrix(), pose.matrix());  // exact: doubles are written with round-trip precision

  nlohmann::json scaled = ToJson(pose);
  scaled["R"][0] = 2.0;
  EXPECT_THROW(ReadJsonValue(scaled, {"t.json", ""}, back), std::runtime_error);
}

TEST(JsonObjectReader, ChoicesListTheAllowedValues) {
  const nlohmann::json root = nlohmann::json::parse(R"({"type": "tub"})");
  std::string type = "tube";
  try {
    JsonObjectReader(root, {"s.json", ""}).OptionalChoice("type", type, {"tube", "point"});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("s.json: /type: unknown value 'tub' (expected one of: tube, point)"));
  }
}

TEST(ParseJsonText, AKeyGivenTwiceInOneObjectIsAnErrorNamingItsPlace) {
  const auto error = [](const std::string& text) {
    try {
      ParseJsonText(text, "twice.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error(R"({"render": {"samples_per_pixel": 4}, "render": {"samples_per_pixel": 8}})"),
            "twice.json: /: the key 'render' is given twice");
  EXPECT_EQ(error(R"({"base": {"parts": [{"part": "pin", "part": "spool"}]}})"),
            "twice.json: /base/parts/*: the key 'part' is given twice");
  // The same key in different objects, and in sibling objects of an array, is fine.
  EXPECT_EQ(error(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 1}, {"x": 2}]})"), "(no error)");
  EXPECT_EQ(ParseJsonText(R"({"a": {"x": 1}, "c": [{"x": 1}, {"x": 2}]})", "ok.json")["c"][1]["x"],
            2);
  EXPECT_THAT(error(R"({"n": 1e400})"), HasSubstr("twice.json: a number out of range"));
}

}  // namespace
}  // namespace palletlab::scenes
