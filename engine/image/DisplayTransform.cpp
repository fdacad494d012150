#include "image/DisplayTransform.h"

#include <OpenColorIO/OpenColorIO.h>

#include <algorithm>
#include <cmath>

#include "core/Error.h"
#include "core/Log.h"

namespace OCIO = OCIO_NAMESPACE;

namespace ml {

namespace {

// Names inside the config built below.
constexpr const char* kSceneLinear = "Linear Rec.709 (sRGB)";
constexpr const char* kDisplayColorSpace = "sRGB - Display";
constexpr const char* kDisplay = "sRGB";
constexpr const char* kViewUntoneMapped = "Un-tone-mapped";
constexpr const char* kViewAcesSdr = "ACES SDR";
constexpr const char* kAcesSdrViewTransform = "ACES 1.0 - SDR Video";

// Linear Rec.709 (D65) -> CIE XYZ (D65), ITU-R BT.709 primaries: the display reference of an OCIO 2 config is
// CIE-XYZ-D65, and the sRGB display colour space comes back from it with the builtin XYZ -> sRGB transform.
// clang-format off
constexpr double kRec709ToXyzD65[16] = {
    0.4123907992659595, 0.3575843393838780, 0.1804807884018343, 0.0,
    0.2126390058715104, 0.7151686787677560, 0.0721923153607337, 0.0,
    0.0193308187155918, 0.1191947797946259, 0.9505321522496606, 0.0,
    0.0,                0.0,                0.0,                1.0};
// clang-format on

OCIO::BuiltinTransformRcPtr builtin(const char* style,
                                    OCIO::TransformDirection direction = OCIO::TRANSFORM_DIR_FORWARD) {
  OCIO::BuiltinTransformRcPtr t = OCIO::BuiltinTransform::Create();
  t->setStyle(style);
  t->setDirection(direction);
  return t;
}

// The whole config, in code: OCIO 2.1 has no built-in configs and we want no file to go missing at run time.
// Scene reference = linear Rec.709; display reference = CIE XYZ D65 (OCIO 2 convention); one display colour
// space (sRGB piecewise encoding) reached through one of two view transforms.
OCIO::ConstConfigRcPtr buildConfig() {
  OCIO::ConfigRcPtr config = OCIO::Config::Create();
  config->setName("manylights");
  config->setDescription("Built in code by engine/image/DisplayTransform.cpp");

  OCIO::ColorSpaceRcPtr linear = OCIO::ColorSpace::Create(OCIO::REFERENCE_SPACE_SCENE);
  linear->setName(kSceneLinear);
  linear->setFamily("Scene-linear");
  linear->setDescription(
      "Scene-linear radiance with Rec.709 primaries, D65 white (the renderer's working space)");
  config->addColorSpace(linear);  // the scene reference itself: no transform

  OCIO::ColorSpaceRcPtr display = OCIO::ColorSpace::Create(OCIO::REFERENCE_SPACE_DISPLAY);
  display->setName(kDisplayColorSpace);
  display->setFamily("Display");
  display->setDescription("sRGB display encoding (IEC 61966-2-1 piecewise curve), Rec.709 primaries");
  display->setTransform(builtin("DISPLAY - CIE-XYZ-D65_to_sRGB"), OCIO::COLORSPACE_DIR_FROM_REFERENCE);
  config->addColorSpace(display);

  config->setRole(OCIO::ROLE_SCENE_LINEAR, kSceneLinear);
  config->setRole(OCIO::ROLE_DEFAULT, kSceneLinear);
  config->setRole(OCIO::ROLE_REFERENCE, kSceneLinear);

  OCIO::ViewTransformRcPtr untoneMapped = OCIO::ViewTransform::Create(OCIO::REFERENCE_SPACE_SCENE);
  untoneMapped->setName(kViewUntoneMapped);
  untoneMapped->setDescription("No tone curve: linear Rec.709 to XYZ only");
  OCIO::MatrixTransformRcPtr toXyz = OCIO::MatrixTransform::Create();
  toXyz->setMatrix(kRec709ToXyzD65);
  untoneMapped->setTransform(toXyz, OCIO::VIEWTRANSFORM_DIR_FROM_REFERENCE);
  config->addViewTransform(untoneMapped);

  OCIO::ViewTransformRcPtr aces = OCIO::ViewTransform::Create(OCIO::REFERENCE_SPACE_SCENE);
  aces->setName(kAcesSdrViewTransform);
  aces->setDescription("ACES 1.0 RRT + SDR video ODT, as in the ACES studio configs");
  OCIO::GroupTransformRcPtr acesChain = OCIO::GroupTransform::Create();
  // Rec.709 -> ACEScg (AP1) -> ACES2065-1 (AP0) -> RRT+ODT SDR video (display-linear XYZ D65).
  acesChain->appendTransform(builtin("UTILITY - ACES-AP1_to_LINEAR-REC709_BFD", OCIO::TRANSFORM_DIR_INVERSE));
  acesChain->appendTransform(builtin("ACEScg_to_ACES2065-1"));
  acesChain->appendTransform(builtin("ACES-OUTPUT - ACES2065-1_to_CIE-XYZ-D65 - SDR-VIDEO_1.0"));
  aces->setTransform(acesChain, OCIO::VIEWTRANSFORM_DIR_FROM_REFERENCE);
  config->addViewTransform(aces);

  config->addDisplayView(kDisplay, kViewUntoneMapped, kViewUntoneMapped, kDisplayColorSpace, "", "", "");
  config->addDisplayView(kDisplay, kViewAcesSdr, kAcesSdrViewTransform, kDisplayColorSpace, "", "", "");

  config->validate();
  return config;
}

// Exposure and the NaN guard, applied before the OCIO processor on the CPU path.
inline float exposed(float v, float gain) { return std::isfinite(v) ? v * gain : 0.0f; }

inline uint8_t toByte(float v) {
  if (!(v > 0.0f)) return 0;  // also catches NaN
  if (v >= 1.0f) return 255;
  return uint8_t(v * 255.0f + 0.5f);
}

}  // namespace

struct DisplayTransform::Impl {
  std::string view;
  OCIO::ConstConfigRcPtr config;
  OCIO::ConstProcessorRcPtr processor;
  OCIO::ConstCPUProcessorRcPtr cpu;
};

const std::vector<std::string>& DisplayTransform::views() {
  static const std::vector<std::string> kViews = {kViewUntoneMapped, kViewAcesSdr};
  return kViews;
}

DisplayTransform::DisplayTransform(const std::string& view) : mImpl(std::make_unique<Impl>()) {
  const auto& known = views();
  if (std::find(known.begin(), known.end(), view) == known.end()) {
    std::string list;
    for (const std::string& v : known) list += (list.empty() ? "\"" : ", \"") + v + "\"";
    throw InputError("", "", concat("unknown display view \"", view, "\" (expected one of: ", list, ")"));
  }
  mImpl->view = view;
  try {
    // The config is immutable once built; one copy serves every instance.
    static const OCIO::ConstConfigRcPtr kConfig = buildConfig();
    mImpl->config = kConfig;
    OCIO::DisplayViewTransformRcPtr transform = OCIO::DisplayViewTransform::Create();
    transform->setSrc(kSceneLinear);
    transform->setDisplay(kDisplay);
    transform->setView(view.c_str());
    mImpl->processor = mImpl->config->getProcessor(transform);
    mImpl->cpu = mImpl->processor->getDefaultCPUProcessor();
  } catch (const OCIO::Exception& e) {
    throw RuntimeError(concat("OpenColorIO: cannot build the \"", view, "\" display transform: ", e.what()));
  }
}

DisplayTransform::~DisplayTransform() = default;

DisplayImage DisplayTransform::apply(const ImageLayer& linearRgba, float exposureEv) const {
  const size_t nc = linearRgba.channels.size();
  const size_t pixels = size_t(linearRgba.width) * size_t(linearRgba.height);
  if (nc != 4 && nc != 3)
    throw RuntimeError(concat("display transform: layer \"", linearRgba.name, "\" has ", nc,
                              " channels, expected RGB or RGBA"));
  if (linearRgba.data.size() != pixels * nc)
    throw RuntimeError(concat("display transform: layer \"", linearRgba.name, "\" holds ",
                              linearRgba.data.size(), " values, expected ", pixels * nc));

  const float gain = std::exp2(exposureEv);
  std::vector<float> rgb(pixels * 3);
  for (size_t i = 0; i < pixels; ++i)
    for (size_t c = 0; c < 3; ++c) rgb[i * 3 + c] = exposed(linearRgba.data[i * nc + c], gain);

  if (pixels > 0) {
    OCIO::PackedImageDesc desc(rgb.data(), long(linearRgba.width), long(linearRgba.height), 3);
    mImpl->cpu->apply(desc);
  }

  DisplayImage out;
  out.width = linearRgba.width;
  out.height = linearRgba.height;
  out.rgba8.resize(pixels * 4);
  for (size_t i = 0; i < pixels; ++i) {
    for (size_t c = 0; c < 3; ++c) out.rgba8[i * 4 + c] = toByte(rgb[i * 3 + c]);
    const float alpha = nc == 4 ? linearRgba.data[i * nc + 3] : 1.0f;
    out.rgba8[i * 4 + 3] = toByte(alpha);
  }
  return out;
}

void DisplayTransform::applyPixel(const float linearRgb[3], float exposureEv, float displayRgb[3]) const {
  const float gain = std::exp2(exposureEv);
  float p[3] = {exposed(linearRgb[0], gain), exposed(linearRgb[1], gain), exposed(linearRgb[2], gain)};
  mImpl->cpu->applyRGB(p);
  for (int c = 0; c < 3; ++c) displayRgb[c] = std::isfinite(p[c]) ? std::clamp(p[c], 0.0f, 1.0f) : 0.0f;
}

DisplayShader DisplayTransform::gpuShader(const std::string& functionName) const {
  DisplayShader shader;
  shader.functionName = functionName;
  try {
    OCIO::GpuShaderDescRcPtr desc = OCIO::GpuShaderDesc::CreateShaderDesc();
    desc->setLanguage(OCIO::GPU_LANGUAGE_GLSL_4_0);
    desc->setFunctionName(functionName.c_str());
    desc->setResourcePrefix("ocio_");
    mImpl->processor->getDefaultGPUProcessor()->extractGpuShaderInfo(desc);

    if (desc->getNumUniforms() > 0)
      throw RuntimeError(concat("display transform \"", mImpl->view, "\": the OCIO shader needs ",
                                desc->getNumUniforms(), " uniforms; only LUT textures are supported"));

    // 1D LUTs: OCIO hands them out as width x height textures (height 1: a real 1D texture).
    for (unsigned i = 0; i < desc->getNumTextures(); ++i) {
      const char* textureName = nullptr;
      const char* samplerName = nullptr;
      unsigned width = 0, height = 0;
      OCIO::GpuShaderDesc::TextureType channel = OCIO::GpuShaderDesc::TEXTURE_RGB_CHANNEL;
      OCIO::Interpolation interpolation = OCIO::INTERP_LINEAR;
      desc->getTexture(i, textureName, samplerName, width, height, channel, interpolation);
      const float* values = nullptr;
      desc->getTextureValues(i, values);
      DisplayLutTexture t;
      t.samplerName = samplerName;
      t.dimensions = height > 1 ? 2 : 1;
      t.width = int(width);
      t.height = int(height);
      t.depth = 1;
      t.channels = channel == OCIO::GpuShaderDesc::TEXTURE_RED_CHANNEL ? 1 : 3;
      t.linearFilter = interpolation != OCIO::INTERP_NEAREST;
      t.values.assign(values, values + size_t(width) * height * size_t(t.channels));
      shader.textures.push_back(std::move(t));
    }
    for (unsigned i = 0; i < desc->getNum3DTextures(); ++i) {
      const char* textureName = nullptr;
      const char* samplerName = nullptr;
      unsigned edge = 0;
      OCIO::Interpolation interpolation = OCIO::INTERP_LINEAR;
      desc->get3DTexture(i, textureName, samplerName, edge, interpolation);
      const float* values = nullptr;
      desc->get3DTextureValues(i, values);
      DisplayLutTexture t;
      t.samplerName = samplerName;
      t.dimensions = 3;
      t.width = t.height = t.depth = int(edge);
      t.channels = 3;
      t.linearFilter = interpolation != OCIO::INTERP_NEAREST;
      t.values.assign(values, values + size_t(edge) * edge * edge * 3);
      shader.textures.push_back(std::move(t));
    }
    shader.source = desc->getShaderText();
  } catch (const OCIO::Exception& e) {
    throw RuntimeError(
        concat("OpenColorIO: cannot generate the GPU shader for \"", mImpl->view, "\": ", e.what()));
  }
  return shader;
}

}  // namespace ml
