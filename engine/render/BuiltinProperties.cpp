#include "render/BuiltinProperties.h"

#include "passes/composite/CompositePass.h"
#include "passes/direct/DirectPass.h"
#include "passes/gbuffer/GBufferPass.h"
#include "passes/ism/IsmPass.h"
#include "passes/light_shadow/LightShadowPass.h"
#include "passes/rsm/RsmPass.h"
#include "passes/shadow_exact/ShadowExactPass.h"
#include "passes/ssbc/SsbcPass.h"
#include "passes/tonemap/TonemapPass.h"
#include "passes/vpl_gather/VplGatherPass.h"
#include "passes/vpl_overlay/VplOverlayPass.h"
#include "passes/vpl_sample/VplSamplePass.h"

namespace ml {

namespace {
PropertyRegistry makeRegistry() {
  PropertyRegistry r;
  r.addInt2("render.size", {512, 512}, 1, 16384, "pixels", "output width and height");
  r.addInt("render.seed", 1, 0, 2147483647, "", "seed of every random choice in a frame (deterministic)");
  r.addEnum("output.exr_pixel_type", "half", {"half", "float"}, "EXR channel type");
  GBufferPass::registerSettings(r);
  LightShadowPass::registerSettings(r);
  DirectPass::registerSettings(r);
  RsmPass::registerSettings(r);
  VplSamplePass::registerSettings(r);
  ShadowExactPass::registerSettings(r);
  IsmPass::registerSettings(r);
  VplGatherPass::registerSettings(r);
  SsbcPass::registerSettings(r);
  CompositePass::registerSettings(r);
  TonemapPass::registerSettings(r);
  VplOverlayPass::registerSettings(r);
  return r;
}
}  // namespace

const PropertyRegistry& builtinProperties() {
  static const PropertyRegistry registry = makeRegistry();
  return registry;
}

}  // namespace ml
