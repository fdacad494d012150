#include "passes/emitters/EmittersPass.h"

#include "core/Log.h"
#include "passes/common/Predicates.h"
#include "passes/common/VplSlots.h"
#include "shared/Vpl.h"

namespace ml {

PassDescriptor EmittersPass::describe() {
  PassDescriptor d;
  d.name = "emitters";
  d.summary = "emissive triangles as emitter VPLs: chosen in proportion to flux π L_e A, Φ_i = π L_e A / (N P_i)";
  d.create = [] { return std::make_unique<EmittersPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) { registerSettings(r); };
  d.enabled = [](const Scene& scene, const Settings& s) {
    return indirectLightEnabled(scene, s) && emittersPresent(scene, s);
  };
  d.outputs = {{"emitters.vpls", ResourceKind::Buffer, gl::Format::RGBA32F,
                SizeRule::bytes(sizeof(gpu::VplGpu) * ML_MAX_EMITTER_VPLS),
                "emitters.count emitter VPLs (shared/Vpl.h; flux.a = ML_VPL_EMITTER_TAG), cosine emitters on the "
                "emissive triangles",
                std::nullopt, {}, Access::Storage}};
  return d;
}

void EmittersPass::registerSettings(PropertyRegistry& r) {
  r.addBool("emitters.enabled", true,
            "emissive surfaces light the scene through emitter VPLs (off: they are only seen, as before)");
  r.addInt("emitters.count", 256, 1, ML_MAX_EMITTER_VPLS, "VPLs",
           "emitter VPLs per frame on the emissive triangles (direct light from emitters; on top of vpl_sample.count)");
}

void EmittersPass::execute(const FrameContext& c) {
  const int count = c.settings.getInt("emitters.count");
  const int seed = c.settings.getInt("vpl_sample.seed");
  if (mScene == &c.scene && mCount == count && mSeed == seed) return;
  mTriangles = collectEmitters(c.scene);
  mScene = &c.scene;
  mCount = count;
  mSeed = seed;
  const std::vector<EmitterVpl> vpls = sampleEmitters(mTriangles, count, uint32_t(seed));
  std::vector<gpu::VplGpu> slots(size_t(count), gpu::VplGpu{});  // unused (w = 0) when nothing emits
  for (size_t i = 0; i < vpls.size(); ++i) {
    slots[i].positionBounce = glm::vec4(vpls[i].position, 1.0f);
    slots[i].normal = glm::vec4(vpls[i].normal, 0.0f);
    slots[i].flux = glm::vec4(vpls[i].flux, float(ML_VPL_EMITTER_TAG));
  }
  c.resources.getBuffer("emitters.vpls").update(0, slots.size() * sizeof(gpu::VplGpu), slots.data());
  const glm::dvec3 flux = emittedFlux(mTriangles);
  logDebug("emitters: ", mTriangles.size(), " emissive triangles, ", vpls.size(), " emitter VPLs, flux (", flux.x,
           ", ", flux.y, ", ", flux.z, ") W");
}

}  // namespace ml
