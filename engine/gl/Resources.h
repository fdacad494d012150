#pragma once
// RAII wrappers for GL objects (direct state access, GL 4.5). Move-only; destroyed with their owner. Textures and
// buffers are counted against the GPU memory budget (gl/Memory.h): creating one past it throws gl::OutOfMemory.
#include <cstddef>
#include <functional>
#include <cstdint>
#include <string>
#include <vector>

namespace ml::gl {

using Handle = unsigned int;

class Buffer {
 public:
  Buffer() = default;
  // Immutable-size storage, dynamic (updatable) contents. data may be null.
  Buffer(size_t bytes, const void* data, const std::string& label);
  ~Buffer();
  Buffer(Buffer&& o) noexcept;
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  void update(size_t offset, size_t bytes, const void* data);
  // Sets every byte to zero (on the GPU).
  void clearToZero();
  void read(size_t offset, size_t bytes, void* out) const;
  // GPU-side copy of `bytes` from `source` at `sourceOffset` to this buffer at `offset`.
  void copyFrom(const Buffer& source, size_t sourceOffset, size_t offset, size_t bytes);
  void bindUniform(unsigned binding) const;
  void bindStorage(unsigned binding) const;
  Handle id() const { return mId; }
  size_t size() const { return mSize; }

 private:
  Handle mId = 0;
  size_t mSize = 0;
};

enum class Format { R32F, RG32F, RGBA16F, RGBA32F, RGBA8, SRGB8_A8, RGB32F, Depth32F, R16F };
int channelCount(Format f);
// Lower-case name ("rgba32f"), as `manylights passes` prints it.
const char* formatName(Format f);

enum class Filter { Nearest, Linear };

class Texture {
 public:
  Texture() = default;
  // layers == 0: a GL_TEXTURE_2D; layers >= 1: a GL_TEXTURE_2D_ARRAY with that many layers.
  Texture(Format format, int width, int height, int layers, Filter filter, const std::string& label);
  static Texture create1D(Format format, int width, Filter filter, const std::string& label);
  // levels > 1: a mip chain (level l is max(1, size >> l)); Linear then filters trilinearly between levels.
  static Texture create3D(Format format, int width, int height, int depth, Filter filter, const std::string& label,
                          int levels = 1);
  // A 2D texture with `levels` mip levels (level l is max(1, size >> l)), for pyramids built by passes and read
  // with texelFetch(..., lod). Nearest filtering within and between levels.
  static Texture createMipmapped2D(Format format, int width, int height, int levels, const std::string& label);
  ~Texture();
  Texture(Texture&& o) noexcept;
  Texture& operator=(Texture&& o) noexcept;
  Texture(const Texture&) = delete;
  Texture& operator=(const Texture&) = delete;

  // Uploads tightly packed texels of the texture's own channel count (bytes for 8-bit formats, floats otherwise).
  void uploadFloats(const float* data, int layer = 0);
  void uploadBytes(const uint8_t* data, int layer = 0);
  void generateMipmaps();
  // Restricts sampling to mip levels [base, max] (GL_TEXTURE_BASE_LEVEL / MAX_LEVEL): a pass that renders into
  // one level while reading the level below keeps them apart, as GL's feedback-loop rules ask.
  void setLevelRange(int base, int max);
  // Reads back as floats (channelCount(format) per texel), GL row order (row 0 = bottom).
  std::vector<float> readFloats(int layer = 0) const;
  void clear(float r, float g = 0, float b = 0, float a = 0);

  void bind(unsigned unit) const;
  // Image load/store binding (compute shaders).
  void bindImage(unsigned unit, bool write, int layer = -1) const;
  Handle id() const { return mId; }
  // Unique for every allocation in this process (GL may reuse a deleted texture's name): a framebuffer built
  // around a texture compares serials to know when to rebuild.
  uint64_t serial() const { return mSerial; }
  Format format() const { return mFormat; }
  int width() const { return mWidth; }
  int height() const { return mHeight; }
  int layers() const { return mLayers; }
  bool isArray() const { return mLayers > 0; }

 private:
  Handle mId = 0;
  unsigned mTarget = 0;
  Format mFormat = Format::RGBA8;
  int mWidth = 0, mHeight = 0, mLayers = 0, mDepth = 0;
  uint64_t mSerial = 0;
  uint64_t mBytes = 0;  // counted by gl/Memory.h
  // Counts the bytes against the GPU memory budget, runs the glTextureStorage call, checks GL_OUT_OF_MEMORY.
  void allocate(uint64_t bytes, const std::string& label, const std::string& what,
                const std::function<void()>& storage);
};

class Framebuffer {
 public:
  Framebuffer() = default;
  explicit Framebuffer(const std::string& label);
  ~Framebuffer();
  Framebuffer(Framebuffer&& o) noexcept;
  Framebuffer& operator=(Framebuffer&& o) noexcept;
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;

  // Attaches colour attachment `index` (or the depth attachment for a depth format); layer >= 0 picks a layer of
  // an array texture.
  void attach(const Texture& texture, int index, int layer = -1);
  // Attaches mip level `level` of a 2D texture as colour attachment `index`.
  void attachLevel(const Texture& texture, int index, int level);
  void attachDepth(const Texture& texture, int layer = -1);
  // Sets the draw buffers to colour attachments 0..count-1 and checks completeness (RuntimeError if not).
  void finish(int colourCount, const std::string& where);
  void bind() const;
  Handle id() const { return mId; }

 private:
  Handle mId = 0;
};

class VertexArray {
 public:
  VertexArray() = default;
  explicit VertexArray(const std::string& label);
  ~VertexArray();
  VertexArray(VertexArray&& o) noexcept;
  VertexArray& operator=(VertexArray&& o) noexcept;
  VertexArray(const VertexArray&) = delete;
  VertexArray& operator=(const VertexArray&) = delete;

  // Float attribute `location` with `components` floats, read from `buffer` at `stride`/`offset` bytes.
  void attribute(unsigned location, const Buffer& buffer, int components, size_t stride, size_t offset);
  // Unsigned integer attribute `location` (one uint), read as an integer (not converted to float).
  void attributeUint(unsigned location, const Buffer& buffer, size_t stride, size_t offset);
  void indices(const Buffer& buffer);
  void bind() const;
  Handle id() const { return mId; }

 private:
  Handle mId = 0;
  unsigned mNextBinding = 0;
};

}  // namespace ml::gl
