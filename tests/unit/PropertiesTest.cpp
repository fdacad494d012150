// Properties and Settings: typed validation, the --set syntax, settings JSON objects (flat, grouped, bare
// render keys), merging and toJson. Errors are InputErrors naming the source file and JSON path.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/Error.h"
#include "core/Properties.h"
#include "render/BuiltinProperties.h"
#include "TestSupport.h"

namespace ml {
namespace {

using nlohmann::json;
using test::expectInputError;


// A small registry with one property of each type.
const PropertyRegistry& localRegistry() {
  static const PropertyRegistry registry = [] {
    PropertyRegistry r;
    r.addBool("pass.enabled", true, "on/off");
    r.addInt("pass.count", 4, 1, 16, "taps", "a count");
    r.addFloat("pass.scale", 0.5, 0.0, 2.0, "m", "a length");
    r.addEnum("pass.mode", "fast", {"fast", "slow", "very slow"}, "a mode");
    r.addInt2("render.size", {64, 32}, 1, 4096, "pixels", "size");
    r.addInt("render.seed", 7, 0, 100, "", "seed");
    return r;
  }();
  return registry;
}

TEST(PropertyRegistry, FindAndGroups) {
  const auto& r = localRegistry();
  ASSERT_NE(r.find("pass.count"), nullptr);
  EXPECT_EQ(r.find("pass.count")->type, PropertyType::Int);
  EXPECT_EQ(r.find("pass.count")->unit, "taps");
  EXPECT_EQ(r.find("pass.nothing"), nullptr);
  EXPECT_EQ(r.groups(), (std::vector<std::string>{"pass", "render"}));
}

TEST(PropertyRegistry, RejectsBadRegistrations) {
  PropertyRegistry r;
  r.addBool("a.b", false, "");
  EXPECT_THROW(r.addBool("a.b", true, ""), RuntimeError);
  EXPECT_THROW(r.addInt("nogroup", 1, 0, 2, "", ""), RuntimeError);
}

TEST(Settings, DefaultsWhenUnset) {
  Settings s(localRegistry());
  EXPECT_TRUE(s.getBool("pass.enabled"));
  EXPECT_EQ(s.getInt("pass.count"), 4);
  EXPECT_FLOAT_EQ(s.getFloat("pass.scale"), 0.5f);
  EXPECT_EQ(s.getEnum("pass.mode"), "fast");
  EXPECT_EQ(s.getInt2("render.size"), glm::ivec2(64, 32));
  EXPECT_FALSE(s.has("pass.count"));
  EXPECT_THROW(s.getInt("pass.nothing"), RuntimeError);
  EXPECT_THROW(s.getFloat("pass.count"), RuntimeError);  // wrong type
}

TEST(Settings, BoolValidates) {
  Settings s(localRegistry());
  s.set("pass.enabled", false);
  EXPECT_FALSE(s.getBool("pass.enabled"));
  EXPECT_TRUE(s.has("pass.enabled"));
  const InputError e = expectInputError([&] { s.set("pass.enabled", 1, "a.json", "/settings/pass.enabled"); });
  EXPECT_EQ(e.file(), "a.json");
  EXPECT_EQ(e.jsonPath(), "/settings/pass.enabled");
  EXPECT_HAS(e.message(), "pass.enabled: expected true or false");
}

TEST(Settings, IntValidatesTypeAndRange) {
  Settings s(localRegistry());
  s.set("pass.count", 16);
  EXPECT_EQ(s.getInt("pass.count"), 16);
  s.set("pass.count", 3.0);  // integral float is fine
  EXPECT_EQ(s.getInt("pass.count"), 3);
  EXPECT_HAS(expectInputError([&] { s.set("pass.count", 1.5); }).message(), "expected an integer");
  EXPECT_HAS(expectInputError([&] { s.set("pass.count", "2"); }).message(), "expected an integer");
  const InputError e = expectInputError([&] { s.set("pass.count", 17); });
  EXPECT_HAS(e.message(), "value 17 out of range [1, 16] taps");
  EXPECT_HAS(expectInputError([&] { s.set("pass.count", 0); }).message(), "out of range");
  EXPECT_EQ(s.getInt("pass.count"), 3);  // a failed set leaves the old value
}

TEST(Settings, FloatValidatesRange) {
  Settings s(localRegistry());
  s.set("pass.scale", 2);
  EXPECT_FLOAT_EQ(s.getFloat("pass.scale"), 2.0f);
  s.set("pass.scale", 0.25);
  EXPECT_FLOAT_EQ(s.getFloat("pass.scale"), 0.25f);
  EXPECT_HAS(expectInputError([&] { s.set("pass.scale", 2.5); }).message(), "value 2.5 out of range [0, 2] m");
  EXPECT_HAS(expectInputError([&] { s.set("pass.scale", -0.1); }).message(), "out of range");
  EXPECT_HAS(expectInputError([&] { s.set("pass.scale", true); }).message(), "expected a number");
}

TEST(Settings, EnumValidatesChoices) {
  Settings s(localRegistry());
  s.set("pass.mode", "very slow");
  EXPECT_EQ(s.getEnum("pass.mode"), "very slow");
  const InputError e = expectInputError([&] { s.set("pass.mode", "medium"); });
  EXPECT_HAS(e.message(), "unknown value \"medium\"");
  EXPECT_HAS(e.message(), "\"fast\", \"slow\", \"very slow\"");
  EXPECT_HAS(expectInputError([&] { s.set("pass.mode", 1); }).message(), "expected a string");
}

TEST(Settings, Int2Validates) {
  Settings s(localRegistry());
  s.set("render.size", json::array({128, 256}));
  EXPECT_EQ(s.getInt2("render.size"), glm::ivec2(128, 256));
  EXPECT_HAS(expectInputError([&] { s.set("render.size", json::array({1})); }).message(), "expected 2 integers");
  EXPECT_HAS(expectInputError([&] { s.set("render.size", 5); }).message(), "expected 2 integers");
  EXPECT_HAS(expectInputError([&] { s.set("render.size", json::array({0, 5})); }).message(), "out of range");
  EXPECT_HAS(expectInputError([&] { s.set("render.size", json::array({5, 1.5})); }).message(),
             "expected an integer");
}

TEST(Settings, UnknownKey) {
  Settings s(localRegistry());
  const InputError e = expectInputError([&] { s.set("pass.nothing", 1, "f.json", "/p"); });
  EXPECT_EQ(e.file(), "f.json");
  EXPECT_EQ(e.jsonPath(), "/p");
  EXPECT_HAS(e.message(), "unknown setting \"pass.nothing\"");
}

TEST(SettingsFromString, BuiltinKeys) {
  Settings s(builtinProperties());
  s.setFromString("render.size=256x256");
  EXPECT_EQ(s.getInt2("render.size"), glm::ivec2(256, 256));
  s.setFromString("render.size=[320,200]");
  EXPECT_EQ(s.getInt2("render.size"), glm::ivec2(320, 200));
  s.setFromString("render.size=[256,256]");
  EXPECT_EQ(s.getInt2("render.size"), glm::ivec2(256, 256));
  s.setFromString("direct.pcf_radius=2");
  EXPECT_EQ(s.getInt("direct.pcf_radius"), 2);
  s.setFromString("tonemap.view=ACES SDR");
  EXPECT_EQ(s.getEnum("tonemap.view"), "ACES SDR");
  s.setFromString("direct.shadows=false");
  EXPECT_FALSE(s.getBool("direct.shadows"));
  s.setFromString("tonemap.exposure=-1.5");
  EXPECT_FLOAT_EQ(s.getFloat("tonemap.exposure"), -1.5f);
}

TEST(SettingsFromString, Errors) {
  Settings s(builtinProperties());
  InputError e = expectInputError([&] { s.setFromString("x=1"); });
  EXPECT_EQ(e.file(), "--set");
  EXPECT_HAS(e.message(), "unknown setting \"x\"");
  e = expectInputError([&] { s.setFromString("direct.pcf_radius=abc"); });
  EXPECT_EQ(e.file(), "--set");
  EXPECT_HAS(e.message(), "direct.pcf_radius");
  EXPECT_HAS(e.message(), "abc");
  e = expectInputError([&] { s.setFromString("direct.pcf_radius", "hotkey"); });
  EXPECT_EQ(e.file(), "hotkey");
  EXPECT_HAS(e.message(), "expected pass.key=value");
  EXPECT_HAS(expectInputError([&] { s.setFromString("=3"); }).message(), "expected pass.key=value");
  EXPECT_HAS(expectInputError([&] { s.setFromString("direct.pcf_radius=99"); }).message(), "out of range");
  EXPECT_HAS(expectInputError([&] { s.setFromString("render.size=256x"); }).message(), "expected WxH");
  EXPECT_HAS(expectInputError([&] { s.setFromString("tonemap.view=ACES"); }).message(), "unknown value");
  EXPECT_HAS(expectInputError([&] { s.setFromString("direct.shadows=yes"); }).message(), "cannot read value");
  EXPECT_FALSE(s.has("direct.pcf_radius"));
}

TEST(SettingsFromJson, FlatGroupedAndBare) {
  Settings s(builtinProperties());
  s.setFromJson(json::parse(R"({"direct.pcf_radius": 3, "light_shadow": {"resolution": 256},
                                "size": [100, 50], "seed": 9})"),
                "scene.json", "/render", "render");
  EXPECT_EQ(s.getInt("direct.pcf_radius"), 3);
  EXPECT_EQ(s.getInt("light_shadow.resolution"), 256);
  EXPECT_EQ(s.getInt2("render.size"), glm::ivec2(100, 50));
  EXPECT_EQ(s.getInt("render.seed"), 9);
  s.setFromJson(json::parse(R"({"render": {"size": [8, 8]}, "tonemap.view": "ACES SDR"})"), "c.json", "/settings");
  EXPECT_EQ(s.getInt2("render.size"), glm::ivec2(8, 8));
  EXPECT_EQ(s.getEnum("tonemap.view"), "ACES SDR");
}

TEST(SettingsFromJson, ErrorsCarryFileAndPath) {
  Settings s(builtinProperties());
  // Bare keys are refused without a bare group.
  InputError e = expectInputError([&] { s.setFromJson(json::parse(R"({"size": [1, 1]})"), "c.json", "/settings"); });
  EXPECT_EQ(e.file(), "c.json");
  EXPECT_EQ(e.jsonPath(), "/settings/size");
  EXPECT_HAS(e.message(), "unknown setting \"size\"");
  // Unknown group.
  e = expectInputError([&] { s.setFromJson(json::parse(R"({"bogus": {"x": 1}})"), "c.json", "/settings"); });
  EXPECT_EQ(e.jsonPath(), "/settings/bogus");
  // Unknown key in a known group.
  e = expectInputError([&] { s.setFromJson(json::parse(R"({"direct": {"nope": 1}})"), "c.json", "/settings"); });
  EXPECT_EQ(e.jsonPath(), "/settings/direct/nope");
  EXPECT_HAS(e.message(), "unknown setting \"direct.nope\"");
  // Bad value, nested and flat.
  e = expectInputError([&] { s.setFromJson(json::parse(R"({"direct": {"pcf_radius": 1.5}})"), "c.json", ""); });
  EXPECT_EQ(e.jsonPath(), "/direct/pcf_radius");
  EXPECT_HAS(e.message(), "direct.pcf_radius: expected an integer");
  e = expectInputError(
      [&] { s.setFromJson(json::parse(R"({"direct.pcf_radius": 100})"), "c.json", "/frames/2/settings"); });
  EXPECT_EQ(e.file(), "c.json");
  EXPECT_EQ(e.jsonPath(), "/frames/2/settings/direct.pcf_radius");
  EXPECT_EQ(std::string(e.what()), "c.json: /frames/2/settings/direct.pcf_radius: " + e.message());
  // Bare key under the render group that does not exist.
  e = expectInputError([&] { s.setFromJson(json::parse(R"({"sizes": 1})"), "s.json", "/render", "render"); });
  EXPECT_EQ(e.jsonPath(), "/render/sizes");
  EXPECT_HAS(e.message(), "render.sizes");
  // Not an object.
  e = expectInputError([&] { s.setFromJson(json::array(), "c.json", "/settings"); });
  EXPECT_EQ(e.jsonPath(), "/settings");
  EXPECT_EQ(expectInputError([&] { s.setFromJson(5, "c.json", ""); }).jsonPath(), "/");
  // Keys in the path are JSON-pointer escaped.
  e = expectInputError([&] { s.setFromJson(json::parse(R"({"direct/pcf_radius": 1})"), "c.json", "/settings"); });
  EXPECT_EQ(e.jsonPath(), "/settings/direct~1pcf_radius");
}

TEST(Settings, MergePrecedence) {
  Settings base(localRegistry()), over(localRegistry());
  base.set("pass.count", 2);
  base.set("pass.scale", 1.0);
  over.set("pass.count", 9);
  over.set("pass.mode", "slow");
  base.merge(over);
  EXPECT_EQ(base.getInt("pass.count"), 9);      // override wins
  EXPECT_FLOAT_EQ(base.getFloat("pass.scale"), 1.0f);  // kept: not set in overrides
  EXPECT_EQ(base.getEnum("pass.mode"), "slow");
  EXPECT_TRUE(base.getBool("pass.enabled"));   // default in both
  EXPECT_FALSE(base.has("pass.enabled"));
  EXPECT_EQ(base.explicitValues().size(), 3u);
  EXPECT_EQ(over.explicitValues().size(), 2u);  // overrides untouched
}

TEST(Settings, ToJsonListsEveryKey) {
  Settings s(builtinProperties());
  s.set("direct.pcf_radius", 3);
  const json j = s.toJson();
  ASSERT_EQ(j.size(), builtinProperties().all().size());
  for (const auto& [key, spec] : builtinProperties().all()) {
    ASSERT_TRUE(j.contains(key)) << key;
    if (key != "direct.pcf_radius") {
      EXPECT_EQ(j.at(key), spec.defaultValue) << key;
    }
  }
  EXPECT_EQ(j.at("direct.pcf_radius"), 3);
  EXPECT_EQ(j.at("render.size"), json::array({512, 512}));
  EXPECT_EQ(j.at("light_shadow.resolution"), 1024);
  EXPECT_EQ(j.at("tonemap.view"), "Un-tone-mapped");
  // Round trip: the dump can be read back as a flat settings object.
  Settings t(builtinProperties());
  t.setFromJson(j, "dump.json", "");
  EXPECT_EQ(t.toJson(), j);
}

TEST(BuiltinProperties, DefaultsAreValid) {
  const auto& r = builtinProperties();
  for (const char* k : {"render.size", "render.seed", "direct.pcf_radius", "direct.shadows", "direct.shadow_bias",
                        "light_shadow.resolution", "tonemap.view", "tonemap.exposure", "tonemap.source",
                        "output.exr_pixel_type"}) {
    EXPECT_NE(r.find(k), nullptr) << k;
  }
  // Every default passes its own validation.
  Settings s(r);
  for (const auto& [key, spec] : r.all()) {
    EXPECT_NO_THROW(s.set(key, spec.defaultValue)) << key;
  }
  const auto* view = r.find("tonemap.view");
  ASSERT_NE(view, nullptr);
  EXPECT_NE(std::find(view->choices.begin(), view->choices.end(), "ACES SDR"), view->choices.end());
}

TEST(Settings, InfinityOnlyWhereTheRangeReachesIt) {
  // vpl_gather.bound's range is [0, inf]: "inf" from JSON (a string: JSON has no infinity) and from --set.
  Settings s(builtinProperties());
  s.set("vpl_gather.bound", json("inf"));
  EXPECT_TRUE(std::isinf(s.getFloat("vpl_gather.bound")));
  EXPECT_EQ(s.toJson()["vpl_gather.bound"], json("inf"));
  s.setFromString("vpl_gather.bound=2.5");
  EXPECT_FLOAT_EQ(s.getFloat("vpl_gather.bound"), 2.5f);
  s.setFromString("vpl_gather.bound=inf");
  EXPECT_TRUE(std::isinf(s.getFloat("vpl_gather.bound")));
  const InputError other = expectInputError([&] { s.set("vpl_gather.bound", json("infinity"), "f.json", "/b"); });
  EXPECT_NE(std::string(other.what()).find("expected a number or \"inf\""), std::string::npos) << other.what();
  // A float with a finite range takes no "inf".
  expectInputError([&] { s.setFromString("direct.shadow_bias=inf"); });
  expectInputError([&] { s.set("direct.shadow_bias", json("inf")); });
}

}  // namespace
}  // namespace ml
