#include "render/BuiltinPasses.h"

#include "core/Error.h"
#include "passes/avsm/AvsmPass.h"
#include "passes/composite/CompositePass.h"
#include "passes/direct/DirectPass.h"
#include "passes/emitters/EmittersPass.h"
#include "passes/gbuffer/GBufferPass.h"
#include "passes/ism/IsmPass.h"
#include "passes/micro/MicroPass.h"
#include "passes/light_shadow/LightShadowPass.h"
#include "passes/media_compensation/MediaCompensationPass.h"
#include "passes/media_grid/MediaGridPass.h"
#include "passes/media_single/MediaSinglePass.h"
#include "passes/media_vpl/MediaVplPass.h"
#include "passes/rsm/RsmPass.h"
#include "passes/shadow_exact/ShadowExactPass.h"
#include "passes/ssbc/SsbcPass.h"
#include "passes/tonemap/TonemapPass.h"
#include "passes/vpl_gather/VplGatherPass.h"
#include "passes/vpl_overlay/VplOverlayPass.h"
#include "passes/vpl_sample/VplSamplePass.h"
#include "passes/vpl_transmittance/VplTransmittancePass.h"
#include "render/BuiltinProperties.h"

namespace ml {

namespace {
PassRegistry& registry() {
  // Registration order breaks ties when the renderer orders a frame by its inputs: the order of the frame.
  static PassRegistry r = [] {
    PassRegistry p;
    p.add(GBufferPass::describe());
    p.add(MediaGridPass::describe());
    p.add(LightShadowPass::describe());
    p.add(AvsmPass::describe());
    p.add(DirectPass::describe());
    p.add(RsmPass::describe());
    p.add(EmittersPass::describe());
    p.add(VplSamplePass::describe());
    p.add(VplTransmittancePass::describe());
    p.add(ShadowExactPass::describe());
    p.add(IsmPass::describe());
    p.add(MicroPass::describe());
    p.add(VplGatherPass::describe());
    p.add(SsbcPass::describe());
    p.add(MediaSinglePass::describe());
    p.add(MediaVplPass::describe());
    p.add(MediaCompensationPass::describe());
    p.add(CompositePass::describe());
    p.add(TonemapPass::describe());
    p.add(VplOverlayPass::describe());
    return p;
  }();
  return r;
}
}  // namespace

const PassRegistry& builtinPasses() { return registry(); }

void addPass(PassDescriptor descriptor) {
  if (builtinPropertiesBuilt())
    throw RuntimeError("pass \"" + descriptor.name + "\" added after the settings registry was built; add passes "
                       "before the first Settings are made");
  registry().add(std::move(descriptor));
}

}  // namespace ml
