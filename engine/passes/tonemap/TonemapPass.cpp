#include "passes/tonemap/TonemapPass.h"

#include <cmath>
#include <regex>

#include "core/Error.h"
#include "gl/State.h"
#include "image/DisplayTransform.h"
#include "shared/Bindings.h"
#include "shared/Views.h"

namespace ml {

namespace {
// Samples per pixel shown as the top of the heat map's colour scale (ssbc_samples).
constexpr float kHeatMapFullScale = float(ML_HEAT_MAP_FULL_SCALE);

// OpenColorIO declares its LUT samplers without a binding; give each its unit in the source, so the bindings
// survive a shader reload like every other sampler's (shared/Bindings.h).
std::string bindLutSamplers(std::string source, const std::vector<std::string>& samplers) {
  for (size_t i = 0; i < samplers.size(); ++i) {
    const std::regex declaration("uniform\\s+(sampler[123]D)\\s+" + samplers[i] + "\\s*;");
    source = std::regex_replace(source, declaration,
                                "layout(binding = " + std::to_string(ML_UNIT_OCIO_FIRST + i) + ") uniform $1 " +
                                    samplers[i] + ";");
  }
  return source;
}
}  // namespace

PassDescriptor TonemapPass::describe() {
  PassDescriptor d;
  d.name = "tonemap";
  d.summary = "OpenColorIO display transform of the buffer tonemap.source names (default combined)";
  d.create = [] { return std::make_unique<TonemapPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry& passes) {
    r.addEnum("tonemap.view", "Un-tone-mapped", DisplayTransform::views(), "OpenColorIO view on the sRGB display");
    r.addFloat("tonemap.exposure", 0.0, -20.0, 20.0, "EV", "exposure in stops applied before the view transform");
    r.addEnum("tonemap.source", "combined", passes.viewNames(),
              "which buffer is shown (the viewer's buffer hotkeys set this); every pass's debug views");
  };
  // The source shown may be any view; only combined is always there (others fall back to it when absent).
  d.inputs = {{"composite.combined"}};
  d.outputs = {{"tonemap.display", ResourceKind::Texture2D, gl::Format::RGBA8, SizeRule::screen(),
                "display-referred image (PNG output, the viewer)", std::nullopt, {}}};
  return d;
}

TonemapPass::TonemapPass() { buildProgram(DisplayTransform::views().front()); }
TonemapPass::~TonemapPass() = default;

void TonemapPass::buildProgram(const std::string& view) {
  auto transform = std::make_unique<DisplayTransform>(view);
  const DisplayShader shader = transform->gpuShader("ocioDisplay");
  std::vector<Lut> luts;
  for (const DisplayLutTexture& t : shader.textures) {
    const gl::Format format = t.channels == 1 ? gl::Format::R32F : gl::Format::RGB32F;
    const gl::Filter filter = t.linearFilter ? gl::Filter::Linear : gl::Filter::Nearest;
    Lut lut;
    lut.sampler = t.samplerName;
    // OCIO declares a sampler1D for single-row LUTs and a sampler2D for wrapped long ones.
    if (t.dimensions == 3) lut.texture = gl::Texture::create3D(format, t.width, t.height, t.depth, filter, t.samplerName);
    else if (t.dimensions == 1) lut.texture = gl::Texture::create1D(format, t.width, filter, t.samplerName);
    else lut.texture = gl::Texture(format, t.width, t.height, 0, filter, t.samplerName);
    lut.texture.uploadFloats(t.values.data());
    luts.push_back(std::move(lut));
  }
  std::vector<std::string> samplers;
  for (const Lut& lut : luts) samplers.push_back(lut.sampler);
  gl::Program program({{gl::Stage::Vertex, "common/fullscreen.vert"},
                       {gl::Stage::Fragment, "passes/tonemap/tonemap.frag"}},
                      bindLutSamplers(shader.source, samplers), "tonemap (" + view + ")");
  mTransform = std::move(transform);
  mLuts = std::move(luts);
  mProgram = std::move(program);
  mView = view;
}

bool TonemapPass::reloadShaders() { return mProgram.reload(); }

void TonemapPass::setup(const FrameContext& c) {
  const std::string view = c.settings.getEnum("tonemap.view");
  if (view != mView) buildProgram(view);
}

void TonemapPass::execute(const FrameContext& c) {
  const std::string source = c.settings.getEnum("tonemap.source");
  const auto view = c.passes.findView(source);
  if (!view) throw InputError("", "tonemap.source", "no pass shows \"" + source + "\"");
  int mode = view->info.mode;
  std::string resource = view->resource;
  if (!c.resources.has(resource)) {  // e.g. light_depth in a scene without lights
    resource = "composite.combined";
    mode = ML_VIEW_RADIANCE;
  }
  const gl::Texture& input = c.resources.get(resource);
  if (mode == ML_VIEW_LIGHT_DISTANCE || mode == ML_VIEW_ARRAY_RADIANCE) input.bind(ML_UNIT_SOURCE_2);
  else input.bind(ML_UNIT_SOURCE);
  for (size_t i = 0; i < mLuts.size(); ++i) mLuts[i].texture.bind(unsigned(ML_UNIT_OCIO_FIRST + i));
  const gl::Texture& out = c.resources.get("tonemap.display");
  mTarget.get({&out}, nullptr, "tonemap.display").bind();
  gl::setViewport(0, 0, out.width(), out.height());
  mProgram.use();
  mProgram.set("uMode", mode);
  mProgram.set("uExposureScale", std::exp2(c.settings.getFloat("tonemap.exposure")));
  mProgram.set("uDepthScale", 1.0f / std::max(c.camera.farPlane, 1e-3f));
  mProgram.set("uHeatScale", 1.0f / kHeatMapFullScale);
  gl::drawFullscreenTriangle();
}

}  // namespace ml
