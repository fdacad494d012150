#pragma once
// Resolves #include "file" in GLSL sources (no GL calls; unit-tested on the CPU).
// Each file gets a source-string number; "#line N id" directives keep compiler messages mappable to the real
// file and line, and translateLog() rewrites a driver's log ("0:12(3): error" on Mesa, "0(12) : error" on
// NVIDIA) into "glsl/passes/x/y.frag:12: error". Files are included once (like #pragma once).
#include <filesystem>
#include <string>
#include <vector>

namespace ml::gl {

// The glsl/ folder: $MANYLIGHTS_GLSL_DIR if set, else the source tree the engine was built from.
std::filesystem::path shaderRoot();

struct PreprocessedShader {
  std::string source;
  std::vector<std::string> files;  // index = source-string number used in #line; paths relative to the root
};

// entry: a path relative to `root`. prelude: lines inserted right after #version (e.g. "#define X 1\n");
// it is accounted as its own source string so line numbers stay right.
PreprocessedShader preprocessShader(const std::filesystem::path& root, const std::string& entry,
                                    const std::string& prelude = "");

std::string translateLog(const std::string& log, const std::vector<std::string>& files);

}  // namespace ml::gl
