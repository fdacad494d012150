#include "gl/GpuTimer.h"

#include "core/Error.h"
#include "gl/Gl.h"

namespace ml::gl {

GpuTimer::~GpuTimer() {
  if (!mPool.empty()) glDeleteQueries(GLsizei(mPool.size()), mPool.data());
}

unsigned GpuTimer::query() {
  if (mUsed == mPool.size()) {
    GLuint q = 0;
    glGenQueries(1, &q);
    mPool.push_back(q);
  }
  return mPool[mUsed++];
}

void GpuTimer::beginFrame() {
  mUsed = 0;
  mScopes.clear();
  mOpen.clear();
}

void GpuTimer::begin(const std::string& name) {
  Scope s;
  s.name = name;
  s.begin = query();
  glQueryCounter(s.begin, GL_TIMESTAMP);
  mOpen.push_back(mScopes.size());
  mScopes.push_back(s);
}

void GpuTimer::end() {
  if (mOpen.empty()) throw RuntimeError("GpuTimer::end without begin");
  Scope& s = mScopes[mOpen.back()];
  mOpen.pop_back();
  s.end = query();
  glQueryCounter(s.end, GL_TIMESTAMP);
}

std::vector<std::pair<std::string, double>> GpuTimer::endFrame() {
  if (!mOpen.empty()) throw RuntimeError("GpuTimer::endFrame with open scopes");
  std::vector<std::pair<std::string, double>> out;
  for (const Scope& s : mScopes) {
    GLuint64 t0 = 0, t1 = 0;
    glGetQueryObjectui64v(s.begin, GL_QUERY_RESULT, &t0);
    glGetQueryObjectui64v(s.end, GL_QUERY_RESULT, &t1);
    out.emplace_back(s.name, t1 > t0 ? double(t1 - t0) * 1e-6 : 0.0);
  }
  return out;
}

}  // namespace ml::gl
