#include "passes/composite/CompositePass.h"

#include "gl/State.h"
#include "shared/Bindings.h"
#include "shared/Composite.h"
#include "shared/Views.h"

namespace ml {

const std::vector<CompositePass::Term>& CompositePass::terms() {
  static const std::vector<Term> t = {
      {"gbuffer.emission", ML_UNIT_COMPOSITE_EMISSION, ML_COMPOSITE_EMISSION},
      {"direct.radiance", ML_UNIT_COMPOSITE_DIRECT, ML_COMPOSITE_DIRECT},
      {"vpl_gather.indirect", ML_UNIT_COMPOSITE_INDIRECT, ML_COMPOSITE_INDIRECT},
      {"ssbc.compensation", ML_UNIT_COMPOSITE_COMPENSATION, ML_COMPOSITE_COMPENSATION},
      {"media_single.transmittance", ML_UNIT_COMPOSITE_TRANSMITTANCE, ML_COMPOSITE_TRANSMITTANCE},
      {"media_single.radiance", ML_UNIT_COMPOSITE_MEDIA_SINGLE, ML_COMPOSITE_MEDIA_SINGLE},
      {"media_vpl.radiance", ML_UNIT_COMPOSITE_MEDIA_MULTIPLE, ML_COMPOSITE_MEDIA_MULTIPLE},
      {"media_compensation.radiance", ML_UNIT_COMPOSITE_MEDIA_COMPENSATION, ML_COMPOSITE_MEDIA_COMPENSATION},
      {"vpl_gather.emitter_direct", ML_UNIT_COMPOSITE_EMITTER_DIRECT, ML_COMPOSITE_EMITTER_DIRECT},
  };
  return t;
}

PassDescriptor CompositePass::describe() {
  PassDescriptor d;
  d.name = "composite";
  d.summary = "combined = emission + T_cam · (direct + emitter_direct + indirect + compensation) + media (absent terms: 0, "
              "T_cam: 1)";
  d.create = [] { return std::make_unique<CompositePass>(); };
  d.inputs.push_back({"gbuffer.position"});  // w: coverage, the alpha of combined
  for (const Term& t : terms()) d.inputs.push_back({t.resource, ResourceKind::Texture2D, true});
  d.outputs = {{"composite.combined", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(),
                "the radiance of the frame",
                LayerInfo{"combined", {"R", "G", "B", "A"},
                          "everything the frame computes: emission + T_cam (direct + emitter_direct + indirect + compensation) + "
                          "media; "
                          "A = coverage"},
                {{"combined", ML_VIEW_RADIANCE, '1', "the radiance of the frame"}}}};
  return d;
}

CompositePass::CompositePass()
    : mProgram({{gl::Stage::Vertex, "common/fullscreen.vert"},
                {gl::Stage::Fragment, "passes/composite/composite.frag"}},
               "", "composite") {}

void CompositePass::execute(const FrameContext& c) {
  c.resources.get("gbuffer.position").bind(ML_UNIT_GBUFFER_POSITION);
  int present = 0;
  for (const Term& t : terms()) {
    if (!c.resources.has(t.resource)) continue;
    c.resources.get(t.resource).bind(t.unit);
    present |= t.bit;
  }
  const gl::Texture& out = c.resources.get("composite.combined");
  mTarget.get({&out}, nullptr, "composite.combined").bind();
  gl::setViewport(0, 0, out.width(), out.height());
  mProgram.use();
  mProgram.set("uPresent", present);
  gl::drawFullscreenTriangle();
}

}  // namespace ml
