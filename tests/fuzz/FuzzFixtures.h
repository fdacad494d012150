#pragma once
// Files the fuzzed scenes and captures may refer to, written once into the fuzzer's work folder: a one-triangle
// glTF (buffer as a data URI), a 4³ density grid (grid.vdb) and a valid scene (scene.json). The seed corpora
// (tests/fuzz/make_corpus.py) point their "file", "vdb" and "scene" fields at these names, so fuzzing goes past
// "file not found" into the referenced loaders.
#include <string>
#include <vector>

#include "FuzzSupport.h"
#include "render/BuiltinProperties.h"
#include "scene/VdbLoader.h"

namespace ml::fuzz {

inline void writeFixtures() {
  static const bool done = [] {
    // One triangle: positions (3 × vec3 float) then indices (3 × uint16, padded), base64 of 42 bytes.
    writeText("box.gltf", R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
 "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
 "buffers": [{"byteLength": 42, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIA"}],
 "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
               {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]})");
    std::vector<float> values(64, 0.5f);
    ml::writeVdbGrid(workDir() / "grid.vdb", "density", {4, 4, 4}, values, 0.1, {0.0, 0.0, 0.0});
    writeText("scene.json", R"({"version": 1, "camera": {"position": [0, 1, 3], "target": [0, 1, 0]},
 "objects": [{"type": "quad", "size": [2, 2]}],
 "lights": [{"type": "spot", "position": [0, 2, 0], "direction": [0, -1, 0], "intensity": [1, 1, 1]}]})");
    return true;
  }();
  (void)done;
}

// LLVMFuzzerInitialize of the targets that load scenes and captures: quiet logs, the fixtures, the settings registry
// built once outside the measured inputs.
inline int initializeSceneTarget() {
  quietLogs();
  writeFixtures();
  (void)ml::builtinProperties();
  return 0;
}

}  // namespace ml::fuzz
