// ShaderPreprocessor (CPU only): #include resolution, include-once, #line bookkeeping that maps every line of
// the output back to its file and line, the prelude, and translation of Mesa / NVIDIA compiler logs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/Error.h"
#include "gl/ShaderPreprocessor.h"
#include "TestSupport.h"

namespace ml::gl {
namespace {

namespace fs = std::filesystem;

// A scratch glsl/ tree.
struct GlslTree : ml::test::TempDir {
  const fs::path& root() const { return path(); }
};


std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

struct Origin {
  int source = 0;
  int line = 0;
};

// Follows "#line N S" directives like a GLSL (>= 3.30) compiler: the line after the directive is line N of
// source string S. Returns, for every output line that is not a #line directive, where the compiler thinks it is.
std::vector<std::pair<std::string, Origin>> mapLines(const std::string& source) {
  static const std::regex lineRe(R"(^#line (\d+) (\d+)$)");
  std::vector<std::pair<std::string, Origin>> out;
  Origin cur{0, 1};
  for (const std::string& l : splitLines(source)) {
    std::smatch m;
    if (std::regex_match(l, m, lineRe)) {
      cur = {std::stoi(m[2].str()), std::stoi(m[1].str())};
      continue;
    }
    out.emplace_back(l, cur);
    ++cur.line;
  }
  return out;
}

// Every non-directive output line is either the original line its #line origin names, or an empty line
// standing for a removed directive (#pragma once, #include <...>).
void expectLinesMapBack(const fs::path& root, const PreprocessedShader& s, const std::string& prelude = "") {
  std::map<int, std::vector<std::string>> originals;
  for (size_t i = 0; i < s.files.size(); ++i)
    originals[int(i)] = s.files[i] == "<prelude>" ? splitLines(prelude) : [&] {
      std::ifstream in(root / s.files[i], std::ios::binary);
      std::stringstream t;
      t << in.rdbuf();
      return splitLines(t.str());
    }();
  for (const auto& [text, origin] : mapLines(s.source)) {
    ASSERT_TRUE(originals.count(origin.source)) << "source " << origin.source << " for: " << text;
    const auto& lines = originals[origin.source];
    ASSERT_GE(origin.line, 1) << text;
    ASSERT_LE(origin.line, int(lines.size())) << s.files[origin.source] << " line " << origin.line << ": " << text;
    const std::string& orig = lines[origin.line - 1];
    if (text.empty() && orig != text) {
      static const std::regex removable(R"(^\s*#\s*(pragma\s+once|include\s*<[^>]+>)\s*$)");
      EXPECT_TRUE(std::regex_match(orig, removable))
          << s.files[origin.source] << ":" << origin.line << " blanked: " << orig;
    } else {
      EXPECT_EQ(text, orig) << s.files[origin.source] << ":" << origin.line;
    }
  }
}

// main.frag includes lib/a.glsl (found next to nothing, so via the root) and lib/a.glsl includes b.glsl
// (relative to lib/). b.glsl is included by both but emitted once.
void writeBasicTree(const GlslTree& t) {
  t.write("passes/main.frag",
          "#version 450 core\n"            // 1
          "#include \"lib/a.glsl\"\n"      // 2
          "#include \"lib/b.glsl\"\n"      // 3
          "out vec4 o;\n"                  // 4
          "void main() { o = vec4(f()); }\n");  // 5
  t.write("lib/a.glsl",
          "#pragma once\n"                 // 1
          "#include \"b.glsl\"\n"          // 2
          "float f() { return g(); }\n");  // 3
  t.write("lib/b.glsl",
          "#pragma once\n"                 // 1
          "float g() {\n"                  // 2
          "  return 1.0;\n"                // 3
          "}\n");                          // 4
}

TEST(ShaderPreprocessor, ResolvesIncludesOnceWithLineDirectives) {
  GlslTree t;
  writeBasicTree(t);
  const PreprocessedShader s = preprocessShader(t.root(), "passes/main.frag");
  EXPECT_EQ(s.files, (std::vector<std::string>{"passes/main.frag", "lib/a.glsl", "lib/b.glsl"}));
  EXPECT_EQ(s.source.find("#include"), std::string::npos) << s.source;
  EXPECT_EQ(s.source.rfind("#version 450 core\n", 0), 0u);
  // Each file's body appears exactly once.
  size_t count = 0;
  for (size_t p = s.source.find("float g()"); p != std::string::npos; p = s.source.find("float g()", p + 1)) ++count;
  EXPECT_EQ(count, 1u) << s.source;
  EXPECT_LT(s.source.find("float g()"), s.source.find("float f()"));  // b before a: a includes it first
  expectLinesMapBack(t.root(), s);
}

TEST(ShaderPreprocessor, IncludeRelativeToIncludingFileWinsOverRoot) {
  GlslTree t;
  t.write("main.frag", "#version 450\n#include \"pass/x.glsl\"\n");
  t.write("pass/x.glsl", "#include \"util.glsl\"\n");
  t.write("pass/util.glsl", "float local;\n");
  t.write("util.glsl", "float rootLevel;\n");
  const PreprocessedShader s = preprocessShader(t.root(), "main.frag");
  EXPECT_NE(s.source.find("float local;"), std::string::npos);
  EXPECT_EQ(s.source.find("rootLevel"), std::string::npos);
  EXPECT_EQ(s.files, (std::vector<std::string>{"main.frag", "pass/x.glsl", "pass/util.glsl"}));
  // "../util.glsl" from pass/ reaches the root one, normalised.
  t.write("pass/y.glsl", "#include \"../util.glsl\"\n");
  t.write("main2.frag", "#version 450\n#include \"pass/y.glsl\"\n#include \"util.glsl\"\n");
  const PreprocessedShader s2 = preprocessShader(t.root(), "main2.frag");
  EXPECT_EQ(s2.files, (std::vector<std::string>{"main2.frag", "pass/y.glsl", "util.glsl"}));
  size_t count = 0;
  for (size_t p = s2.source.find("rootLevel"); p != std::string::npos; p = s2.source.find("rootLevel", p + 1)) ++count;
  EXPECT_EQ(count, 1u);
  expectLinesMapBack(t.root(), s2);
}

TEST(ShaderPreprocessor, TranslateLogMesa) {
  GlslTree t;
  writeBasicTree(t);
  const PreprocessedShader s = preprocessShader(t.root(), "passes/main.frag");
  // Source 1 line 3 is "float f() ..." in lib/a.glsl; source 0 line 4 is "out vec4 o;".
  const auto mapped = mapLines(s.source);
  bool sawA3 = false, sawMain4 = false;
  for (const auto& [text, o] : mapped) {
    if (text == "float f() { return g(); }") { EXPECT_EQ(o.source, 1); EXPECT_EQ(o.line, 3); sawA3 = true; }
    if (text == "out vec4 o;") { EXPECT_EQ(o.source, 0); EXPECT_EQ(o.line, 4); sawMain4 = true; }
  }
  EXPECT_TRUE(sawA3 && sawMain4);
  const std::string log = "0:4(5): error: x\n1:3(1): error: y\n2:3(9): warning: z\n";
  EXPECT_EQ(translateLog(log, s.files),
            "glsl/passes/main.frag:4:5: error: x\nglsl/lib/a.glsl:3:1: error: y\nglsl/lib/b.glsl:3:9: warning: z\n");
  // An id with no file is named as a source number.
  EXPECT_EQ(translateLog("7:1(1): error: q", s.files), "source 7:1:1: error: q");
  // Text without locations passes through.
  EXPECT_EQ(translateLog("link failed\n", s.files), "link failed\n");
}

TEST(ShaderPreprocessor, TranslateLogNvidia) {
  const std::vector<std::string> files = {"passes/x/y.frag", "common/math.glsl"};
  EXPECT_EQ(translateLog("0(12) : error C0000: syntax error\n1(2) : warning C7022: unused\n", files),
            "glsl/passes/x/y.frag:12: error C0000: syntax error\nglsl/common/math.glsl:2: warning C7022: unused\n");
}

TEST(ShaderPreprocessor, PreludeAfterVersionIsItsOwnSourceString) {
  GlslTree t;
  writeBasicTree(t);
  const std::string prelude = "#define A 1\n#define B 2\n";
  const PreprocessedShader s = preprocessShader(t.root(), "passes/main.frag", prelude);
  ASSERT_EQ(s.files.size(), 4u);
  EXPECT_EQ(s.files.back(), "<prelude>");
  const auto lines = splitLines(s.source);
  ASSERT_GE(lines.size(), 5u);
  EXPECT_EQ(lines[0], "#version 450 core");
  EXPECT_EQ(lines[1], "#line 1 3");
  EXPECT_EQ(lines[2], "#define A 1");
  EXPECT_EQ(lines[3], "#define B 2");
  EXPECT_EQ(lines[4], "#line 2 0");
  expectLinesMapBack(t.root(), s, prelude);
  EXPECT_EQ(translateLog("3:2(1): error: B\n0:4(1): error: o\n", s.files),
            "<prelude>:2:1: error: B\nglsl/passes/main.frag:4:1: error: o\n");
  // A prelude without a final newline gets one.
  const PreprocessedShader s2 = preprocessShader(t.root(), "passes/main.frag", "#define C 3");
  EXPECT_NE(s2.source.find("#define C 3\n#line 2 0\n"), std::string::npos);
  // No prelude: no prelude source string.
  EXPECT_EQ(preprocessShader(t.root(), "passes/main.frag").files.size(), 3u);
}

TEST(ShaderPreprocessor, MissingIncludeNamesIncludingFileAndLine) {
  GlslTree t;
  t.write("main.frag", "#version 450\n#include \"lib/ok.glsl\"\n");
  t.write("lib/ok.glsl", "// ok\n\n#include \"nothere.glsl\"\n");
  try {
    preprocessShader(t.root(), "main.frag");
    FAIL() << "expected an error";
  } catch (const RuntimeError& e) {
    EXPECT_HAS(std::string(e.what()), "glsl/lib/ok.glsl:3:");
    EXPECT_HAS(std::string(e.what()), "nothere.glsl");
  }
}

TEST(ShaderPreprocessor, RefusesShaderWithoutVersion) {
  GlslTree t;
  t.write("nover.frag", "// comment first\n#version 450\nvoid main() {}\n");
  try {
    preprocessShader(t.root(), "nover.frag");
    FAIL() << "expected an error";
  } catch (const RuntimeError& e) {
    EXPECT_HAS(std::string(e.what()), "glsl/nover.frag:1");
    EXPECT_HAS(std::string(e.what()), "#version");
  }
  EXPECT_THROW(preprocessShader(t.root(), "missing.frag"), RuntimeError);
}

TEST(ShaderPreprocessor, IncludeCyclesTerminate) {
  GlslTree t;
  t.write("main.frag", "#version 450\n#include \"a.glsl\"\n#include \"main.frag\"\nvoid main() {}\n");
  t.write("a.glsl", "#include \"b.glsl\"\nfloat a;\n");
  t.write("b.glsl", "#include \"a.glsl\"\n#include \"main.frag\"\nfloat b;\n");
  const PreprocessedShader s = preprocessShader(t.root(), "main.frag");
  EXPECT_EQ(s.files, (std::vector<std::string>{"main.frag", "a.glsl", "b.glsl"}));
  size_t count = 0;
  for (size_t p = s.source.find("#version"); p != std::string::npos; p = s.source.find("#version", p + 1)) ++count;
  EXPECT_EQ(count, 1u);
  EXPECT_LT(s.source.find("float b;"), s.source.find("float a;"));
  expectLinesMapBack(t.root(), s);
}

TEST(ShaderPreprocessor, DeepIncludeChainIsRefused) {
  GlslTree t;
  t.write("main.frag", "#version 450\n#include \"c0.glsl\"\n");
  for (int i = 0; i < 40; ++i)
    t.write("c" + std::to_string(i) + ".glsl", "#include \"c" + std::to_string(i + 1) + ".glsl\"\n");
  t.write("c40.glsl", "float end;\n");
  EXPECT_THROW(preprocessShader(t.root(), "main.frag"), RuntimeError);
}

TEST(ShaderPreprocessor, SystemIncludesAndPragmaOnceAreBlanked) {
  GlslTree t;
  t.write("main.frag", "#version 450\n#include \"shared/X.h\"\nvoid main() {}\n");
  t.write("shared/X.h",
          "#pragma once\n"
          "#ifdef __cplusplus\n"
          "#include <glm/glm.hpp>\n"
          "  # include <cstdint>\n"
          "#endif\n"
          "#define X 1\n");
  const PreprocessedShader s = preprocessShader(t.root(), "main.frag");
  EXPECT_EQ(s.source.find("#include"), std::string::npos) << s.source;
  EXPECT_EQ(s.source.find("pragma"), std::string::npos) << s.source;
  EXPECT_EQ(s.source.find("glm"), std::string::npos) << s.source;
  EXPECT_NE(s.source.find("#ifdef __cplusplus\n\n\n#endif\n"), std::string::npos) << s.source;
  expectLinesMapBack(t.root(), s);
}

TEST(ShaderPreprocessor, CrlfLines) {
  GlslTree t;
  t.write("main.frag", "#version 450\r\n#include \"a.glsl\"\r\nvoid main() {}\r\n");
  t.write("a.glsl", "float a;\r\n");
  const PreprocessedShader s = preprocessShader(t.root(), "main.frag");
  EXPECT_EQ(s.source.find('\r'), std::string::npos);
  EXPECT_NE(s.source.find("float a;\n"), std::string::npos);
}

TEST(ShaderPreprocessor, EveryRealEntryShader) {
  const fs::path root = fs::path(ML_SOURCE_DIR) / "glsl";
  ASSERT_TRUE(fs::is_directory(root));
  int entries = 0;
  for (const auto& de : fs::recursive_directory_iterator(root)) {
    if (!de.is_regular_file()) continue;
    const std::string ext = de.path().extension().string();
    if (ext != ".vert" && ext != ".frag" && ext != ".comp" && ext != ".geom") continue;
    const std::string rel = fs::relative(de.path(), root).generic_string();
    SCOPED_TRACE(rel);
    ++entries;
    PreprocessedShader s;
    ASSERT_NO_THROW(s = preprocessShader(root, rel, "#define ML_TEST_PRELUDE 1\n"));
    EXPECT_EQ(s.source.find("#include"), std::string::npos);
    const auto lines = splitLines(s.source);
    ASSERT_FALSE(lines.empty());
    EXPECT_EQ(lines[0].rfind("#version", 0), 0u) << lines[0];
    for (size_t i = 1; i < lines.size(); ++i) EXPECT_EQ(lines[i].find("#version"), std::string::npos) << i;
    EXPECT_EQ(s.files.front(), rel);
    expectLinesMapBack(root, s, "#define ML_TEST_PRELUDE 1\n");
  }
  EXPECT_GE(entries, 8);
}

TEST(ShaderPreprocessor, ShaderRootHonoursEnvironment) {
  const char* old = std::getenv("MANYLIGHTS_GLSL_DIR");
  const std::string saved = old ? old : "";
  setenv("MANYLIGHTS_GLSL_DIR", "/tmp/some_glsl", 1);
  EXPECT_EQ(shaderRoot(), fs::path("/tmp/some_glsl"));
  if (old) setenv("MANYLIGHTS_GLSL_DIR", saved.c_str(), 1); else unsetenv("MANYLIGHTS_GLSL_DIR");
}

}  // namespace
}  // namespace ml::gl
