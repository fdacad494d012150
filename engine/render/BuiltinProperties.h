#pragma once
// The registry of every setting the program knows: "render.*", "output.*" and each pass's own.
#include "core/Properties.h"

namespace ml {

const PropertyRegistry& builtinProperties();

}  // namespace ml
