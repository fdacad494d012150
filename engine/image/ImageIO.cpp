#include "image/ImageIO.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringVectorAttribute.h>
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <system_error>

#include "core/Error.h"
#include "core/Log.h"

namespace ml {

namespace {

namespace fs = std::filesystem;

// Header attribute holding the full channel names in the order they were written: OpenEXR stores channels
// sorted by name, so without it "combined.R/G/B/A" would come back as A,B,G,R and layers in alphabetical
// order.
constexpr const char* kChannelOrderAttribute = "manylights/channelOrder";

// Largest finite half value; larger radiance would turn into Inf in a half file, which readers must never
// see.
constexpr float kHalfMax = 65504.0f;

// Writes through "<file>.tmp" and renames it over `file`, so a failed write never leaves a half-written file
// under the real name. The writer gets the temporary path; any exception removes the temporary file.
void writeAtomically(const fs::path& file, const char* what,
                     const std::function<void(const fs::path&)>& writer) {
  fs::path tmp = file;
  tmp += ".tmp";
  try {
    if (file.has_parent_path()) fs::create_directories(file.parent_path());
    writer(tmp);
    fs::rename(tmp, file);
  } catch (const std::exception& e) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw RuntimeError(concat("cannot write ", what, " file ", file.string(), ": ", e.what()));
  }
}

std::string fullChannelName(const ImageLayer& layer, const std::string& channel) {
  return layer.name.empty() ? channel : layer.name + "." + channel;
}

void validateForWriting(const fs::path& file, const LayeredImage& image) {
  auto fail = [&](const std::string& why) {
    throw RuntimeError(concat("cannot write ", file.string(), ": ", why));
  };
  if (image.width <= 0 || image.height <= 0)
    fail(concat("image is empty (", image.width, "x", image.height, ")"));
  if (image.layers.empty()) fail("image has no layers");
  std::set<std::string> names;
  for (const ImageLayer& layer : image.layers) {
    if (layer.width != image.width || layer.height != image.height)
      fail(concat("layer \"", layer.name, "\" is ", layer.width, "x", layer.height, ", the image ",
                  image.width, "x", image.height));
    if (layer.channels.empty()) fail(concat("layer \"", layer.name, "\" has no channels"));
    const size_t expected = size_t(layer.width) * size_t(layer.height) * layer.channels.size();
    if (layer.data.size() != expected)
      fail(concat("layer \"", layer.name, "\" holds ", layer.data.size(), " values, expected ", expected));
    for (const std::string& channel : layer.channels) {
      if (channel.empty()) fail(concat("layer \"", layer.name, "\" has a channel without a name"));
      if (!names.insert(fullChannelName(layer, channel)).second)
        fail(concat("channel \"", fullChannelName(layer, channel), "\" appears twice"));
    }
    if (size_t bad = countNonFinite(layer); bad > 0)
      fail(concat("layer \"", layer.name, "\" contains ", bad, " NaN/Inf values"));
  }
}

// Conventional position of a channel within its layer; unknown channels keep their file order after these.
int conventionalRank(const std::string& channel) {
  static const char* const kOrder[] = {"R", "G", "B", "A", "X", "Y", "Z"};
  for (int i = 0; i < int(std::size(kOrder)); ++i)
    if (channel == kOrder[i]) return i;
  return int(std::size(kOrder));
}

// Splits "a.b.c" into layer "a.b" and channel "c"; a name without a dot belongs to the default layer "".
std::pair<std::string, std::string> splitChannelName(const std::string& full) {
  const size_t dot = full.rfind('.');
  if (dot == std::string::npos) return {"", full};
  return {full.substr(0, dot), full.substr(dot + 1)};
}

// The channel names of a file in the order its layers should be rebuilt in.
std::vector<std::string> orderedChannelNames(const Imf::Header& header) {
  std::vector<std::string> fileOrder;
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it)
    fileOrder.emplace_back(it.name());

  // Our own files say how they were written; use that when it names exactly the channels present.
  if (const auto* attr = header.findTypedAttribute<Imf::StringVectorAttribute>(kChannelOrderAttribute)) {
    std::vector<std::string> written = attr->value();
    std::vector<std::string> a = written, b = fileOrder;
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    if (a == b) return written;
  }

  // Otherwise: layers in order of first appearance, R,G,B,A / X,Y,Z first within a layer, others in file
  // order.
  std::vector<std::string> layerOrder;
  std::map<std::string, std::vector<std::string>> byLayer;
  for (const std::string& full : fileOrder) {
    const std::string layer = splitChannelName(full).first;
    if (!byLayer.count(layer)) layerOrder.push_back(layer);
    byLayer[layer].push_back(full);
  }
  std::vector<std::string> result;
  for (const std::string& layer : layerOrder) {
    std::vector<std::string>& names = byLayer[layer];
    std::stable_sort(names.begin(), names.end(), [](const std::string& x, const std::string& y) {
      return conventionalRank(splitChannelName(x).second) < conventionalRank(splitChannelName(y).second);
    });
    result.insert(result.end(), names.begin(), names.end());
  }
  return result;
}

}  // namespace

void writeExr(const fs::path& file, const LayeredImage& image, ExrPixelType type) {
  validateForWriting(file, image);
  const Imf::PixelType pixelType = type == ExrPixelType::Half ? Imf::HALF : Imf::FLOAT;

  // Half copies of the layers (interleaved like the layers); float layers are written from their own memory.
  std::vector<std::vector<half>> halfData;
  size_t clamped = 0;
  if (type == ExrPixelType::Half) {
    for (const ImageLayer& layer : image.layers) {
      std::vector<half>& h = halfData.emplace_back(layer.data.size());
      for (size_t i = 0; i < layer.data.size(); ++i) {
        const float v = layer.data[i];
        const float c = std::clamp(v, -kHalfMax, kHalfMax);
        if (c != v) ++clamped;
        h[i] = half(c);
      }
    }
  }
  if (clamped > 0)
    logWarning(file.string(), ": ", clamped, " values beyond the half-float range were clamped to +-",
               kHalfMax);

  writeAtomically(file, "EXR", [&](const fs::path& tmp) {
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    header.lineOrder() = Imf::INCREASING_Y;  // row 0 = top, as in memory
    std::vector<std::string> channelOrder;
    Imf::FrameBuffer frameBuffer;
    const size_t elementSize = type == ExrPixelType::Half ? sizeof(half) : sizeof(float);
    for (size_t l = 0; l < image.layers.size(); ++l) {
      const ImageLayer& layer = image.layers[l];
      const size_t nc = layer.channels.size();
      const char* base = type == ExrPixelType::Half ? reinterpret_cast<const char*>(halfData[l].data())
                                                    : reinterpret_cast<const char*>(layer.data.data());
      for (size_t c = 0; c < nc; ++c) {
        const std::string name = fullChannelName(layer, layer.channels[c]);
        header.channels().insert(name, Imf::Channel(pixelType));
        channelOrder.push_back(name);
        frameBuffer.insert(
            name, Imf::Slice::Make(pixelType, base + c * elementSize, Imath::V2i(0, 0), image.width,
                                   image.height, nc * elementSize, nc * elementSize * size_t(image.width)));
      }
    }
    header.insert(kChannelOrderAttribute, Imf::StringVectorAttribute(channelOrder));
    Imf::OutputFile out(tmp.c_str(), header);  // closed at the end of this scope, before the rename
    out.setFrameBuffer(frameBuffer);
    out.writePixels(image.height);
  });
}

LayeredImage readExr(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string(), "", "EXR file not found");
  try {
    Imf::InputFile in(file.c_str());
    const Imf::Header& header = in.header();
    const Imath::Box2i dataWindow = header.dataWindow();
    const int width = dataWindow.max.x - dataWindow.min.x + 1;
    const int height = dataWindow.max.y - dataWindow.min.y + 1;
    if (width <= 0 || height <= 0) throw InputError(file.string(), "", "EXR file has an empty data window");

    const std::vector<std::string> names = orderedChannelNames(header);
    if (names.empty()) throw InputError(file.string(), "", "EXR file has no channels");

    LayeredImage image;
    image.width = width;
    image.height = height;
    for (const std::string& full : names) {
      const Imf::Channel& channel = header.channels()[full];
      if (channel.xSampling != 1 || channel.ySampling != 1)
        throw InputError(file.string(), "",
                         concat("channel \"", full, "\" is subsampled, which is not supported"));
      auto [layerName, channelName] = splitChannelName(full);
      ImageLayer* layer = image.find(layerName);
      if (!layer) {
        layer = &image.layers.emplace_back();
        layer->name = layerName;
        layer->width = width;
        layer->height = height;
      }
      layer->channels.push_back(channelName);
    }

    Imf::FrameBuffer frameBuffer;
    for (ImageLayer& layer : image.layers) {
      const size_t nc = layer.channels.size();
      layer.data.assign(size_t(width) * size_t(height) * nc, 0.0f);
      for (size_t c = 0; c < nc; ++c) {
        const std::string full =
            layer.name.empty() ? layer.channels[c] : layer.name + "." + layer.channels[c];
        // Any stored type (HALF, FLOAT, UINT) is converted to float by the library.
        frameBuffer.insert(full, Imf::Slice::Make(Imf::FLOAT, layer.data.data() + c, dataWindow,
                                                  nc * sizeof(float), nc * sizeof(float) * size_t(width)));
      }
    }
    in.setFrameBuffer(frameBuffer);
    in.readPixels(dataWindow.min.y, dataWindow.max.y);
    return image;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(file.string(), "", concat("cannot read EXR file: ", e.what()));
  }
}

void writePng(const fs::path& file, const DisplayImage& image) {
  if (image.width <= 0 || image.height <= 0)
    throw RuntimeError(
        concat("cannot write ", file.string(), ": image is empty (", image.width, "x", image.height, ")"));
  const size_t expected = size_t(image.width) * size_t(image.height) * 4;
  if (image.rgba8.size() != expected)
    throw RuntimeError(concat("cannot write ", file.string(), ": image holds ", image.rgba8.size(),
                              " bytes, expected ", expected));
  writeAtomically(file, "PNG", [&](const fs::path& tmp) {
    if (!stbi_write_png(tmp.c_str(), image.width, image.height, 4, image.rgba8.data(), image.width * 4))
      throw RuntimeError("stb_image_write failed");
  });
}

DisplayImage readPng(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string(), "", "PNG file not found");
  int width = 0, height = 0, channelsInFile = 0;
  stbi_uc* pixels = stbi_load(file.c_str(), &width, &height, &channelsInFile, 4);
  if (!pixels) {
    const char* reason = stbi_failure_reason();
    throw InputError(file.string(), "", concat("cannot read PNG file: ", reason ? reason : "unknown error"));
  }
  DisplayImage image;
  image.width = width;
  image.height = height;
  image.rgba8.assign(pixels, pixels + size_t(width) * size_t(height) * 4);
  stbi_image_free(pixels);
  return image;
}

}  // namespace ml
