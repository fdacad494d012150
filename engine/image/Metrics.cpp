#include "image/Metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/Error.h"
#include "core/Log.h"

namespace ml {

namespace {

void checkLayer(const ImageLayer& layer, const char* role) {
  const size_t expected = size_t(layer.width) * size_t(layer.height) * layer.channels.size();
  if (layer.channels.empty() || layer.data.size() != expected)
    throw RuntimeError(concat("metric: ", role, " layer \"", layer.name, "\" is malformed (",
                              layer.channels.size(), " channels, ", layer.data.size(), " values for ",
                              layer.width, "x", layer.height, ")"));
}

// Checks sizes and calls f(testValue, referenceValue) for every counted pixel and colour channel.
// Returns the number of (pixel, channel) samples visited.
template <typename F>
size_t forEachSample(const ImageLayer& test, const ImageLayer& reference, const MetricOptions& options,
                     F&& f) {
  checkLayer(test, "test");
  checkLayer(reference, "reference");
  if (test.width != reference.width || test.height != reference.height)
    throw RuntimeError(concat("metric: test image is ", test.width, "x", test.height,
                              " but the reference is ", reference.width, "x", reference.height));
  const ImageLayer* mask = options.mask;
  if (mask) {
    checkLayer(*mask, "mask");
    if (mask->width != test.width || mask->height != test.height)
      throw RuntimeError(concat("metric: mask is ", mask->width, "x", mask->height, " but the images are ",
                                test.width, "x", test.height));
  }
  // RGB = the first three channels; a layer with fewer (depth, a grey image) uses what it has.
  const size_t nc = std::min<size_t>(3, std::min(test.channels.size(), reference.channels.size()));
  const size_t tc = test.channels.size(), rc = reference.channels.size();
  const size_t pixels = size_t(test.width) * size_t(test.height);
  size_t samples = 0;
  for (size_t i = 0; i < pixels; ++i) {
    if (mask && !(mask->data[i * mask->channels.size()] > 0.5f)) continue;
    for (size_t c = 0; c < nc; ++c) f(double(test.data[i * tc + c]), double(reference.data[i * rc + c]));
    samples += nc;
  }
  // An average over nothing would silently pass any tolerance: say so instead.
  if (samples == 0) throw RuntimeError("metric: no pixels to compare (empty image or empty mask)");
  return samples;
}

}  // namespace

double rmse(const ImageLayer& test, const ImageLayer& reference, const MetricOptions& options) {
  double sum = 0.0;
  const size_t n =
      forEachSample(test, reference, options, [&](double t, double r) { sum += (t - r) * (t - r); });
  return std::sqrt(sum / double(n));
}

double relMse(const ImageLayer& test, const ImageLayer& reference, const MetricOptions& options,
              double epsilon) {
  double sum = 0.0;
  const size_t n = forEachSample(test, reference, options,
                                 [&](double t, double r) { sum += (t - r) * (t - r) / (r * r + epsilon); });
  return sum / double(n);
}

double energyRatio(const ImageLayer& test, const ImageLayer& reference, const MetricOptions& options) {
  double sumTest = 0.0, sumReference = 0.0;
  forEachSample(test, reference, options, [&](double t, double r) {
    sumTest += t;
    sumReference += r;
  });
  if (sumReference == 0.0) return sumTest == 0.0 ? 1.0 : std::numeric_limits<double>::infinity();
  return sumTest / sumReference;
}

double maxAbsDiff(const ImageLayer& test, const ImageLayer& reference, const MetricOptions& options) {
  double worst = 0.0;
  forEachSample(test, reference, options, [&](double t, double r) {
    const double d = std::abs(t - r);
    // NaN must not hide behind std::max: it makes the whole result NaN.
    worst = std::isnan(d) ? d : std::max(worst, d);
  });
  return worst;
}

double metricByName(const std::string& name, const ImageLayer& test, const ImageLayer& reference,
                    const MetricOptions& options) {
  if (name == "rmse") return rmse(test, reference, options);
  if (name == "relmse") return relMse(test, reference, options);
  if (name == "energy") return energyRatio(test, reference, options);
  if (name == "maxabs") return maxAbsDiff(test, reference, options);
  throw InputError("", "",
                   concat("unknown metric \"", name, "\" (expected one of: rmse, relmse, energy, maxabs)"));
}

DisplayImage differenceImage(const ImageLayer& test, const ImageLayer& reference, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw RuntimeError(concat("difference image: scale must be a positive number, got ", scale));
  checkLayer(test, "test");
  checkLayer(reference, "reference");
  if (test.width != reference.width || test.height != reference.height)
    throw RuntimeError(concat("difference image: test image is ", test.width, "x", test.height,
                              " but the reference is ", reference.width, "x", reference.height));
  const size_t nc = std::min<size_t>(3, std::min(test.channels.size(), reference.channels.size()));
  const size_t tc = test.channels.size(), rc = reference.channels.size();
  const size_t pixels = size_t(test.width) * size_t(test.height);

  DisplayImage out;
  out.width = test.width;
  out.height = test.height;
  out.rgba8.resize(pixels * 4);
  auto byte = [](double v) { return uint8_t(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5); };
  for (size_t i = 0; i < pixels; ++i) {
    double d = 0.0;
    for (size_t c = 0; c < nc; ++c)
      d += std::abs(double(test.data[i * tc + c]) - double(reference.data[i * rc + c]));
    d /= double(nc);
    // As declared: `scale` maps to full red; the ramp goes on to yellow at 2 scale and white at 3 scale
    // (clamped), so errors far beyond the tolerance stand out. NaN/Inf show as white.
    const double t = std::isfinite(d) ? std::clamp(d / scale, 0.0, 3.0) : 3.0;
    out.rgba8[i * 4 + 0] = byte(t);
    out.rgba8[i * 4 + 1] = byte(t - 1.0);
    out.rgba8[i * 4 + 2] = byte(t - 2.0);
    out.rgba8[i * 4 + 3] = 255;
  }
  return out;
}

}  // namespace ml
