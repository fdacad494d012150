#include "passes/composite/CompositePass.h"

#include "core/Error.h"
#include "gl/State.h"
#include "shared/Bindings.h"

namespace ml {

namespace {
constexpr int kMaxInputs = 4;           // ML_COMPOSITE_MAX_INPUTS in composite.frag
constexpr unsigned kFirstInputUnit = ML_UNIT_COMPOSITE_FIRST;
}  // namespace

void CompositePass::registerSettings(PropertyRegistry&) {}

const std::vector<std::string>& CompositePass::radianceInputs() {
  static const std::vector<std::string> inputs = {"gbuffer.emission", "direct.radiance", "vpl_gather.indirect",
                                                      "ssbc.compensation"};
  return inputs;
}

CompositePass::CompositePass()
    : mProgram({{gl::Stage::Vertex, "common/fullscreen.vert"},
                {gl::Stage::Fragment, "passes/composite/composite.frag"}},
               "", "composite") {
  if (radianceInputs().size() > size_t(kMaxInputs)) throw RuntimeError("composite: too many inputs");
  for (int i = 0; i < kMaxInputs; ++i)
    mProgram.set("uInputs[" + std::to_string(i) + "]", int(kFirstInputUnit) + i);
}

std::vector<std::string> CompositePass::reads() const {
  std::vector<std::string> r = {"gbuffer.position"};
  r.insert(r.end(), radianceInputs().begin(), radianceInputs().end());
  return r;
}

void CompositePass::setup(const FrameContext& c) {
  mTarget.resize({c.camera.width, c.camera.height}, gl::Format::RGBA32F, "composite.combined");
  c.resources.put("composite.combined", &mTarget.texture());
}

void CompositePass::execute(const FrameContext& c) {
  c.resources.get("gbuffer.position").bind(ML_UNIT_GBUFFER_POSITION);
  int count = 0;
  for (const auto& name : radianceInputs()) {
    if (!c.resources.has(name)) continue;
    c.resources.get(name).bind(kFirstInputUnit + unsigned(count));
    ++count;
  }
  mTarget.framebuffer().bind();
  gl::setViewport(0, 0, mTarget.size().x, mTarget.size().y);
  mProgram.use();
  mProgram.set("uInputCount", count);
  gl::drawFullscreenTriangle();
}

}  // namespace ml
