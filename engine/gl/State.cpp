#include "gl/State.h"

#include "gl/Gl.h"

namespace ml::gl {

namespace {
// Core profile needs a bound VAO even for attribute-less draws; one per context, created on first use.
GLuint emptyVertexArray() {
  static thread_local GLuint vao = 0;
  if (!vao) glCreateVertexArrays(1, &vao);
  return vao;
}
}  // namespace

void resetState() {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glUseProgram(0);
  glBindVertexArray(0);
  glDisable(GL_DEPTH_TEST);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glDisable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(0.0f, 0.0f);
  glDisable(GL_SCISSOR_TEST);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glFrontFace(GL_CCW);
  setClipDistances(0);
}

void bindDefaultFramebuffer() { glBindFramebuffer(GL_FRAMEBUFFER, 0); }
void setViewport(int x, int y, int width, int height) { glViewport(x, y, width, height); }

void setDepth(DepthTest test, bool write) {
  if (test == DepthTest::Off) {
    glDisable(GL_DEPTH_TEST);
  } else {
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(test == DepthTest::Less ? GL_LESS : test == DepthTest::LessEqual ? GL_LEQUAL : GL_ALWAYS);
  }
  glDepthMask(write ? GL_TRUE : GL_FALSE);
}

void setCull(Cull cull) {
  if (cull == Cull::None) {
    glDisable(GL_CULL_FACE);
  } else {
    glEnable(GL_CULL_FACE);
    glCullFace(cull == Cull::Back ? GL_BACK : GL_FRONT);
  }
}

void setPolygonOffset(float factor, float units) {
  if (factor == 0.0f && units == 0.0f) {
    glDisable(GL_POLYGON_OFFSET_FILL);
  } else {
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(factor, units);
  }
}

void clearColor(const Framebuffer& fb, int attachment, const glm::vec4& value) {
  glClearNamedFramebufferfv(fb.id(), GL_COLOR, attachment, &value.x);
}
void clearDepth(const Framebuffer& fb, float value) { glClearNamedFramebufferfv(fb.id(), GL_DEPTH, 0, &value); }

void drawTriangles(const VertexArray& vao, int indexCount, size_t firstIndex) {
  vao.bind();
  glDrawElements(GL_TRIANGLES, indexCount, GL_UNSIGNED_INT,
                 reinterpret_cast<const void*>(firstIndex * sizeof(unsigned)));
}

void drawTrianglesInstanced(const VertexArray& vao, int indexCount, size_t firstIndex, int instances) {
  vao.bind();
  glDrawElementsInstanced(GL_TRIANGLES, indexCount, GL_UNSIGNED_INT,
                          reinterpret_cast<const void*>(firstIndex * sizeof(unsigned)), instances);
}

void drawPoints(int count, float sizePixels) {
  glBindVertexArray(emptyVertexArray());
  glPointSize(sizePixels);
  glDrawArrays(GL_POINTS, 0, count);
  glPointSize(1.0f);
}

void setColorWrite(bool on) {
  const GLboolean v = on ? GL_TRUE : GL_FALSE;
  glColorMask(v, v, v, v);
}

void setAdditiveBlend(bool on) {
  if (!on) {
    glDisable(GL_BLEND);
    return;
  }
  glEnable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
  glBlendFunc(GL_ONE, GL_ONE);
}

void setClipDistances(int count) {
  // Eight is the least GL 4.5 guarantees (GL_MAX_CLIP_DISTANCES); the passes use at most four.
  constexpr int kGuaranteedClipDistances = 8;
  for (int i = 0; i < kGuaranteedClipDistances; ++i) {
    if (i < count) glEnable(GLenum(GL_CLIP_DISTANCE0 + i));
    else glDisable(GLenum(GL_CLIP_DISTANCE0 + i));
  }
}

int maxTextureSize() {
  GLint v = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &v);
  return int(v);
}

void drawFullscreenTriangle() {
  glBindVertexArray(emptyVertexArray());
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

void dispatchCompute(int x, int y, int z) { glDispatchCompute(GLuint(x), GLuint(y), GLuint(z)); }
void memoryBarrierAll() { glMemoryBarrier(GL_ALL_BARRIER_BITS); }
void finish() { glFinish(); }

void blitToDefaultFramebuffer(const Framebuffer& source, int srcWidth, int srcHeight, int dstWidth,
                              int dstHeight) {
  glBlitNamedFramebuffer(source.id(), 0, 0, 0, srcWidth, srcHeight, 0, 0, dstWidth, dstHeight,
                         GL_COLOR_BUFFER_BIT, GL_LINEAR);
}

}  // namespace ml::gl

#include "gl/DriverQuirks.h"

namespace ml::gl {
void syncRenderingBeforeCompute() { glMemoryBarrier(GL_ALL_BARRIER_BITS); }
}  // namespace ml::gl
