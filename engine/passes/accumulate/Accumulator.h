#pragma once
// render.samples N (a box filter over the pixel, like Mitsuba's `box` rfilter): the renderer renders N full
// frames, each with the camera's projection shifted by a sub-pixel offset (sampleJitter) and, with
// render.resample_vpls, a new VPL set; this averages every EXR layer's texture over them in linear light (float32
// accumulators) and writes the averages back into the layers' own textures, so everything that reads them
// afterwards (the display passes, EXR read-back) sees the filtered frame.
#include <map>
#include <string>

#include <glm/glm.hpp>

#include "gl/Program.h"
#include "gl/Resources.h"
#include "passes/common/TargetFramebuffer.h"

namespace ml {

// Sub-pixel offset (pixels, in [−0.5, 0.5)²) of sample `index` of `count`: a Hammersley set rotated by a shift
// from `seed` (stratified in x, well spread in y; every position uniform over the pixel across seeds). One sample:
// the pixel centre, as without render.samples.
glm::vec2 sampleJitter(int index, int count, unsigned seed);
// Sub-pixel offset of progressive sample `index` (any number of them, the count not known in advance): sample 0 is
// the pixel centre (the first frame equals an ordinary one), then the R2 low-discrepancy sequence shifted by `seed`.
glm::vec2 progressiveJitter(int index, unsigned seed);

class Accumulator {
 public:
  Accumulator();
  // Adds weight · texture to the accumulator of `name` (replacing it when `first`).
  void add(const std::string& name, const gl::Texture& texture, float weight, bool first);
  // Writes scale · the accumulator of `name` into `texture` (its format: a one-channel layer keeps the first
  // channel).
  void resolve(const std::string& name, gl::Texture& texture, float scale = 1.0f);
  void clear() { mSlots.clear(); }

 private:
  struct Slot {
    gl::Texture sum;
    TargetFramebuffer target, back;
  };
  gl::Program mProgram;
  std::map<std::string, Slot> mSlots;
};

}  // namespace ml
