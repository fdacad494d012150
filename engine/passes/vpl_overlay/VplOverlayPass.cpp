#include "passes/vpl_overlay/VplOverlayPass.h"

#include "gl/State.h"
#include "passes/common/VplSlots.h"
#include "passes/common/Predicates.h"
#include "shared/Bindings.h"
#include "shared/Vpl.h"

namespace ml {

namespace {
// A point counts as hidden when its view depth exceeds the visible surface's at its pixel by more than this
// fraction: VPLs lie on surfaces, and the surface depth at the pixel centre differs from the VPL's own by up
// to half a pixel's slope (grazing floors), so an absolute or zero tolerance would dim visible VPLs.
constexpr float kOccludedDepthTolerance = 0.03f;
// Brightness of hidden points relative to visible ones: still there (the sampling pattern stays readable
// behind boxes) but clearly behind.
constexpr float kOccludedBrightness = 0.3f;
}  // namespace

PassDescriptor VplOverlayPass::describe() {
  PassDescriptor d;
  d.name = "vpl_overlay";
  d.summary = "with vpl_overlay.show, the VPLs drawn as points over the display image, coloured by bounce";
  d.create = [] { return std::make_unique<VplOverlayPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) { registerSettings(r); };
  d.enabled = indirectLightEnabled;
  d.inputs = {{"tonemap.display"}, {"gbuffer.depth"}, {"vpl_sample.vpls", ResourceKind::Buffer, false, Access::Storage}};
  OutputDesc display{"tonemap.display", ResourceKind::Texture2D, gl::Format::RGBA8, SizeRule::screen(),
                     "the display image with the VPL points drawn over it", std::nullopt, {}};
  display.inPlace = true;
  d.outputs = {display};
  return d;
}

void VplOverlayPass::registerSettings(PropertyRegistry& r) {
  r.addBool(
      "vpl_overlay.show", false,
      "draw the VPLs as points over the display image, coloured by bounce (1 yellow, 2 cyan, 3 magenta, "
      "4 white), dimmed where hidden");
  r.addFloat("vpl_overlay.point_size", 4.0, 1.0, 64.0, "pixels", "diameter of the VPL points");
}

VplOverlayPass::VplOverlayPass()
    : mProgram({{gl::Stage::Vertex, "passes/vpl_overlay/vpl_overlay.vert"},
                {gl::Stage::Fragment, "passes/vpl_overlay/vpl_overlay.frag"}},
               "", "vpl_overlay") {}

void VplOverlayPass::setup(const FrameContext&) {}

void VplOverlayPass::execute(const FrameContext& c) {
  if (!c.settings.getBool("vpl_overlay.show")) return;
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  c.resources.get("gbuffer.depth").bind(ML_UNIT_SOURCE);
  const gl::Texture& display = c.resources.get("tonemap.display");
  mFramebuffer.get({&display}, nullptr, "vpl_overlay").bind();
  const glm::vec2 viewport(display.width(), display.height());
  gl::setViewport(0, 0, display.width(), display.height());
  gl::setDepth(gl::DepthTest::Off, false);
  mProgram.use();
  mProgram.set("uViewport", viewport);
  mProgram.set("uOccludedDepthTolerance", kOccludedDepthTolerance);
  mProgram.set("uOccludedBrightness", kOccludedBrightness);
  const float pointSize = c.settings.getFloat("vpl_overlay.point_size");
  mProgram.set("uPointSize", pointSize);
  gl::drawPoints(vplSlots(c.scene, c.settings), pointSize);
}

}  // namespace ml
