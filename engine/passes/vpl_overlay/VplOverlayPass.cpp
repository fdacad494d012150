#include "passes/vpl_overlay/VplOverlayPass.h"

#include "gl/State.h"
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

void VplOverlayPass::setup(const FrameContext& c) {
  if (!c.settings.getBool("vpl_overlay.show")) return;
  const gl::Texture& display = c.resources.get("tonemap.display");
  const glm::ivec2 size{display.width(), display.height()};
  // GL may hand a reallocated texture the old name, so the size (what makes tonemap reallocate) is compared
  // too.
  if (&display != mTarget || display.id() != mTargetId || size != mTargetSize) {
    mTarget = &display;
    mTargetId = display.id();
    mTargetSize = size;
    mFramebuffer = gl::Framebuffer("vpl_overlay");
    mFramebuffer.attach(display, 0);
    mFramebuffer.finish(1, "vpl_overlay");
  }
}

void VplOverlayPass::execute(const FrameContext& c) {
  if (!c.settings.getBool("vpl_overlay.show")) return;
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  c.resources.get("gbuffer.depth").bind(ML_UNIT_SOURCE);
  mFramebuffer.bind();
  gl::setViewport(0, 0, mTargetSize.x, mTargetSize.y);
  gl::setDepth(gl::DepthTest::Off, false);
  mProgram.use();
  mProgram.set("uViewProjection", c.camera.viewProjection);
  mProgram.set("uCameraPosition", c.camera.position);
  mProgram.set("uCameraForward", c.camera.forward);
  mProgram.set("uViewport", glm::vec2(mTargetSize));
  mProgram.set("uOccludedDepthTolerance", kOccludedDepthTolerance);
  mProgram.set("uOccludedBrightness", kOccludedBrightness);
  const float pointSize = c.settings.getFloat("vpl_overlay.point_size");
  mProgram.set("uPointSize", pointSize);
  gl::drawPoints(c.settings.getInt("vpl_sample.count"), pointSize);
}

}  // namespace ml
