#include "passes/accumulate/Accumulator.h"

#include "gl/State.h"
#include "passes/common/ManyLightMath.h"
#include "shared/Bindings.h"

namespace ml {

glm::vec2 sampleJitter(int index, int count, unsigned seed) {
  if (count <= 1) return glm::vec2(0.0f);
  const uint32_t h = manylight::pcgHash(seed * 2246822519u + 0x5A3F1u);
  const glm::vec2 shift(manylight::unitFloat(manylight::pcgHash(h)), manylight::unitFloat(manylight::pcgHash(h + 1u)));
  return manylight::shiftedHammersley(uint32_t(index), uint32_t(count), shift) - glm::vec2(0.5f);
}

glm::vec2 progressiveJitter(int index, unsigned seed) {
  if (index <= 0) return glm::vec2(0.0f);
  // R2 (Roberts 2018): the plastic number's powers, the 2D analogue of the golden ratio sequence.
  constexpr double kA1 = 0.7548776662466927, kA2 = 0.5698402909980532;
  const uint32_t h = manylight::pcgHash(seed * 2246822519u + 0x9E37u);
  const double sx = manylight::unitFloat(manylight::pcgHash(h)), sy = manylight::unitFloat(manylight::pcgHash(h + 1u));
  const double x = std::fmod(sx + kA1 * double(index), 1.0), y = std::fmod(sy + kA2 * double(index), 1.0);
  return glm::vec2(float(x), float(y)) - glm::vec2(0.5f);
}

Accumulator::Accumulator()
    : mProgram({{gl::Stage::Vertex, "common/fullscreen.vert"},
                {gl::Stage::Fragment, "passes/accumulate/accumulate.frag"}},
               "", "render.samples accumulate") {}

void Accumulator::add(const std::string& name, const gl::Texture& texture, float weight, bool first) {
  Slot& slot = mSlots[name];
  if (slot.sum.width() != texture.width() || slot.sum.height() != texture.height())
    slot.sum = gl::Texture(gl::Format::RGBA32F, texture.width(), texture.height(), 0, gl::Filter::Nearest,
                           "render.samples " + name);
  slot.target.get({&slot.sum}, nullptr, "render.samples " + name).bind();
  gl::setViewport(0, 0, texture.width(), texture.height());
  gl::setAdditiveBlend(!first);
  texture.bind(ML_UNIT_SOURCE);
  mProgram.use();
  mProgram.set("uWeight", weight);
  gl::drawFullscreenTriangle();
  gl::setAdditiveBlend(false);
  gl::resetState();
  gl::resetBindings();
}

void Accumulator::resolve(const std::string& name, gl::Texture& texture, float scale) {
  Slot& slot = mSlots.at(name);
  slot.back.get({&texture}, nullptr, "render.samples " + name + " resolve").bind();
  gl::setViewport(0, 0, texture.width(), texture.height());
  slot.sum.bind(ML_UNIT_SOURCE);
  mProgram.use();
  mProgram.set("uWeight", scale);
  gl::drawFullscreenTriangle();
  gl::resetState();
  gl::resetBindings();
}

}  // namespace ml
