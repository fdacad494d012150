#pragma once
// Linear float images with named layers (the EXR model) and 8-bit display images (the PNG model).
// Row 0 is the top row everywhere in this module; GL readbacks are flipped once, where they are read.
#include <cstdint>
#include <string>
#include <vector>

namespace ml {

struct ImageLayer {
  std::string name;                   // "combined", "direct", "albedo", "normal", "depth", ...
  std::vector<std::string> channels;  // e.g. {"R","G","B","A"}, {"X","Y","Z"}, {"Z"}
  int width = 0, height = 0;
  std::vector<float> data;            // interleaved, width * height * channels.size()

  size_t channelCount() const { return channels.size(); }
  float& at(int x, int y, int c) { return data[(size_t(y) * width + x) * channels.size() + c]; }
  float at(int x, int y, int c) const { return data[(size_t(y) * width + x) * channels.size() + c]; }
};

struct LayeredImage {
  int width = 0, height = 0;
  std::vector<ImageLayer> layers;

  const ImageLayer* find(const std::string& name) const;
  ImageLayer* find(const std::string& name);
  // Adds (or replaces) a layer; its size must match the image.
  ImageLayer& add(ImageLayer layer);
};

struct DisplayImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba8;  // 4 bytes a pixel, display-referred (already encoded for the display)
};

// Counts NaN and Inf values in a layer (tests and writers refuse images with any).
size_t countNonFinite(const ImageLayer& layer);
size_t countNonFinite(const LayeredImage& image);

}  // namespace ml
