#pragma once
// The display transform, through OpenColorIO with a config built in code (OCIO 2.1 ships no built-in config).
// Scene-linear Rec.709 -> display. Views on the "sRGB" display:
//   "Un-tone-mapped": the sRGB display encoding of the clamped linear values (no tone curve);
//   "ACES SDR":       the ACES 1.0 SDR video output transform (Rec.709 -> ACES2065-1 -> SDR-VIDEO -> sRGB).
// Exposure (EV stops) is applied as a multiply by 2^EV before the transform.
#include <memory>
#include <string>
#include <vector>

#include "image/Image.h"

namespace ml {

// A texture the generated GPU shader needs (OCIO LUTs), with the data to upload.
struct DisplayLutTexture {
  std::string samplerName;   // the sampler uniform's name in the generated code
  int dimensions = 1;        // 1 (stored as a 2D texture of width x height by OCIO's convention), 2 or 3
  int width = 1, height = 1, depth = 1;
  int channels = 3;          // 1 (red) or 3 (RGB)
  bool linearFilter = true;  // OCIO's interpolation request
  std::vector<float> values; // width * height * depth * channels
};

struct DisplayShader {
  std::string functionName;  // vec4 functionName(vec4 linearRgba): returns the display-encoded colour in [0,1]
  std::string source;        // GLSL 4.x code that declares the samplers and defines the function
  std::vector<DisplayLutTexture> textures;
};

class DisplayTransform {
 public:
  static const std::vector<std::string>& views();  // {"Un-tone-mapped", "ACES SDR"}

  explicit DisplayTransform(const std::string& view);  // InputError for an unknown view
  ~DisplayTransform();
  DisplayTransform(const DisplayTransform&) = delete;
  DisplayTransform& operator=(const DisplayTransform&) = delete;

  // CPU path: linear RGBA float (width*height*4) -> 8-bit display RGBA; alpha is copied (clamped).
  DisplayImage apply(const ImageLayer& linearRgba, float exposureEv) const;
  // CPU path for one colour (tests compare it with the GPU pass).
  void applyPixel(const float linearRgb[3], float exposureEv, float displayRgb[3]) const;
  // GPU path: GLSL for the same processor; the tonemap pass compiles it.
  DisplayShader gpuShader(const std::string& functionName = "ocioDisplay") const;

 private:
  struct Impl;
  std::unique_ptr<Impl> mImpl;
};

}  // namespace ml
