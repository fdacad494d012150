// The render graph on the CPU (render/RenderGraph.h): ordering by inputs with ties broken by registration order,
// optional and settings-dependent inputs, errors for a missing writer and for cycles, and the built-in frames
// ("model only what the scene needs").
#include <gtest/gtest.h>

#include "TestSupport.h"
#include "passes/Pass.h"
#include "render/BuiltinPasses.h"
#include "render/BuiltinProperties.h"
#include "render/RenderGraph.h"
#include "scene/SceneLoader.h"

namespace ml {
namespace {

PassDescriptor fake(const std::string& name, std::vector<std::string> reads, std::vector<std::string> writes,
                    std::vector<std::string> optionalReads = {}) {
  PassDescriptor d;
  d.name = name;
  d.create = []() -> std::unique_ptr<Pass> { return nullptr; };
  for (const auto& r : reads) d.inputs.push_back({r});
  for (const auto& r : optionalReads) d.inputs.push_back({r, ResourceKind::Texture2D, true});
  for (const auto& w : writes) d.outputs.push_back({w});
  return d;
}

std::vector<std::string> order(const FrameGraph& g) {
  std::vector<std::string> out;
  for (const GraphPass& p : g.passes) out.push_back(p.descriptor->name);
  return out;
}

const Scene& emptyScene() {
  static const Scene s(builtinProperties());
  return s;
}

TEST(RenderGraph, OrdersByInputsAndBreaksTiesByRegistration) {
  PassRegistry r;
  r.add(fake("shade", {"geo.a", "light.b"}, {"shade.c"}));  // registered first, but needs both others
  r.add(fake("light", {}, {"light.b"}));
  r.add(fake("geo", {}, {"geo.a"}));
  r.add(fake("post", {"shade.c"}, {"post.d"}));
  const Settings s(builtinProperties());
  const FrameGraph g = buildFrameGraph(r, emptyScene(), s);
  EXPECT_EQ(order(g), (std::vector<std::string>{"light", "geo", "shade", "post"}));
  EXPECT_EQ(g.find("post")->producers[0]->descriptor->name, "shade");
  EXPECT_EQ(g.key(), "light,geo,shade,post");
}

TEST(RenderGraph, MissingWriterNamesTheReaderAndWhoWouldWrite) {
  PassRegistry r;
  PassDescriptor off = fake("shadow", {}, {"shadow.map"});
  off.enabled = [](const Scene&, const Settings&) { return false; };
  r.add(off);
  r.add(fake("direct", {"shadow.map"}, {"direct.out"}));
  const Settings s(builtinProperties());
  try {
    buildFrameGraph(r, emptyScene(), s);
    ADD_FAILURE() << "no error";
  } catch (const RuntimeError& e) {
    EXPECT_HAS(e.what(), "\"direct\" reads \"shadow.map\"");
    EXPECT_HAS(e.what(), "\"shadow\" would");
  }
  PassRegistry nobody;
  nobody.add(fake("direct", {"nothing.here"}, {"direct.out"}));
  try {
    buildFrameGraph(nobody, emptyScene(), s);
    ADD_FAILURE() << "no error";
  } catch (const RuntimeError& e) {
    EXPECT_HAS(e.what(), "no pass declares it");
  }
}

TEST(RenderGraph, OptionalInputsMayBeAbsentAndStillOrderWhenPresent) {
  PassRegistry r;
  r.add(fake("composite", {}, {"composite.out"}, {"late.term", "absent.term"}));
  r.add(fake("late", {}, {"late.term"}));
  const Settings s(builtinProperties());
  const FrameGraph g = buildFrameGraph(r, emptyScene(), s);
  EXPECT_EQ(order(g), (std::vector<std::string>{"late", "composite"}));
  const GraphPass& c = *g.find("composite");
  ASSERT_EQ(c.producers.size(), 2u);
  EXPECT_NE(c.producers[0], nullptr);
  EXPECT_EQ(c.producers[1], nullptr);
}

TEST(RenderGraph, InputsThatDependOnSettings) {
  PassRegistry r;
  r.add(fake("gather", {}, {"gather.out"}));
  InputDesc atlas{"exact.atlas"};
  atlas.when = [](const Settings& s) { return s.getEnum("vpl_gather.visibility") == "exact"; };
  PassDescriptor reader = fake("reader", {}, {"reader.out"});
  reader.inputs.push_back(atlas);
  r.add(reader);
  Settings s(builtinProperties());
  s.set("vpl_gather.visibility", "none");
  EXPECT_NO_THROW(buildFrameGraph(r, emptyScene(), s));  // not read: no writer needed
  s.set("vpl_gather.visibility", "exact");
  EXPECT_THROW(buildFrameGraph(r, emptyScene(), s), RuntimeError);
}

TEST(RenderGraph, CyclesAreErrors) {
  PassRegistry r;
  r.add(fake("a", {"b.out"}, {"a.out"}));
  r.add(fake("b", {"a.out"}, {"b.out"}));
  const Settings s(builtinProperties());
  try {
    buildFrameGraph(r, emptyScene(), s);
    ADD_FAILURE() << "no error";
  } catch (const RuntimeError& e) {
    EXPECT_HAS(e.what(), "cycle: a, b");
  }
}

TEST(RenderGraph, RegistryRefusesDuplicates) {
  PassRegistry r;
  r.add(fake("a", {}, {"a.out"}));
  EXPECT_THROW(r.add(fake("a", {}, {"x.out"})), RuntimeError);
  EXPECT_THROW(r.add(fake("b", {}, {"a.out"})), RuntimeError);
}

TEST(RenderGraph, BuiltinFramesModelOnlyWhatTheSceneNeeds) {
  const Scene lit = loadScene(std::filesystem::path(ML_SOURCE_DIR) / "scenes" / "cornell_spot.json", builtinProperties());
  Settings s = lit.render;
  EXPECT_EQ(buildFrameGraph(builtinPasses(), lit, s).key(),
            "gbuffer,light_shadow,direct,rsm,vpl_sample,shadow_exact,vpl_gather,ssbc,composite,tonemap,vpl_overlay");
  s.set("ssbc.iterations", 0);  // off
  EXPECT_EQ(buildFrameGraph(builtinPasses(), lit, s).key(),
            "gbuffer,light_shadow,direct,rsm,vpl_sample,shadow_exact,vpl_gather,composite,tonemap,vpl_overlay");
  s.set("vpl_gather.visibility", "ism");
  s.set("ssbc.iterations", 2);
  EXPECT_EQ(buildFrameGraph(builtinPasses(), lit, s).key(),
            "gbuffer,light_shadow,direct,rsm,vpl_sample,ism,vpl_gather,ssbc,composite,tonemap,vpl_overlay");
  s.set("vpl_gather.bound", "inf");  // nothing clamped: nothing to compensate
  EXPECT_EQ(buildFrameGraph(builtinPasses(), lit, s).key(),
            "gbuffer,light_shadow,direct,rsm,vpl_sample,ism,vpl_gather,composite,tonemap,vpl_overlay");
  s.set("vpl_gather.enabled", false);
  EXPECT_EQ(buildFrameGraph(builtinPasses(), lit, s).key(), "gbuffer,light_shadow,direct,composite,tonemap");
  const Scene dark(builtinProperties());  // no lights
  EXPECT_EQ(buildFrameGraph(builtinPasses(), dark, Settings(builtinProperties())).key(), "gbuffer,composite,tonemap");
}

TEST(RenderGraph, LayersAndViewsAreGeneratedFromTheDescriptors) {
  const std::vector<std::string> layers = builtinPasses().layerNames();
  EXPECT_EQ(layers.front(), "combined");
  for (const char* l : {"direct", "indirect", "residual", "compensation", "compensation_1", "compensation_2",
                        "ssbc_samples", "emission", "albedo", "normal", "depth"})
    EXPECT_NE(std::find(layers.begin(), layers.end(), l), layers.end()) << l;
  const auto& choices = builtinProperties().find("tonemap.source")->choices;
  EXPECT_EQ(choices, builtinPasses().viewNames());
  for (const char* v : {"light_depth", "rsm", "ism_atlas", "ism_atlas_raw", "ssbc_samples"})
    EXPECT_NE(std::find(choices.begin(), choices.end(), v), choices.end()) << v;
  // Every layer is also a view (whatever can be written can be looked at).
  for (const auto& l : layers) EXPECT_NE(std::find(choices.begin(), choices.end(), l), choices.end()) << l;
}

}  // namespace
}  // namespace ml
