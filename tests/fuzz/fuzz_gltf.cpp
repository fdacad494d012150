// libFuzzer target: the glTF loader (engine/scene/GltfLoader.cpp through tinygltf). An input that starts with the
// binary magic "glTF" is written as input.glb, any other as input.gltf (the loader chooses by extension); a .gltf
// may refer to the fixture box.gltf's neighbours or embed its buffers and images as data URIs.
#include <cstring>

#include "FuzzFixtures.h"
#include "render/BuiltinProperties.h"
#include "scene/GltfLoader.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ml::fuzz::quietLogs();
  ml::fuzz::writeFixtures();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const auto file = ml::fuzz::writeFile(binary ? "input.glb" : "input.gltf", data, size);
  return ml::fuzz::runOne("fuzz_gltf", [&] {
    ml::Scene scene(ml::builtinProperties());
    ml::loadGltf(file, ml::GltfLoadOptions{}, scene);
  });
}
