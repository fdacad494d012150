#include "passes/tonemap/TonemapPass.h"

#include <cmath>

#include "core/Error.h"
#include "gl/State.h"
#include "image/DisplayTransform.h"
#include "shared/Bindings.h"

namespace ml {

namespace {
// Matches ML_TONEMAP_* in tonemap.frag.
enum Mode { kRadiance = 0, kNormal = 1, kDepth = 2, kLightDistance = 3, kArrayRadiance = 4, kHeatMap = 5, kAtlasDepth = 6 };
// Samples per pixel shown as the top of the heat map's colour scale (ssbc_samples).
constexpr float kHeatMapFullScale = 512.0f;

Mode modeOf(const std::string& source) {
  if (source == "normal") return kNormal;
  if (source == "depth") return kDepth;
  if (source == "light_depth") return kLightDistance;
  if (source == "rsm") return kArrayRadiance;
  if (source == "ssbc_samples") return kHeatMap;
  if (source == "ism_atlas" || source == "ism_atlas_raw") return kAtlasDepth;
  return kRadiance;
}
}  // namespace

void TonemapPass::registerSettings(PropertyRegistry& r) {
  r.addEnum("tonemap.view", "Un-tone-mapped", DisplayTransform::views(),
            "OpenColorIO view on the sRGB display");
  r.addFloat("tonemap.exposure", 0.0, -20.0, 20.0, "EV", "exposure in stops applied before the view transform");
  r.addEnum("tonemap.source", "combined",
            {"combined", "direct", "indirect", "residual", "emission", "albedo", "normal", "depth", "light_depth", "rsm", "compensation", "ssbc_samples", "ism_atlas", "ism_atlas_raw"},
            "which buffer is shown (the viewer's buffer hotkeys set this)");
}

std::string TonemapPass::sourceResource(const std::string& source) {
  if (source == "combined") return "composite.combined";
  if (source == "direct") return "direct.radiance";
  if (source == "indirect") return "vpl_gather.indirect";
  if (source == "residual") return "vpl_gather.residual";
  if (source == "rsm") return "rsm.flux";
  if (source == "compensation") return "ssbc.compensation";
  if (source == "ssbc_samples") return "ssbc.samples";
  if (source == "ism_atlas") return "ism.atlas";
  if (source == "ism_atlas_raw") return "ism.atlas_raw";
  if (source == "emission") return "gbuffer.emission";
  if (source == "albedo") return "gbuffer.albedo";
  if (source == "normal") return "gbuffer.normal";
  if (source == "depth") return "gbuffer.depth";
  if (source == "light_depth") return "light_shadow.distance";
  throw InputError("", "", "unknown tonemap.source \"" + source + "\"");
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
  gl::Program program({{gl::Stage::Vertex, "common/fullscreen.vert"},
                       {gl::Stage::Fragment, "passes/tonemap/tonemap.frag"}},
                      shader.source, "tonemap (" + view + ")");
  for (size_t i = 0; i < luts.size(); ++i) program.set(luts[i].sampler, int(ML_UNIT_OCIO_FIRST + i));
  mTransform = std::move(transform);
  mLuts = std::move(luts);
  mProgram = std::move(program);
  mView = view;
}

bool TonemapPass::reloadShaders() {
  if (!mProgram.reload()) return false;
  for (size_t i = 0; i < mLuts.size(); ++i) mProgram.set(mLuts[i].sampler, int(ML_UNIT_OCIO_FIRST + i));
  return true;
}

void TonemapPass::setup(const FrameContext& c) {
  const std::string view = c.settings.getEnum("tonemap.view");
  if (view != mView) buildProgram(view);
  mTarget.resize({c.camera.width, c.camera.height}, gl::Format::RGBA8, "tonemap.display");
  c.resources.put("tonemap.display", &mTarget.texture());
}

void TonemapPass::execute(const FrameContext& c) {
  const std::string source = c.settings.getEnum("tonemap.source");
  const Mode mode = modeOf(source);
  std::string resource = sourceResource(source);
  if (!c.resources.has(resource)) resource = "composite.combined";  // e.g. light_depth in a scene without lights
  const gl::Texture& input = c.resources.get(resource);
  const Mode effective = resource == "composite.combined" && mode != kRadiance ? kRadiance : mode;
  if (effective == kLightDistance || effective == kArrayRadiance) input.bind(ML_UNIT_SOURCE_2);
  else input.bind(ML_UNIT_SOURCE);
  for (size_t i = 0; i < mLuts.size(); ++i) mLuts[i].texture.bind(unsigned(ML_UNIT_OCIO_FIRST + i));
  mTarget.framebuffer().bind();
  gl::setViewport(0, 0, mTarget.size().x, mTarget.size().y);
  mProgram.use();
  mProgram.set("uMode", int(effective));
  mProgram.set("uExposureScale", std::exp2(c.settings.getFloat("tonemap.exposure")));
  mProgram.set("uDepthScale", 1.0f / std::max(c.camera.farPlane, 1e-3f));
  mProgram.set("uHeatScale", 1.0f / kHeatMapFullScale);
  gl::drawFullscreenTriangle();
}

}  // namespace ml
