#include "image/Image.h"

#include <algorithm>
#include <cmath>

#include "core/Error.h"
#include "core/Log.h"

namespace ml {

const ImageLayer* LayeredImage::find(const std::string& name) const {
  for (const ImageLayer& layer : layers)
    if (layer.name == name) return &layer;
  return nullptr;
}

ImageLayer* LayeredImage::find(const std::string& name) {
  for (ImageLayer& layer : layers)
    if (layer.name == name) return &layer;
  return nullptr;
}

ImageLayer& LayeredImage::add(ImageLayer layer) {
  // An empty image takes its size from its first layer, so callers need not set width/height twice.
  if (layers.empty() && width == 0 && height == 0) {
    width = layer.width;
    height = layer.height;
  }
  if (layer.width != width || layer.height != height)
    throw RuntimeError(concat("layer \"", layer.name, "\" is ", layer.width, "x", layer.height,
                              " but the image is ", width, "x", height));
  if (layer.channels.empty()) throw RuntimeError(concat("layer \"", layer.name, "\" has no channels"));
  const size_t expected = size_t(layer.width) * size_t(layer.height) * layer.channels.size();
  if (layer.data.size() != expected)
    throw RuntimeError(
        concat("layer \"", layer.name, "\" holds ", layer.data.size(), " values, expected ", expected));
  if (ImageLayer* existing = find(layer.name)) {
    *existing = std::move(layer);
    return *existing;
  }
  layers.push_back(std::move(layer));
  return layers.back();
}

size_t countNonFinite(const ImageLayer& layer) {
  return size_t(
      std::count_if(layer.data.begin(), layer.data.end(), [](float v) { return !std::isfinite(v); }));
}

size_t countNonFinite(const LayeredImage& image) {
  size_t n = 0;
  for (const ImageLayer& layer : image.layers) n += countNonFinite(layer);
  return n;
}

}  // namespace ml
