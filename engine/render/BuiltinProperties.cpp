#include "render/BuiltinProperties.h"

#include <atomic>

#include "render/BuiltinPasses.h"

namespace ml {

namespace {
std::atomic<bool> gBuilt{false};

PropertyRegistry makeRegistry() {
  PropertyRegistry r;
  r.addInt2("render.size", {512, 512}, 1, 16384, "pixels", "output width and height");
  r.addInt("render.seed", 1, 0, 2147483647, "", "seed of every random choice in a frame (deterministic)");
  r.addInt("render.samples", 1, 1, 256, "samples",
           "N: N full frames at stratified sub-pixel positions, every layer averaged in linear light (a box filter "
           "over the pixel, as Mitsuba's box rfilter; N times the cost); 1: one sample at the pixel centre");
  r.addBool("render.resample_vpls", false,
            "with render.samples > 1, each sample draws a new VPL set (vpl_sample.seed + sample), so N samples also "
            "average N VPL sets (progressive refinement)");
  r.addBool("render.incremental", false,
            "recompute only what a frame's changes need: when only the camera moved (lights, objects, media and "
            "settings as in the frame before), shadow maps, RSMs, VPLs and their visibility maps are kept and only "
            "the passes that see the camera rerun (the viewer turns it on; off: every pass runs every frame, as "
            "timings want)");
  r.addEnum("output.exr_pixel_type", "half", {"half", "float"}, "EXR channel type");
  const PassRegistry& passes = builtinPasses();
  for (const PassDescriptor& d : passes.all())
    if (d.registerSettings) d.registerSettings(r, passes);
  gBuilt = true;
  return r;
}
}  // namespace

const PropertyRegistry& builtinProperties() {
  static const PropertyRegistry registry = makeRegistry();
  return registry;
}

bool builtinPropertiesBuilt() { return gBuilt; }

}  // namespace ml
