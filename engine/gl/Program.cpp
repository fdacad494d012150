#include "gl/Program.h"

#include <utility>

#include <glm/gtc/type_ptr.hpp>

#include "core/Error.h"
#include "core/Log.h"
#include "gl/Gl.h"
#include "gl/ShaderPreprocessor.h"

namespace ml::gl {

namespace {
GLenum glStage(Stage s) {
  switch (s) {
    case Stage::Vertex: return GL_VERTEX_SHADER;
    case Stage::Geometry: return GL_GEOMETRY_SHADER;
    case Stage::Fragment: return GL_FRAGMENT_SHADER;
    case Stage::Compute: return GL_COMPUTE_SHADER;
  }
  return GL_VERTEX_SHADER;
}

std::string shaderLog(GLuint shader) {
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(size_t(std::max(length, 1)), '\0');
  glGetShaderInfoLog(shader, length, nullptr, log.data());
  return log.c_str();
}
}  // namespace

Program::Program(std::vector<ShaderFile> files, std::string prelude, std::string text)
    : mFiles(std::move(files)), mPrelude(std::move(prelude)), mLabel(std::move(text)) {
  mId = build();
}

Program::~Program() {
  if (mId) glDeleteProgram(mId);
}
Program::Program(Program&& o) noexcept
    : mFiles(std::move(o.mFiles)),
      mPrelude(std::move(o.mPrelude)),
      mLabel(std::move(o.mLabel)),
      mId(std::exchange(o.mId, 0)),
      mLocations(std::move(o.mLocations)) {}
Program& Program::operator=(Program&& o) noexcept {
  if (this != &o) {
    if (mId) glDeleteProgram(mId);
    mFiles = std::move(o.mFiles);
    mPrelude = std::move(o.mPrelude);
    mLabel = std::move(o.mLabel);
    mId = std::exchange(o.mId, 0);
    mLocations = std::move(o.mLocations);
  }
  return *this;
}

Handle Program::build() const {
  const auto root = shaderRoot();
  std::vector<GLuint> shaders;
  auto cleanup = [&]() {
    for (GLuint s : shaders) glDeleteShader(s);
  };
  for (const auto& f : mFiles) {
    const PreprocessedShader pre = preprocessShader(root, f.path, mPrelude);
    const GLuint shader = glCreateShader(glStage(f.stage));
    shaders.push_back(shader);
    const char* src = pre.source.c_str();
    glShaderSource(shader, 1, &src, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      const std::string log = translateLog(shaderLog(shader), pre.files);
      cleanup();
      throw RuntimeError("shader compilation failed (" + mLabel + ", glsl/" + f.path + "):\n" + log);
    }
  }
  const GLuint program = glCreateProgram();
  for (GLuint s : shaders) glAttachShader(program, s);
  glLinkProgram(program);
  for (GLuint s : shaders) glDetachShader(program, s);
  cleanup();
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    std::string log(size_t(std::max(length, 1)), '\0');
    glGetProgramInfoLog(program, length, nullptr, log.data());
    glDeleteProgram(program);
    throw RuntimeError("program link failed (" + mLabel + "):\n" + std::string(log.c_str()));
  }
  if (glObjectLabel) glObjectLabel(GL_PROGRAM, program, GLsizei(mLabel.size()), mLabel.c_str());
  return program;
}

bool Program::reload() {
  try {
    const Handle fresh = build();
    if (mId) glDeleteProgram(mId);
    mId = fresh;
    mLocations.clear();
    return true;
  } catch (const RuntimeError& e) {
    logError(e.what());
    return false;
  }
}

void Program::use() const { glUseProgram(mId); }

int Program::location(const std::string& name) {
  auto it = mLocations.find(name);
  if (it != mLocations.end()) return it->second;
  const int loc = glGetUniformLocation(mId, name.c_str());
  mLocations.emplace(name, loc);
  return loc;
}

void Program::set(const std::string& n, int v) { glProgramUniform1i(mId, location(n), v); }
void Program::set(const std::string& n, unsigned v) { glProgramUniform1ui(mId, location(n), v); }
void Program::set(const std::string& n, float v) { glProgramUniform1f(mId, location(n), v); }
void Program::set(const std::string& n, const glm::vec2& v) { glProgramUniform2fv(mId, location(n), 1, &v.x); }
void Program::set(const std::string& n, const glm::vec3& v) { glProgramUniform3fv(mId, location(n), 1, &v.x); }
void Program::set(const std::string& n, const glm::vec4& v) { glProgramUniform4fv(mId, location(n), 1, &v.x); }
void Program::set(const std::string& n, const glm::ivec2& v) { glProgramUniform2iv(mId, location(n), 1, &v.x); }
void Program::set(const std::string& n, const glm::mat4& v) {
  glProgramUniformMatrix4fv(mId, location(n), 1, GL_FALSE, glm::value_ptr(v));
}

}  // namespace ml::gl
