#pragma once
// OpenEXR (linear, multi-layer) and PNG (display-referred, 8 bit) files.
// Writers are atomic: they write "<file>.tmp" and rename it, so a failure never leaves a half-written file
// under the real name. They refuse images that contain NaN or Inf (RuntimeError).
#include <filesystem>

#include "image/Image.h"

namespace ml {

enum class ExrPixelType { Half, Float };

// Channel names in the file are "<layer>.<channel>", e.g. "combined.R", "depth.Z". ZIP compression.
void writeExr(const std::filesystem::path& file, const LayeredImage& image, ExrPixelType type = ExrPixelType::Half);
// Reads every channel; channels "<layer>.<c>" are grouped into layers in file order, channels without a dot go
// into a layer named "" (the default layer of single-layer files). Throws InputError for missing/corrupt files.
LayeredImage readExr(const std::filesystem::path& file);

void writePng(const std::filesystem::path& file, const DisplayImage& image);
DisplayImage readPng(const std::filesystem::path& file);

}  // namespace ml
