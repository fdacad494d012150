// JsonReader and readJsonFile: every failure is an InputError naming the file and the JSON pointer of the
// offending value, with a message that says what was expected.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "core/Error.h"
#include "core/JsonReader.h"
#include "TestSupport.h"

namespace ml {
namespace {

namespace fs = std::filesystem;
using JsonTempDir = test::TempDir;
using test::expectInputError;



TEST(ReadJsonFile, ParsesWithComments) {
  JsonTempDir dir;
  const auto p = dir.write("ok.json", "// a comment\n{\"a\": [1, 2] /* inline */}\n");
  const Json j = readJsonFile(p);
  EXPECT_EQ(j.at("a").size(), 2u);
}

TEST(ReadJsonFile, MissingFileNamesIt) {
  JsonTempDir dir;
  const fs::path p = fs::temp_directory_path() / "ml_json_test_does_not_exist.json";
  const InputError e = expectInputError([&] { readJsonFile(p); });
  EXPECT_EQ(e.file(), p.string());
  EXPECT_HAS(e.message(), "cannot open");
}

TEST(ReadJsonFile, SyntaxErrorNamesFileLineAndColumn) {
  JsonTempDir dir;
  // Line 3 is `  "b" 2`: the '2' (column 7) is where a ':' was expected.
  const auto p = dir.write("bad.json", "{\n  \"a\": 1,\n  \"b\" 2\n}\n");
  const InputError e = expectInputError([&] { readJsonFile(p); });
  EXPECT_EQ(e.file(), p.string());
  EXPECT_EQ(e.jsonPath(), "");
  EXPECT_HAS(e.message(), "line 3, column 7");
  EXPECT_HAS(e.message(), "invalid JSON");
  EXPECT_HAS(std::string(e.what()), p.string() + ": line 3, column 7");
}

TEST(ReadJsonFile, SyntaxErrorOnFirstLine) {
  JsonTempDir dir;
  // The second ',' is the 13th character.
  const auto p = dir.write("bad.json", "{\"a\": [1, 2,, 3]}");
  const InputError e = expectInputError([&] { readJsonFile(p); });
  EXPECT_HAS(e.message(), "line 1, column 13");
  EXPECT_HAS(e.message(), "syntax error");
}

TEST(JsonReader, AllowOnlyKeysNamesUnknownKeyPointer) {
  const Json j = Json::parse(R"({"obj": {"good": 1, "bad": 2}})");
  JsonReader r(j, "f.json");
  r.allowOnlyKeys({"obj"});
  const InputError e = expectInputError([&] { r.at("obj").allowOnlyKeys({"good"}); });
  EXPECT_EQ(e.file(), "f.json");
  EXPECT_EQ(e.jsonPath(), "/obj/bad");
  EXPECT_HAS(e.message(), "unknown key");
  EXPECT_HAS(e.message(), "good");
  EXPECT_EQ(std::string(e.what()), "f.json: /obj/bad: " + e.message());
}

TEST(JsonReader, AllowOnlyKeysEscapesSlashAndTilde) {
  const Json j = Json::parse(R"({"a": {"x/y": 1}, "b": {"m~n": 2}})");
  JsonReader r(j, "f.json");
  EXPECT_EQ(expectInputError([&] { r.at("a").allowOnlyKeys({"z"}); }).jsonPath(), "/a/x~1y");
  EXPECT_EQ(expectInputError([&] { r.at("b").allowOnlyKeys({"z"}); }).jsonPath(), "/b/m~0n");
  EXPECT_EQ(r.at("a").at("x/y").path(), "/a/x~1y");
  EXPECT_EQ(jsonPointerEscape("a~/b"), "a~0~1b");
}

TEST(JsonReader, AllowOnlyKeysOnNonObject) {
  const Json j = Json::parse(R"({"a": [1]})");
  JsonReader r(j, "f.json");
  const InputError e = expectInputError([&] { r.at("a").allowOnlyKeys({"x"}); });
  EXPECT_EQ(e.jsonPath(), "/a");
  EXPECT_HAS(e.message(), "expected an object, got an array");
}

TEST(JsonReader, AsNumbersCountErrors) {
  const Json j = Json::parse(R"({"two": [1, 2], "three": [1, 2, 3], "str": [1, "x", 3], "num": 5})");
  JsonReader r(j, "f.json");
  const auto v = r.at("three").asVec3();
  EXPECT_EQ(v, glm::vec3(1, 2, 3));
  InputError e = expectInputError([&] { r.at("two").asVec3(); });
  EXPECT_EQ(e.jsonPath(), "/two");
  EXPECT_EQ(e.message(), "expected 3 numbers");
  e = expectInputError([&] { r.at("str").asNumbers(3); });
  EXPECT_EQ(e.jsonPath(), "/str");
  EXPECT_EQ(e.message(), "expected 3 numbers");
  e = expectInputError([&] { r.at("num").asNumbers(3); });
  EXPECT_EQ(e.message(), "expected 3 numbers");
  e = expectInputError([&] { r.at("three").asVec4(); });
  EXPECT_EQ(e.message(), "expected 4 numbers");
  EXPECT_EQ(r.at("two").asVec2(), glm::vec2(1, 2));
}

TEST(JsonReader, AsIntRejectsFractionsAndRanges) {
  const Json j = Json::parse(R"({"half": 1.5, "two": 2, "twof": 2.0, "neg": -3, "s": "4"})");
  JsonReader r(j, "f.json");
  InputError e = expectInputError([&] { r.at("half").asInt(0, 10); });
  EXPECT_EQ(e.jsonPath(), "/half");
  EXPECT_HAS(e.message(), "expected an integer");
  EXPECT_EQ(r.at("two").asInt(0, 10), 2);
  EXPECT_EQ(r.at("twof").asInt(0, 10), 2);
  EXPECT_EQ(r.at("two").asInt(2, 2), 2);  // inclusive
  e = expectInputError([&] { r.at("neg").asInt(0, 10); });
  EXPECT_EQ(e.jsonPath(), "/neg");
  EXPECT_HAS(e.message(), "out of range [0, 10]");
  e = expectInputError([&] { r.at("two").asInt(3, 10); });
  EXPECT_HAS(e.message(), "value 2 out of range [3, 10]");
  e = expectInputError([&] { r.at("s").asInt(0, 10); });
  EXPECT_HAS(e.message(), "expected an integer, got a string");
}

TEST(JsonReader, NumberRangesAndPositive) {
  const Json j = Json::parse(R"({"x": 0.5, "zero": 0, "neg": -1, "b": true})");
  JsonReader r(j, "f.json");
  EXPECT_DOUBLE_EQ(r.at("x").asNumber(0.0, 1.0), 0.5);
  EXPECT_DOUBLE_EQ(r.at("x").asNumber(0.5, 0.5), 0.5);
  InputError e = expectInputError([&] { r.at("x").asNumber(0.6, 1.0); });
  EXPECT_EQ(e.jsonPath(), "/x");
  EXPECT_HAS(e.message(), "out of range [0.6, 1]");
  EXPECT_DOUBLE_EQ(r.at("x").asPositive(), 0.5);
  e = expectInputError([&] { r.at("zero").asPositive(); });
  EXPECT_HAS(e.message(), "expected a positive number");
  e = expectInputError([&] { r.at("neg").asPositive(); });
  EXPECT_EQ(e.jsonPath(), "/neg");
  e = expectInputError([&] { r.at("b").asNumber(); });
  EXPECT_HAS(e.message(), "expected a number, got a boolean");
}

TEST(JsonReader, AsEnumListsChoices) {
  const Json j = Json::parse(R"({"mode": "fast", "other": "slow", "n": 3})");
  JsonReader r(j, "f.json");
  EXPECT_EQ(r.at("mode").asEnum({"fast", "slow"}), "fast");
  const InputError e = expectInputError([&] { r.at("other").asEnum({"fast", "medium"}); });
  EXPECT_EQ(e.jsonPath(), "/other");
  EXPECT_HAS(e.message(), "unknown value \"slow\"");
  EXPECT_HAS(e.message(), "fast, medium");
  EXPECT_HAS(expectInputError([&] { r.at("n").asEnum({"a"}); }).message(), "expected a string");
}

TEST(JsonReader, MissingKeyMessage) {
  const Json j = Json::parse(R"({"outer": {"inner": {}}})");
  JsonReader r(j, "scene.json");
  InputError e = expectInputError([&] { r.at("outer").at("inner").at("size"); });
  EXPECT_EQ(e.file(), "scene.json");
  EXPECT_EQ(e.jsonPath(), "/outer/inner");
  EXPECT_EQ(e.message(), "missing required key \"size\"");
  // At the root the path is "/".
  e = expectInputError([&] { r.at("nothing"); });
  EXPECT_EQ(e.jsonPath(), "/");
  EXPECT_FALSE(r.find("nothing").has_value());
  EXPECT_TRUE(r.has("outer"));
}

TEST(JsonReader, ArraysIndexPathsAndBounds) {
  const Json j = Json::parse(R"({"list": [{"v": 1}, {"v": "x"}]})");
  JsonReader r(j, "f.json");
  EXPECT_EQ(r.at("list").size(), 2u);
  const InputError e = expectInputError([&] { r.at("list").at(size_t(1)).at("v").asNumber(); });
  EXPECT_EQ(e.jsonPath(), "/list/1/v");
  EXPECT_HAS(expectInputError([&] { r.at("list").at(size_t(2)); }).message(), "out of range");
  EXPECT_HAS(expectInputError([&] { r.at("list").at(size_t(0)).size(); }).message(),
              "expected an array, got an object");
}

TEST(JsonReader, Int2AndDefaults) {
  const Json j = Json::parse(R"({"size": [256, 128], "bad": [1, 2.5], "short": [1], "flag": false, "s": "t"})");
  JsonReader r(j, "f.json");
  EXPECT_EQ(r.at("size").asInt2(1, 1024), glm::ivec2(256, 128));
  EXPECT_EQ(expectInputError([&] { r.at("bad").asInt2(1, 1024); }).jsonPath(), "/bad/1");
  EXPECT_EQ(expectInputError([&] { r.at("short").asInt2(1, 1024); }).message(), "expected 2 integers");
  EXPECT_EQ(expectInputError([&] { r.at("size").asInt2(1, 200); }).jsonPath(), "/size/0");
  EXPECT_FALSE(r.boolean("flag", true));
  EXPECT_TRUE(r.boolean("missing", true));
  EXPECT_DOUBLE_EQ(r.number("missing", 4.5), 4.5);
  EXPECT_EQ(r.string("s", "d"), "t");
  EXPECT_EQ(r.string("missing", "d"), "d");
  EXPECT_EQ(r.vec3("missing", glm::vec3(1)), glm::vec3(1));
  EXPECT_EQ(expectInputError([&] { r.string("flag", ""); }).jsonPath(), "/flag");
}

TEST(InputError, FormatsWhat) {
  EXPECT_STREQ(InputError("a.json", "/x", "bad").what(), "a.json: /x: bad");
  EXPECT_STREQ(InputError("", "/x", "bad").what(), "/x: bad");
  EXPECT_STREQ(InputError("a.json", "", "bad").what(), "a.json: bad");
  EXPECT_STREQ(InputError("", "", "bad").what(), "bad");
}

}  // namespace
}  // namespace ml
