#pragma once
// Scene JSON (format version 1) -> Scene. Every problem in the file (syntax, unknown key, wrong type, bad value,
// missing or broken referenced file) throws InputError naming the file and the JSON pointer.
#include <filesystem>

#include "scene/Scene.h"

namespace ml {

Scene loadScene(const std::filesystem::path& file, const PropertyRegistry& registry);

}  // namespace ml
