// Fuzz builds only (MANYLIGHTS_FUZZ=ON): tinygltf compiled from its header into ml_scene instead of Debian's shared
// library, so that libFuzzer's coverage instrumentation and AddressSanitizer reach its glTF/GLB parser (fuzz_gltf
// then explores tinygltf's code paths, not only ours). stb_image stays the system's library.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
