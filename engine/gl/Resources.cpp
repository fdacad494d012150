#include "gl/Resources.h"

#include <algorithm>
#include <atomic>
#include <utility>

#include "core/Error.h"
#include "gl/Gl.h"
#include "gl/Memory.h"
#include "gl/State.h"

namespace ml::gl {

namespace {
void label(GLenum kind, GLuint id, const std::string& text) {
  if (glObjectLabel && !text.empty()) glObjectLabel(kind, id, GLsizei(text.size()), text.c_str());
}

struct FormatInfo {
  GLenum internal, format, type;
  int channels;
  bool isFloat;
};
FormatInfo info(Format f) {
  switch (f) {
    case Format::R32F: return {GL_R32F, GL_RED, GL_FLOAT, 1, true};
    case Format::R16F: return {GL_R16F, GL_RED, GL_FLOAT, 1, true};
    case Format::RG32F: return {GL_RG32F, GL_RG, GL_FLOAT, 2, true};
    case Format::RGB32F: return {GL_RGB32F, GL_RGB, GL_FLOAT, 3, true};
    case Format::RGBA16F: return {GL_RGBA16F, GL_RGBA, GL_FLOAT, 4, true};
    case Format::RGBA32F: return {GL_RGBA32F, GL_RGBA, GL_FLOAT, 4, true};
    case Format::RGBA8: return {GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, 4, false};
    case Format::SRGB8_A8: return {GL_SRGB8_ALPHA8, GL_RGBA, GL_UNSIGNED_BYTE, 4, false};
    case Format::Depth32F: return {GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, 1, true};
  }
  return {GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, 4, false};
}
}  // namespace

int channelCount(Format f) { return info(f).channels; }

namespace {
int bytesPerTexel(Format f) {
  switch (f) {
    case Format::R16F: return 2;
    case Format::RGBA16F: return 8;
    case Format::RG32F: return 8;
    case Format::RGB32F: return 12;
    case Format::RGBA32F: return 16;
    default: return 4;
  }
}
// Bytes of a texture with a mip chain of `levels` (each level max(1, size >> l) on every axis).
uint64_t textureBytes(Format f, int w, int h, int layersOrDepth, bool is3D, int levels) {
  uint64_t total = 0;
  for (int l = 0; l < std::max(levels, 1); ++l) {
    const uint64_t lw = uint64_t(std::max(1, w >> l)), lh = uint64_t(std::max(1, h >> l));
    const uint64_t ld = is3D ? uint64_t(std::max(1, layersOrDepth >> l)) : uint64_t(std::max(1, layersOrDepth));
    total += lw * lh * ld * uint64_t(bytesPerTexel(f));
  }
  return total;
}
std::string textureWhat(Format f, int w, int h, int d) {
  std::string s = std::to_string(w) + "x" + std::to_string(h);
  if (d > 1) s += "x" + std::to_string(d);
  return s + " " + formatName(f);
}
}  // namespace

const char* formatName(Format f) {
  switch (f) {
    case Format::R32F: return "r32f";
    case Format::R16F: return "r16f";
    case Format::RG32F: return "rg32f";
    case Format::RGB32F: return "rgb32f";
    case Format::RGBA16F: return "rgba16f";
    case Format::RGBA32F: return "rgba32f";
    case Format::RGBA8: return "rgba8";
    case Format::SRGB8_A8: return "srgb8_a8";
    case Format::Depth32F: return "depth32f";
  }
  return "?";
}

namespace {
uint64_t nextTextureSerial() {
  static std::atomic<uint64_t> serial{0};
  return ++serial;
}
}  // namespace

// ---- Buffer ----
Buffer::Buffer(size_t bytes, const void* data, const std::string& text) : mSize(bytes) {
  const std::string what = "buffer of " + std::to_string(bytes) + " bytes";
  reserveMemory(bytes, text, what);
  glCreateBuffers(1, &mId);
  glNamedBufferStorage(mId, GLsizeiptr(bytes ? bytes : 4), data, GL_DYNAMIC_STORAGE_BIT | GL_MAP_READ_BIT);
  label(GL_BUFFER, mId, text);
  try {
    checkAllocation(bytes, text, what);
  } catch (...) {
    glDeleteBuffers(1, &mId);
    throw;
  }
}
Buffer::~Buffer() {
  if (mId) {
    glDeleteBuffers(1, &mId);
    releaseMemory(mSize);
  }
}
Buffer::Buffer(Buffer&& o) noexcept : mId(std::exchange(o.mId, 0)), mSize(std::exchange(o.mSize, 0)) {}
Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    if (mId) {
      glDeleteBuffers(1, &mId);
      releaseMemory(mSize);
    }
    mId = std::exchange(o.mId, 0);
    mSize = std::exchange(o.mSize, 0);
  }
  return *this;
}
void Buffer::update(size_t offset, size_t bytes, const void* data) {
  if (offset + bytes > mSize) throw RuntimeError("buffer update out of range");
  glNamedBufferSubData(mId, GLintptr(offset), GLsizeiptr(bytes), data);
}
void Buffer::clearToZero() {
  if (mId == 0) return;
  const GLuint zero = 0;
  glClearNamedBufferData(mId, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
}
void Buffer::read(size_t offset, size_t bytes, void* out) const {
  glGetNamedBufferSubData(mId, GLintptr(offset), GLsizeiptr(bytes), out);
}
void Buffer::copyFrom(const Buffer& source, size_t sourceOffset, size_t offset, size_t bytes) {
  if (bytes == 0) return;
  if (offset + bytes > mSize || sourceOffset + bytes > source.mSize) throw RuntimeError("buffer copy out of range");
  glCopyNamedBufferSubData(source.mId, mId, GLintptr(sourceOffset), GLintptr(offset), GLsizeiptr(bytes));
}
void Buffer::bindUniform(unsigned binding) const {
  glBindBufferBase(GL_UNIFORM_BUFFER, binding, mId);
  noteBinding(BindingKind::UniformBuffer, binding);
}
void Buffer::bindStorage(unsigned binding) const {
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, mId);
  noteBinding(BindingKind::StorageBuffer, binding);
}

// ---- Texture ----
Texture::Texture(Format format, int width, int height, int layers, Filter filter, const std::string& text)
    : mFormat(format), mWidth(width), mHeight(height), mLayers(layers) {
  if (width <= 0 || height <= 0) throw RuntimeError("texture " + text + " with empty size");
  mTarget = layers > 0 ? GL_TEXTURE_2D_ARRAY : GL_TEXTURE_2D;
  glCreateTextures(mTarget, 1, &mId);
  mSerial = nextTextureSerial();
  const FormatInfo fi = info(format);
  allocate(textureBytes(format, width, height, layers, false, 1), text, textureWhat(format, width, height, layers),
           [&] {
             if (layers > 0) glTextureStorage3D(mId, 1, fi.internal, width, height, layers);
             else glTextureStorage2D(mId, 1, fi.internal, width, height);
           });
  const GLint f = filter == Filter::Linear ? GL_LINEAR : GL_NEAREST;
  glTextureParameteri(mId, GL_TEXTURE_MIN_FILTER, f);
  glTextureParameteri(mId, GL_TEXTURE_MAG_FILTER, f);
  glTextureParameteri(mId, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(mId, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  label(GL_TEXTURE, mId, text);
}

Texture Texture::createMipmapped2D(Format format, int width, int height, int levels, const std::string& text) {
  if (width <= 0 || height <= 0 || levels <= 0) throw RuntimeError("texture " + text + " with empty size");
  Texture t;
  t.mFormat = format;
  t.mWidth = width;
  t.mHeight = height;
  t.mTarget = GL_TEXTURE_2D;
  glCreateTextures(GL_TEXTURE_2D, 1, &t.mId);
  t.mSerial = nextTextureSerial();
  t.allocate(textureBytes(format, width, height, 1, false, levels), text, textureWhat(format, width, height, 1),
             [&] { glTextureStorage2D(t.mId, levels, info(format).internal, width, height); });
  glTextureParameteri(t.mId, GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
  glTextureParameteri(t.mId, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTextureParameteri(t.mId, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.mId, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  label(GL_TEXTURE, t.mId, text);
  return t;
}

Texture Texture::create1D(Format format, int width, Filter filter, const std::string& text) {
  Texture t;
  t.mFormat = format;
  t.mWidth = width;
  t.mHeight = 1;
  t.mTarget = GL_TEXTURE_1D;
  glCreateTextures(GL_TEXTURE_1D, 1, &t.mId);
  t.mSerial = nextTextureSerial();
  t.allocate(textureBytes(format, width, 1, 1, false, 1), text, textureWhat(format, width, 1, 1),
             [&] { glTextureStorage1D(t.mId, 1, info(format).internal, width); });
  const GLint f = filter == Filter::Linear ? GL_LINEAR : GL_NEAREST;
  glTextureParameteri(t.mId, GL_TEXTURE_MIN_FILTER, f);
  glTextureParameteri(t.mId, GL_TEXTURE_MAG_FILTER, f);
  glTextureParameteri(t.mId, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  label(GL_TEXTURE, t.mId, text);
  return t;
}

Texture Texture::create3D(Format format, int width, int height, int depth, Filter filter, const std::string& text,
                          int levels) {
  Texture t;
  t.mFormat = format;
  t.mWidth = width;
  t.mHeight = height;
  t.mDepth = depth;
  t.mTarget = GL_TEXTURE_3D;
  glCreateTextures(GL_TEXTURE_3D, 1, &t.mId);
  t.mSerial = nextTextureSerial();
  t.allocate(textureBytes(format, width, height, depth, true, levels), text, textureWhat(format, width, height, depth),
             [&] { glTextureStorage3D(t.mId, std::max(levels, 1), info(format).internal, width, height, depth); });
  const GLint f = filter == Filter::Linear ? GL_LINEAR : GL_NEAREST;
  const GLint minFilter = levels > 1 ? (filter == Filter::Linear ? GL_LINEAR_MIPMAP_LINEAR : GL_NEAREST_MIPMAP_NEAREST) : f;
  glTextureParameteri(t.mId, GL_TEXTURE_MIN_FILTER, minFilter);
  glTextureParameteri(t.mId, GL_TEXTURE_MAG_FILTER, f);
  glTextureParameteri(t.mId, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.mId, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.mId, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
  label(GL_TEXTURE, t.mId, text);
  return t;
}

void Texture::allocate(uint64_t bytes, const std::string& text, const std::string& what,
                       const std::function<void()>& storage) {
  try {
    reserveMemory(bytes, text, what);
  } catch (...) {
    glDeleteTextures(1, &mId);
    mId = 0;
    throw;
  }
  mBytes = bytes;
  storage();
  try {
    checkAllocation(bytes, text, what);
  } catch (...) {
    glDeleteTextures(1, &mId);
    mId = 0;
    mBytes = 0;
    throw;
  }
}

Texture::~Texture() {
  if (mId) {
    glDeleteTextures(1, &mId);
    releaseMemory(mBytes);
  }
}
Texture::Texture(Texture&& o) noexcept
    : mId(std::exchange(o.mId, 0)),
      mTarget(o.mTarget),
      mFormat(o.mFormat),
      mWidth(o.mWidth),
      mHeight(o.mHeight),
      mLayers(o.mLayers),
      mDepth(o.mDepth),
      mSerial(std::exchange(o.mSerial, 0)),
      mBytes(std::exchange(o.mBytes, 0)) {}
Texture& Texture::operator=(Texture&& o) noexcept {
  if (this != &o) {
    if (mId) {
      glDeleteTextures(1, &mId);
      releaseMemory(mBytes);
    }
    mId = std::exchange(o.mId, 0);
    mBytes = std::exchange(o.mBytes, 0);
    mTarget = o.mTarget;
    mFormat = o.mFormat;
    mWidth = o.mWidth;
    mHeight = o.mHeight;
    mLayers = o.mLayers;
    mDepth = o.mDepth;
    mSerial = std::exchange(o.mSerial, 0);
  }
  return *this;
}

void Texture::uploadFloats(const float* data, int layer) {
  const FormatInfo fi = info(mFormat);
  if (!fi.isFloat) throw RuntimeError("uploadFloats on an 8-bit texture");
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  if (mTarget == GL_TEXTURE_2D) glTextureSubImage2D(mId, 0, 0, 0, mWidth, mHeight, fi.format, GL_FLOAT, data);
  else if (mTarget == GL_TEXTURE_1D) glTextureSubImage1D(mId, 0, 0, mWidth, fi.format, GL_FLOAT, data);
  else if (mTarget == GL_TEXTURE_3D)
    glTextureSubImage3D(mId, 0, 0, 0, 0, mWidth, mHeight, mDepth, fi.format, GL_FLOAT, data);
  else glTextureSubImage3D(mId, 0, 0, 0, layer, mWidth, mHeight, 1, fi.format, GL_FLOAT, data);
}

void Texture::uploadBytes(const uint8_t* data, int layer) {
  const FormatInfo fi = info(mFormat);
  if (fi.isFloat) throw RuntimeError("uploadBytes on a float texture");
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  if (mTarget == GL_TEXTURE_2D)
    glTextureSubImage2D(mId, 0, 0, 0, mWidth, mHeight, fi.format, GL_UNSIGNED_BYTE, data);
  else glTextureSubImage3D(mId, 0, 0, 0, layer, mWidth, mHeight, 1, fi.format, GL_UNSIGNED_BYTE, data);
}

void Texture::generateMipmaps() { glGenerateTextureMipmap(mId); }

void Texture::setLevelRange(int base, int max) {
  glTextureParameteri(mId, GL_TEXTURE_BASE_LEVEL, base);
  glTextureParameteri(mId, GL_TEXTURE_MAX_LEVEL, max);
}

std::vector<float> Texture::readFloats(int layer) const {
  const FormatInfo fi = info(mFormat);
  std::vector<float> out(size_t(mWidth) * mHeight * fi.channels);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  const GLenum format = fi.format;
  const GLsizei bytes = GLsizei(out.size() * sizeof(float));
  if (mTarget == GL_TEXTURE_2D || mTarget == GL_TEXTURE_1D || mTarget == GL_TEXTURE_3D) {
    if (mTarget == GL_TEXTURE_3D) out.resize(out.size() * size_t(mDepth));
    glGetTextureImage(mId, 0, format, GL_FLOAT, GLsizei(out.size() * sizeof(float)), out.data());
  } else {
    glGetTextureSubImage(mId, 0, 0, 0, layer, mWidth, mHeight, 1, format, GL_FLOAT, bytes, out.data());
  }
  return out;
}

void Texture::clear(float r, float g, float b, float a) {
  const float v[4] = {r, g, b, a};
  const FormatInfo fi = info(mFormat);
  glClearTexImage(mId, 0, fi.format, GL_FLOAT, v);
}

void Texture::bind(unsigned unit) const {
  glBindTextureUnit(unit, mId);
  noteBinding(BindingKind::TextureUnit, unit);
}

void Texture::bindImage(unsigned unit, bool write, int layer) const {
  glBindImageTexture(unit, mId, 0, layer < 0 && mTarget != GL_TEXTURE_2D ? GL_TRUE : GL_FALSE,
                     layer < 0 ? 0 : layer, write ? GL_READ_WRITE : GL_READ_ONLY, info(mFormat).internal);
  noteBinding(BindingKind::ImageUnit, unit);
}

// ---- Framebuffer ----
Framebuffer::Framebuffer(const std::string& text) {
  glCreateFramebuffers(1, &mId);
  label(GL_FRAMEBUFFER, mId, text);
}
Framebuffer::~Framebuffer() {
  if (mId) glDeleteFramebuffers(1, &mId);
}
Framebuffer::Framebuffer(Framebuffer&& o) noexcept : mId(std::exchange(o.mId, 0)) {}
Framebuffer& Framebuffer::operator=(Framebuffer&& o) noexcept {
  if (this != &o) {
    if (mId) glDeleteFramebuffers(1, &mId);
    mId = std::exchange(o.mId, 0);
  }
  return *this;
}
void Framebuffer::attach(const Texture& texture, int index, int layer) {
  const GLenum point = GL_COLOR_ATTACHMENT0 + GLenum(index);
  if (layer >= 0) glNamedFramebufferTextureLayer(mId, point, texture.id(), 0, layer);
  else glNamedFramebufferTexture(mId, point, texture.id(), 0);
}
void Framebuffer::attachLevel(const Texture& texture, int index, int level) {
  glNamedFramebufferTexture(mId, GL_COLOR_ATTACHMENT0 + GLenum(index), texture.id(), level);
}
void Framebuffer::attachDepth(const Texture& texture, int layer) {
  if (layer >= 0) glNamedFramebufferTextureLayer(mId, GL_DEPTH_ATTACHMENT, texture.id(), 0, layer);
  else glNamedFramebufferTexture(mId, GL_DEPTH_ATTACHMENT, texture.id(), 0);
}
void Framebuffer::finish(int colourCount, const std::string& where) {
  std::vector<GLenum> buffers;
  for (int i = 0; i < colourCount; ++i) buffers.push_back(GL_COLOR_ATTACHMENT0 + GLenum(i));
  if (colourCount == 0) glNamedFramebufferDrawBuffer(mId, GL_NONE);
  else glNamedFramebufferDrawBuffers(mId, GLsizei(buffers.size()), buffers.data());
  const GLenum status = glCheckNamedFramebufferStatus(mId, GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw RuntimeError("framebuffer incomplete (" + std::to_string(status) + ") in " + where);
}
void Framebuffer::bind() const { glBindFramebuffer(GL_FRAMEBUFFER, mId); }

// ---- VertexArray ----
VertexArray::VertexArray(const std::string& text) {
  glCreateVertexArrays(1, &mId);
  label(GL_VERTEX_ARRAY, mId, text);
}
VertexArray::~VertexArray() {
  if (mId) glDeleteVertexArrays(1, &mId);
}
VertexArray::VertexArray(VertexArray&& o) noexcept
    : mId(std::exchange(o.mId, 0)), mNextBinding(o.mNextBinding) {}
VertexArray& VertexArray::operator=(VertexArray&& o) noexcept {
  if (this != &o) {
    if (mId) glDeleteVertexArrays(1, &mId);
    mId = std::exchange(o.mId, 0);
    mNextBinding = o.mNextBinding;
  }
  return *this;
}
void VertexArray::attribute(unsigned location, const Buffer& buffer, int components, size_t stride,
                            size_t offset) {
  const GLuint binding = mNextBinding++;
  glVertexArrayVertexBuffer(mId, binding, buffer.id(), GLintptr(offset), GLsizei(stride));
  glEnableVertexArrayAttrib(mId, location);
  glVertexArrayAttribFormat(mId, location, components, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(mId, location, binding);
}
void VertexArray::attributeUint(unsigned location, const Buffer& buffer, size_t stride, size_t offset) {
  const GLuint binding = mNextBinding++;
  glVertexArrayVertexBuffer(mId, binding, buffer.id(), GLintptr(offset), GLsizei(stride));
  glEnableVertexArrayAttrib(mId, location);
  glVertexArrayAttribIFormat(mId, location, 1, GL_UNSIGNED_INT, 0);
  glVertexArrayAttribBinding(mId, location, binding);
}
void VertexArray::indices(const Buffer& buffer) { glVertexArrayElementBuffer(mId, buffer.id()); }
void VertexArray::bind() const { glBindVertexArray(mId); }

}  // namespace ml::gl
