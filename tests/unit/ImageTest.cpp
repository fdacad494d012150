// engine/image: EXR/PNG I/O, the OpenColorIO display transform, metrics.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>

#include "core/Error.h"
#include "image/DisplayTransform.h"
#include "image/Image.h"
#include "image/ImageIO.h"
#include "image/Metrics.h"
#include "TestSupport.h"

namespace fs = std::filesystem;
using ml::test::TempDir;
using namespace ml;

namespace {


ImageLayer makeLayer(const std::string& name, std::vector<std::string> channels, int w, int h,
                     float value = 0.0f) {
  ImageLayer layer;
  layer.name = name;
  layer.channels = std::move(channels);
  layer.width = w;
  layer.height = h;
  layer.data.assign(size_t(w) * h * layer.channels.size(), value);
  return layer;
}

// Distinct values per pixel, row and channel so that any flip or channel swap shows.
float gradient(int x, int y, int c, int w, int h) {
  return 0.01f + float(x) / float(w) + 2.0f * float(y) / float(h) + 0.25f * float(c);
}

LayeredImage makeTestImage(int w, int h) {
  LayeredImage image;
  ImageLayer combined = makeLayer("combined", {"R", "G", "B", "A"}, w, h);
  ImageLayer depth = makeLayer("depth", {"Z"}, w, h);
  ImageLayer normal = makeLayer("normal", {"X", "Y", "Z"}, w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 4; ++c) combined.at(x, y, c) = gradient(x, y, c, w, h);
      depth.at(x, y, 0) = 3.0f + float(y * w + x);
      for (int c = 0; c < 3; ++c) normal.at(x, y, c) = -1.0f + 0.1f * float(c) + 0.01f * float(x + y);
    }
  image.add(std::move(combined));
  image.add(std::move(depth));
  image.add(std::move(normal));
  return image;
}

void expectImagesNear(const LayeredImage& a, const LayeredImage& b, double relTol) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.layers.size(), b.layers.size());
  for (size_t l = 0; l < a.layers.size(); ++l) {
    const ImageLayer& la = a.layers[l];
    const ImageLayer& lb = b.layers[l];
    EXPECT_EQ(la.name, lb.name);
    ASSERT_EQ(la.channels, lb.channels) << la.name;
    ASSERT_EQ(la.data.size(), lb.data.size());
    for (size_t i = 0; i < la.data.size(); ++i)
      ASSERT_NEAR(la.data[i], lb.data[i], relTol * std::max(1.0, std::abs(double(la.data[i]))))
          << la.name << " value " << i;
  }
}

void writeGarbage(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary);
  out << bytes;
}

uint8_t displayByte(const DisplayTransform& t, float linear, float ev = 0.0f) {
  ImageLayer layer = makeLayer("combined", {"R", "G", "B", "A"}, 1, 1, linear);
  layer.data[3] = 1.0f;
  return t.apply(layer, ev).rgba8[0];
}

}  // namespace

// ---- LayeredImage ----

TEST(LayeredImage, AddFindReplaceAndRejectMismatch) {
  LayeredImage image;
  image.add(makeLayer("combined", {"R", "G", "B"}, 4, 2, 1.0f));
  EXPECT_EQ(image.width, 4);
  EXPECT_EQ(image.height, 2);
  image.add(makeLayer("depth", {"Z"}, 4, 2, 5.0f));
  image.add(makeLayer("combined", {"R", "G", "B"}, 4, 2, 2.0f));  // replaces
  ASSERT_EQ(image.layers.size(), 2u);
  ASSERT_NE(image.find("combined"), nullptr);
  EXPECT_EQ(image.find("combined")->data[0], 2.0f);
  EXPECT_EQ(image.find("missing"), nullptr);
  EXPECT_THROW(image.add(makeLayer("bad", {"R"}, 3, 2)), RuntimeError);
  ImageLayer wrongData = makeLayer("bad", {"R"}, 4, 2);
  wrongData.data.pop_back();
  EXPECT_THROW(image.add(wrongData), RuntimeError);
}

TEST(LayeredImage, CountNonFinite) {
  LayeredImage image;
  image.add(makeLayer("a", {"R", "G", "B"}, 2, 2, 1.0f));
  image.add(makeLayer("b", {"Z"}, 2, 2, 1.0f));
  EXPECT_EQ(countNonFinite(image), 0u);
  image.layers[0].data[1] = std::numeric_limits<float>::quiet_NaN();
  image.layers[1].data[0] = std::numeric_limits<float>::infinity();
  image.layers[1].data[2] = -std::numeric_limits<float>::infinity();
  EXPECT_EQ(countNonFinite(image.layers[0]), 1u);
  EXPECT_EQ(countNonFinite(image), 3u);
}

// ---- EXR ----

TEST(Exr, RoundTripFloatIsExactAndKeepsLayoutAndRowOrder) {
  TempDir dir;
  const LayeredImage image = makeTestImage(7, 5);
  const fs::path file = dir.path() / "sub" / "dir" / "float.exr";  // parent directories are created
  writeExr(file, image, ExrPixelType::Float);
  EXPECT_TRUE(fs::exists(file));
  EXPECT_FALSE(fs::exists(fs::path(file.string() + ".tmp")));
  const LayeredImage back = readExr(file);
  expectImagesNear(image, back, 0.0);
  // Row 0 is the top row: the gradient grows downwards.
  EXPECT_LT(back.layers[0].at(0, 0, 0), back.layers[0].at(0, 4, 0));
}

TEST(Exr, RoundTripHalfWithinHalfPrecision) {
  TempDir dir;
  const LayeredImage image = makeTestImage(9, 6);
  const fs::path file = dir.path() / "half.exr";
  writeExr(file, image, ExrPixelType::Half);
  const LayeredImage back = readExr(file);
  expectImagesNear(image, back, 1e-3);
}

TEST(Exr, HalfClampsValuesBeyondItsRangeInsteadOfWritingInf) {
  TempDir dir;
  LayeredImage image;
  image.add(makeLayer("combined", {"R", "G", "B"}, 2, 1, 1e6f));
  const fs::path file = dir.path() / "big.exr";
  writeExr(file, image, ExrPixelType::Half);
  const LayeredImage back = readExr(file);
  EXPECT_EQ(countNonFinite(back), 0u);
  EXPECT_FLOAT_EQ(back.layers[0].data[0], 65504.0f);
}

TEST(Exr, RefusesNonFiniteAndLeavesNoFile) {
  TempDir dir;
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    LayeredImage image = makeTestImage(4, 4);
    image.layers[2].data[5] = bad;
    const fs::path file = dir.path() / "bad.exr";
    EXPECT_THROW(writeExr(file, image), RuntimeError);
    EXPECT_FALSE(fs::exists(file));
    EXPECT_FALSE(fs::exists(fs::path(file.string() + ".tmp")));
  }
}

TEST(Exr, RefusesEmptyOrMismatchedImages) {
  TempDir dir;
  const fs::path file = dir.path() / "bad.exr";
  EXPECT_THROW(writeExr(file, LayeredImage{}), RuntimeError);
  LayeredImage noLayers;
  noLayers.width = noLayers.height = 2;
  EXPECT_THROW(writeExr(file, noLayers), RuntimeError);
  LayeredImage mismatched = makeTestImage(4, 4);
  mismatched.layers[1].width = 3;  // bypasses add()'s check on purpose
  EXPECT_THROW(writeExr(file, mismatched), RuntimeError);
  LayeredImage shortData = makeTestImage(4, 4);
  shortData.layers[0].data.resize(3);
  EXPECT_THROW(writeExr(file, shortData), RuntimeError);
  EXPECT_FALSE(fs::exists(file));
  EXPECT_FALSE(fs::exists(fs::path(file.string() + ".tmp")));
}

// A file written by another tool: no channel-order attribute, a default layer, a data window with an offset.
TEST(Exr, ForeignFileGetsConventionalChannelOrderAndOffsetDataWindow) {
  TempDir dir;
  const fs::path file = dir.path() / "foreign.exr";
  const int w = 3, h = 2;
  Imath::Box2i displayWindow(Imath::V2i(0, 0), Imath::V2i(9, 9));
  Imath::Box2i dataWindow(Imath::V2i(4, 5), Imath::V2i(4 + w - 1, 5 + h - 1));
  Imf::Header header(displayWindow, dataWindow);
  const char* names[] = {"R", "G", "B", "A", "normal.X", "normal.Y", "normal.Z", "uv.V", "uv.U"};
  std::vector<std::vector<float>> planes;
  Imf::FrameBuffer fb;
  for (int c = 0; c < int(std::size(names)); ++c) {
    header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
    std::vector<float>& plane = planes.emplace_back(size_t(w) * h);
    for (int i = 0; i < w * h; ++i) plane[i] = float(c * 100 + i);
  }
  for (int c = 0; c < int(std::size(names)); ++c)
    fb.insert(names[c],
              Imf::Slice::Make(Imf::FLOAT, planes[c].data(), dataWindow, sizeof(float), sizeof(float) * w));
  {
    Imf::OutputFile out(file.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(h);
  }

  const LayeredImage image = readExr(file);
  EXPECT_EQ(image.width, w);
  EXPECT_EQ(image.height, h);
  ASSERT_EQ(image.layers.size(), 3u);
  // OpenEXR lists channels alphabetically: "A","B","G","R","normal.*","uv.U","uv.V".
  EXPECT_EQ(image.layers[0].name, "");
  EXPECT_EQ(image.layers[0].channels, (std::vector<std::string>{"R", "G", "B", "A"}));
  EXPECT_EQ(image.layers[1].name, "normal");
  EXPECT_EQ(image.layers[1].channels, (std::vector<std::string>{"X", "Y", "Z"}));
  EXPECT_EQ(image.layers[2].name, "uv");
  EXPECT_EQ(image.layers[2].channels, (std::vector<std::string>{"U", "V"}));  // unknown names: file order
  // Values: channel c's value at pixel i is c*100 + i.
  EXPECT_EQ(image.layers[0].at(0, 0, 0), 0.0f);    // R, pixel 0
  EXPECT_EQ(image.layers[0].at(2, 1, 3), 305.0f);  // A, pixel 5
  EXPECT_EQ(image.layers[1].at(1, 0, 2), 601.0f);  // normal.Z, pixel 1
  EXPECT_EQ(image.layers[2].at(0, 1, 0), 803.0f);  // uv.U, pixel 3
}

TEST(Exr, MissingAndCorruptFilesGiveInputErrorNamingTheFile) {
  TempDir dir;
  const fs::path missing = dir.path() / "missing.exr";
  try {
    readExr(missing);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), missing.string());
  }

  const fs::path garbage = dir.path() / "garbage.exr";
  writeGarbage(garbage, "this is not an OpenEXR file at all");
  try {
    readExr(garbage);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), garbage.string());
    EXPECT_NE(std::string(e.what()).find("garbage.exr"), std::string::npos);
  }

  // A valid file cut in half.
  const fs::path truncated = dir.path() / "truncated.exr";
  writeExr(truncated, makeTestImage(64, 64), ExrPixelType::Float);
  fs::resize_file(truncated, fs::file_size(truncated) / 2);
  try {
    readExr(truncated);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), truncated.string());
  }
}

// ---- PNG ----

TEST(Png, RoundTripIsExact) {
  TempDir dir;
  DisplayImage image;
  image.width = 5;
  image.height = 3;
  for (int i = 0; i < image.width * image.height * 4; ++i)
    image.rgba8.push_back(uint8_t((i * 37 + 11) % 256));
  const fs::path file = dir.path() / "new" / "out.png";
  writePng(file, image);
  EXPECT_FALSE(fs::exists(fs::path(file.string() + ".tmp")));
  const DisplayImage back = readPng(file);
  EXPECT_EQ(back.width, image.width);
  EXPECT_EQ(back.height, image.height);
  EXPECT_EQ(back.rgba8, image.rgba8);
}

TEST(Png, BadInputs) {
  TempDir dir;
  DisplayImage wrong;
  wrong.width = 2;
  wrong.height = 2;
  wrong.rgba8.resize(3);
  const fs::path file = dir.path() / "wrong.png";
  EXPECT_THROW(writePng(file, wrong), RuntimeError);
  EXPECT_FALSE(fs::exists(file));
  EXPECT_THROW(readPng(dir.path() / "missing.png"), InputError);
  const fs::path garbage = dir.path() / "garbage.png";
  writeGarbage(garbage, "not a png");
  try {
    readPng(garbage);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), garbage.string());
  }
}

// ---- Display transform ----

TEST(DisplayTransform, ViewsAndUnknownView) {
  EXPECT_EQ(DisplayTransform::views(), (std::vector<std::string>{"Un-tone-mapped", "ACES SDR"}));
  try {
    DisplayTransform t("Filmic");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("unknown display view \"Filmic\""), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("ACES SDR"), std::string::npos);
  }
}

TEST(DisplayTransform, UntoneMappedIsTheSrgbEncoding) {
  DisplayTransform t("Un-tone-mapped");
  EXPECT_EQ(displayByte(t, 0.0f), 0);
  EXPECT_EQ(displayByte(t, 1.0f), 255);
  EXPECT_EQ(displayByte(t, 4.0f), 255);  // clamped, no tone curve
  EXPECT_NEAR(displayByte(t, 0.18f), 118, 1);
  EXPECT_NEAR(displayByte(t, 0.0031308f), 10, 1);  // 0.04045 * 255 = 10.3
  float rgb[3] = {0.18f, 0.0031308f, 1.0f}, out[3];
  t.applyPixel(rgb, 0.0f, out);
  EXPECT_NEAR(out[0], 0.4613, 2e-4);
  EXPECT_NEAR(out[1], 0.04045, 2e-5);
  EXPECT_NEAR(out[2], 1.0, 1e-5);
}

TEST(DisplayTransform, ExposureIsAMultiplyByTwoToTheEv) {
  for (const std::string& view : DisplayTransform::views()) {
    DisplayTransform t(view);
    float a[3] = {0.09f, 0.045f, 0.3f}, b[3] = {0.18f, 0.09f, 0.6f}, outA[3], outB[3];
    t.applyPixel(a, 1.0f, outA);
    t.applyPixel(b, 0.0f, outB);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(outA[c], outB[c], 1e-6) << view;
    EXPECT_EQ(displayByte(t, 0.09f, 1.0f), displayByte(t, 0.18f, 0.0f)) << view;
  }
}

TEST(DisplayTransform, AcesSdrIsAPlausibleMonotonicToneCurve) {
  DisplayTransform t("ACES SDR");
  const int mid = displayByte(t, 0.18f);
  EXPECT_GE(mid, 80);
  EXPECT_LE(mid, 140);
  // A ramp over many stops: monotonic, no NaN, saturating.
  float previous = -1.0f;
  for (double ev = -12.0; ev <= 16.0; ev += 0.25) {
    const float v = float(0.18 * std::exp2(ev));
    float rgb[3] = {v, v, v}, out[3];
    t.applyPixel(rgb, 0.0f, out);
    ASSERT_TRUE(std::isfinite(out[0])) << v;
    EXPECT_GE(out[0], previous) << v;
    EXPECT_LE(out[0], 1.0f);
    previous = out[0];
  }
  EXPECT_GT(previous, 0.99f);
  EXPECT_EQ(displayByte(t, 1e6f), 255);
}

TEST(DisplayTransform, NonFiniteInputIsTreatedAsZero) {
  for (const std::string& view : DisplayTransform::views()) {
    DisplayTransform t(view);
    ImageLayer layer = makeLayer("combined", {"R", "G", "B", "A"}, 3, 1, 0.5f);
    layer.data[11] = 0.25f;  // alpha of pixel 2
    ImageLayer zeroed = layer;
    layer.data[0] = std::numeric_limits<float>::quiet_NaN();
    layer.data[5] = std::numeric_limits<float>::infinity();
    layer.data[10] = -std::numeric_limits<float>::infinity();
    zeroed.data[0] = zeroed.data[5] = zeroed.data[10] = 0.0f;
    const DisplayImage out = t.apply(layer, 0.0f);
    EXPECT_EQ(out.rgba8, t.apply(zeroed, 0.0f).rgba8) << view;
    EXPECT_EQ(out.rgba8[3], 128);  // alpha 0.5 copied
    EXPECT_EQ(out.rgba8[11], 64);  // alpha 0.25 copied
    // The (ACES: non per-channel) transform of pure black is black.
    EXPECT_EQ(t.apply(makeLayer("c", {"R", "G", "B", "A"}, 1, 1, 0.0f), 0.0f).rgba8[0], 0) << view;
  }
}

TEST(DisplayTransform, GpuShaderHasTheFunctionForBothViews) {
  const bool dump = std::getenv("ML_DUMP_OCIO_GLSL") != nullptr;
  for (const std::string& view : DisplayTransform::views()) {
    DisplayTransform t(view);
    const DisplayShader shader = t.gpuShader("myDisplay");
    EXPECT_EQ(shader.functionName, "myDisplay");
    EXPECT_FALSE(shader.source.empty()) << view;
    EXPECT_NE(shader.source.find("vec4 myDisplay("), std::string::npos) << view;
    for (const DisplayLutTexture& tex : shader.textures) {
      EXPECT_NE(shader.source.find(tex.samplerName), std::string::npos);
      EXPECT_EQ(tex.values.size(), size_t(tex.width) * tex.height * tex.depth * tex.channels);
    }
    if (dump) {
      std::cout << "===== view \"" << view << "\": " << shader.textures.size() << " textures\n";
      for (const DisplayLutTexture& tex : shader.textures)
        std::cout << "  " << tex.samplerName << " dim " << tex.dimensions << " " << tex.width << "x"
                  << tex.height << "x" << tex.depth << " channels " << tex.channels << "\n";
      std::cout << shader.source << "\n";
    }
  }
}

// ---- Metrics ----

TEST(Metrics, KnownAnswers) {
  const int w = 4, h = 3;
  ImageLayer ref = makeLayer("ref", {"R", "G", "B", "A"}, w, h);
  for (size_t i = 0; i < ref.data.size(); ++i) ref.data[i] = 0.1f * float(i % 7);
  ImageLayer offset = ref;
  for (size_t i = 0; i < offset.data.size(); ++i)
    if (i % 4 != 3)
      offset.data[i] += 0.5f;  // RGB only; alpha is ignored anyway
    else
      offset.data[i] = 100.0f;
  EXPECT_NEAR(rmse(offset, ref), 0.5, 1e-6);
  EXPECT_NEAR(maxAbsDiff(offset, ref), 0.5, 1e-6);
  EXPECT_NEAR(rmse(ref, ref), 0.0, 1e-12);

  // relMse by hand.
  double expected = 0.0;
  int n = 0;
  for (int i = 0; i < w * h; ++i)
    for (int c = 0; c < 3; ++c) {
      const double r = ref.data[size_t(i) * 4 + c];
      const double t = offset.data[size_t(i) * 4 + c];
      expected += (t - r) * (t - r) / (r * r + kRelMseEpsilon);
      ++n;
    }
  EXPECT_NEAR(relMse(offset, ref), expected / n, 1e-6);
  EXPECT_NEAR(relMse(offset, ref, {}, 1.0), 0.0, 0.3);  // a larger epsilon damps it

  ImageLayer doubled = ref;
  for (float& v : doubled.data) v *= 2.0f;
  EXPECT_NEAR(energyRatio(doubled, ref), 2.0, 1e-6);
  const ImageLayer zero = makeLayer("z", {"R", "G", "B"}, w, h, 0.0f);
  EXPECT_EQ(energyRatio(zero, zero), 1.0);
  EXPECT_TRUE(std::isinf(energyRatio(ref, zero)));

  EXPECT_NEAR(metricByName("rmse", offset, ref), 0.5, 1e-6);
  EXPECT_NEAR(metricByName("energy", doubled, ref), 2.0, 1e-6);
  EXPECT_NEAR(metricByName("maxabs", offset, ref), 0.5, 1e-6);
  EXPECT_NEAR(metricByName("relmse", offset, ref), expected / n, 1e-6);
  EXPECT_THROW(metricByName("psnr", offset, ref), InputError);
}

TEST(Metrics, MaskRestrictsThePixels) {
  const int w = 4, h = 2;
  const ImageLayer ref = makeLayer("ref", {"R", "G", "B"}, w, h, 1.0f);
  ImageLayer test = ref;
  ImageLayer mask = makeLayer("mask", {"Y"}, w, h, 0.0f);
  // Pixel (1,0) differs by 2 and is masked in; pixel (3,1) differs by 10 and is masked out.
  for (int c = 0; c < 3; ++c) {
    test.at(1, 0, c) = 3.0f;
    test.at(3, 1, c) = 11.0f;
  }
  mask.at(1, 0, 0) = 1.0f;
  mask.at(2, 0, 0) = 0.7f;
  mask.at(3, 1, 0) = 0.5f;  // not > 0.5
  MetricOptions options;
  options.mask = &mask;
  EXPECT_NEAR(maxAbsDiff(test, ref, options), 2.0, 1e-9);
  EXPECT_NEAR(rmse(test, ref, options), std::sqrt(4.0 / 2.0), 1e-9);  // two pixels counted, one differs by 2
  EXPECT_NEAR(energyRatio(test, ref, options), 4.0 / 2.0, 1e-9);
  EXPECT_NEAR(maxAbsDiff(test, ref), 10.0, 1e-9);

  const ImageLayer emptyMask = makeLayer("mask", {"Y"}, w, h, 0.0f);
  options.mask = &emptyMask;
  EXPECT_THROW(rmse(test, ref, options), RuntimeError);
}

TEST(Metrics, SizeMismatchAndFewChannels) {
  const ImageLayer a = makeLayer("a", {"R", "G", "B"}, 4, 4, 1.0f);
  const ImageLayer b = makeLayer("b", {"R", "G", "B"}, 4, 3, 1.0f);
  EXPECT_THROW(rmse(a, b), RuntimeError);
  EXPECT_THROW(differenceImage(a, b, 1.0), RuntimeError);
  const ImageLayer wrongMask = makeLayer("m", {"Y"}, 2, 2, 1.0f);
  MetricOptions options;
  options.mask = &wrongMask;
  EXPECT_THROW(rmse(a, a, options), RuntimeError);

  ImageLayer depthA = makeLayer("depth", {"Z"}, 2, 2, 1.0f);
  const ImageLayer depthB = makeLayer("depth", {"Z"}, 2, 2, 1.0f);
  depthA.data[3] = 3.0f;
  EXPECT_NEAR(rmse(depthA, depthB), 1.0, 1e-9);  // sqrt(4 / 4)
}

TEST(Metrics, DifferenceImageRamp) {
  const ImageLayer ref = makeLayer("ref", {"R", "G", "B"}, 5, 1, 0.0f);
  ImageLayer test = ref;
  const float diffs[5] = {0.0f, 0.05f, 0.1f, 0.2f, 1.0f};  // scale 0.1: black, half red, red, yellow, white
  for (int x = 0; x < 5; ++x)
    for (int c = 0; c < 3; ++c) test.at(x, 0, c) = diffs[x];
  const DisplayImage d = differenceImage(test, ref, 0.1);
  ASSERT_EQ(d.rgba8.size(), 20u);
  auto px = [&](int x) { return std::vector<int>(d.rgba8.begin() + x * 4, d.rgba8.begin() + x * 4 + 4); };
  EXPECT_EQ(px(0), (std::vector<int>{0, 0, 0, 255}));
  EXPECT_NEAR(px(1)[0], 128, 1);
  EXPECT_EQ(px(1)[1], 0);
  EXPECT_EQ(px(2), (std::vector<int>{255, 0, 0, 255}));
  EXPECT_EQ(px(3), (std::vector<int>{255, 255, 0, 255}));
  EXPECT_EQ(px(4), (std::vector<int>{255, 255, 255, 255}));
  EXPECT_THROW(differenceImage(test, ref, 0.0), RuntimeError);
}
