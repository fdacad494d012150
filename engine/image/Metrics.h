#pragma once
// Image error metrics used by tests, captures and golden checks (FLIP is in Python: scripts/).
// All compare the first three channels (RGB) of two same-sized layers, optionally over a mask (mask value > 0.5
// means "counted"). Pixels are weighted equally; channels are averaged.
#include <string>

#include "image/Image.h"

namespace ml {

// Relative MSE's epsilon: keeps dark pixels from dominating; 0.01 as in pbrt/Mitsuba practice (linear radiance).
inline constexpr double kRelMseEpsilon = 0.01;

struct MetricOptions {
  const ImageLayer* mask = nullptr;  // one channel used (the first); same size
};

double rmse(const ImageLayer& test, const ImageLayer& reference, const MetricOptions& options = {});
// mean over pixels and channels of (t - r)^2 / (r^2 + eps)
double relMse(const ImageLayer& test, const ImageLayer& reference, const MetricOptions& options = {},
              double epsilon = kRelMseEpsilon);
// sum(test) / sum(reference) over RGB; 1 means energy conserved; reference sum 0 gives 1 if test sum is 0 too.
double energyRatio(const ImageLayer& test, const ImageLayer& reference, const MetricOptions& options = {});
// Largest absolute difference over RGB.
double maxAbsDiff(const ImageLayer& test, const ImageLayer& reference, const MetricOptions& options = {});

// Metric by name ("rmse", "relmse", "energy", "maxabs"); InputError for an unknown name.
double metricByName(const std::string& name, const ImageLayer& test, const ImageLayer& reference,
                    const MetricOptions& options = {});

// A false-colour difference picture (|t - r| averaged over RGB, scaled so `scale` maps to full red) for failures.
DisplayImage differenceImage(const ImageLayer& test, const ImageLayer& reference, double scale);

}  // namespace ml
