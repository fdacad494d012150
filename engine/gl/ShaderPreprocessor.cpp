#include "gl/ShaderPreprocessor.h"

#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "core/Error.h"

#ifndef ML_GLSL_DIR
#define ML_GLSL_DIR "glsl"
#endif

namespace ml::gl {

namespace fs = std::filesystem;

fs::path shaderRoot() {
  if (const char* env = std::getenv("MANYLIGHTS_GLSL_DIR"); env && *env) return fs::path(env);
  return fs::path(ML_GLSL_DIR);
}

namespace {

std::string readText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw RuntimeError("cannot read shader file " + file.string());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Context {
  fs::path root;
  std::vector<std::string> files;
  std::set<std::string> included;
  std::string out;
  int depth = 0;
};

constexpr int kMaxIncludeDepth = 32;  // deeper than any sane header chain; stops include cycles early

int fileId(Context& c, const std::string& rel) {
  for (size_t i = 0; i < c.files.size(); ++i)
    if (c.files[i] == rel) return int(i);
  c.files.push_back(rel);
  return int(c.files.size() - 1);
}

void processFile(Context& c, const std::string& rel, bool isEntry) {
  if (++c.depth > kMaxIncludeDepth) throw RuntimeError("shader include depth exceeded at " + rel);
  const int id = fileId(c, rel);
  const std::string text = readText(c.root / rel);
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  static const std::regex includeRe(R"re(^\s*#\s*include\s*"([^"]+)"\s*$)re");
  // <...> includes are C++-only (inside #ifdef __cplusplus in glsl/shared/); GLSL never sees them.
  static const std::regex systemIncludeRe(R"(^\s*#\s*include\s*<[^>]+>\s*$)");
  static const std::regex versionRe(R"(^\s*#\s*version\b.*$)");
  static const std::regex pragmaOnceRe(R"(^\s*#\s*pragma\s+once\s*$)");
  if (!isEntry) c.out += "#line 1 " + std::to_string(id) + "\n";
  while (std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::smatch m;
    if (std::regex_match(line, m, includeRe)) {
      const fs::path target = m[1].str();
      // Relative to the including file first, then to the root.
      fs::path candidate = (fs::path(rel).parent_path() / target).lexically_normal();
      if (!fs::exists(c.root / candidate)) candidate = target.lexically_normal();
      if (!fs::exists(c.root / candidate))
        throw RuntimeError("glsl/" + rel + ":" + std::to_string(number) + ": cannot find include \"" +
                           target.string() + "\"");
      const std::string key = candidate.generic_string();
      if (!c.included.count(key)) {
        c.included.insert(key);
        processFile(c, key, false);
      }
      c.out += "#line " + std::to_string(number + 1) + " " + std::to_string(id) + "\n";
    } else if (std::regex_match(line, pragmaOnceRe) || std::regex_match(line, systemIncludeRe)) {
      c.out += "\n";
    } else if (isEntry && number == 1 && std::regex_match(line, versionRe)) {
      c.out += line + "\n";
    } else {
      c.out += line + "\n";
    }
  }
  --c.depth;
}

}  // namespace

PreprocessedShader preprocessShader(const fs::path& root, const std::string& entry, const std::string& prelude) {
  Context c;
  c.root = root;
  c.included.insert(fs::path(entry).lexically_normal().generic_string());
  // The entry must begin with #version; the prelude goes right after it.
  const std::string text = readText(root / entry);
  if (text.rfind("#version", 0) != 0)
    throw RuntimeError("glsl/" + entry + ":1: shader must start with #version");
  processFile(c, fs::path(entry).lexically_normal().generic_string(), true);
  std::string& out = c.out;
  const size_t firstNewline = out.find('\n');
  if (!prelude.empty()) {
    const int preludeId = fileId(c, "<prelude>");
    std::string inserted = "#line 1 " + std::to_string(preludeId) + "\n" + prelude;
    if (inserted.back() != '\n') inserted += "\n";
    inserted += "#line 2 0\n";
    out.insert(firstNewline + 1, inserted);
  }
  return {out, c.files};
}

std::string translateLog(const std::string& log, const std::vector<std::string>& files) {
  // Mesa: "0:12(3): error: ..."; NVIDIA: "0(12) : error C0000: ...".
  static const std::regex mesaRe(R"((^|\n)(\d+):(\d+)\((\d+)\))");
  // NVIDIA's " :" after the location is consumed so both come out as "file:line: error".
  static const std::regex nvidiaRe(R"((^|\n)(\d+)\((\d+)\)[ \t]*:)");
  auto name = [&](const std::string& id) {
    const size_t i = std::stoul(id);
    return i < files.size() ? (files[i] == "<prelude>" ? files[i] : "glsl/" + files[i]) : "source " + id;
  };
  std::string out;
  std::smatch m;
  std::string rest = log;
  const bool mesa = std::regex_search(log, mesaRe);
  const std::regex& re = mesa ? mesaRe : nvidiaRe;
  while (std::regex_search(rest, m, re)) {
    out += m.prefix().str() + m[1].str() + name(m[2].str()) + ":" + m[3].str();
    out += mesa ? ":" + m[4].str() : std::string(":");
    rest = m.suffix().str();
  }
  return out + rest;
}

}  // namespace ml::gl
