#pragma once
// GL pipeline state, set explicitly by each pass. The renderer calls resetState() between passes so that no pass
// inherits another's state.
#include <glm/glm.hpp>

#include "gl/Resources.h"

namespace ml::gl {

enum class DepthTest { Off, Less, LessEqual, Always };
enum class Cull { None, Back, Front };

void resetState();
void bindDefaultFramebuffer();
void setViewport(int x, int y, int width, int height);
void setDepth(DepthTest test, bool write);
void setCull(Cull cull);
// Polygon offset for shadow rendering (slope factor, constant units); 0, 0 disables it.
void setPolygonOffset(float factor, float units);
void clearColor(const Framebuffer& fb, int attachment, const glm::vec4& value);
void clearDepth(const Framebuffer& fb, float value);

void drawTriangles(const VertexArray& vao, int indexCount, size_t firstIndex = 0);
// `instances` copies of the same triangles (the shader tells them apart by gl_InstanceID).
void drawTrianglesInstanced(const VertexArray& vao, int indexCount, size_t firstIndex, int instances);
// `count` points without vertex attributes (the shader reads its data by gl_VertexID), `sizePixels` wide.
void drawPoints(int count, float sizePixels);
// Colour writes on/off (all attachments), and additive blending (src + dst) for accumulating splats.
void setColorWrite(bool on);
void setAdditiveBlend(bool on);
// Enables gl_ClipDistance[0..count-1] (0 disables them all; resetState() does too).
void setClipDistances(int count);
// GL_MAX_TEXTURE_SIZE of the current context (texels).
int maxTextureSize();
// A single triangle covering the viewport (the vertex shader builds it from gl_VertexID).
void drawFullscreenTriangle();
void dispatchCompute(int x, int y, int z = 1);
// Makes image/SSBO writes visible to later texture fetches, image loads and buffer reads.
void memoryBarrierAll();
void finish();
// Copies a texture to the bound default framebuffer (viewer presentation), scaled to the viewport.
void blitToDefaultFramebuffer(const Framebuffer& source, int srcWidth, int srcHeight, int dstWidth,
                              int dstHeight);

}  // namespace ml::gl
