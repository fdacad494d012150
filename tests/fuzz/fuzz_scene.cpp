// libFuzzer target: the scene JSON loader (engine/scene/SceneLoader.cpp), including the glTF and VDB files a scene
// refers to (the fixtures in FuzzFixtures.h) and the render settings block.
#include "FuzzFixtures.h"
#include "render/BuiltinProperties.h"
#include "scene/SceneLoader.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) { return ml::fuzz::initializeSceneTarget(); }

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = ml::fuzz::writeFile("input.json", data, size);
  return ml::fuzz::runOne("fuzz_scene", [&] { (void)ml::loadScene(file, ml::builtinProperties()); });
}
