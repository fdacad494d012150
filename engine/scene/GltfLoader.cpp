#include "scene/GltfLoader.h"

#include <tiny_gltf.h>  // Debian's libtinygltf is a shared library: no TINYGLTF_IMPLEMENTATION here.

#include <algorithm>
#include <cctype>
#include <cstring>
#include <exception>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "core/Error.h"
#include "core/Log.h"
#include "scene/Shapes.h"

namespace ml {

namespace {

// glTF's default material is white (albedo 1); we use Scene's Material default of 0.8 so that a closed scene
// of unassigned geometry does not keep all of its energy bounce after bounce.
constexpr float kDefaultAlbedo = 0.8f;
// Node hierarchies deeper than this are treated as malformed (cycles are caught separately).
constexpr int kMaxNodeDepth = 256;
// An accessor without a buffer view is all zeros (then sparse-patched); cap what such a claim may allocate.
constexpr size_t kMaxElementsWithoutData = size_t(1) << 26;

class GltfReader {
 public:
  GltfReader(const std::filesystem::path& file, const tinygltf::Model& model, const GltfLoadOptions& options,
             Scene& scene)
      : mFile(file.string()),
        mModel(model),
        mOptions(options),
        mScene(scene),
        mMaterialMap(model.materials.size(), -1),
        mImageMap(model.images.size(), -2),
        mOnPath(model.nodes.size(), false) {}

  void run() {
    std::vector<int> roots;
    int sceneIndex = mModel.defaultScene;
    if (sceneIndex >= int(mModel.scenes.size()))
      fail("default scene " + std::to_string(sceneIndex) + " out of range");
    if (sceneIndex < 0 && !mModel.scenes.empty()) sceneIndex = 0;
    if (sceneIndex >= 0) {
      roots = mModel.scenes[size_t(sceneIndex)].nodes;
    } else {
      std::vector<bool> isChild(mModel.nodes.size(), false);
      for (const auto& n : mModel.nodes)
        for (int c : n.children)
          if (c >= 0 && size_t(c) < isChild.size()) isChild[size_t(c)] = true;
      for (size_t i = 0; i < isChild.size(); ++i)
        if (!isChild[i]) roots.push_back(int(i));
    }
    for (int r : roots) visit(r, mOptions.transform, 0);
    if (mTriangles == 0) logWarning(mFile, ": no triangles loaded");
  }

 private:
  [[noreturn]] void fail(const std::string& message) const { throw InputError(mFile, "", message); }

  void visit(int nodeIndex, const glm::mat4& parent, int depth) {
    if (nodeIndex < 0 || size_t(nodeIndex) >= mModel.nodes.size())
      fail("node " + std::to_string(nodeIndex) + " out of range");
    if (mOnPath[size_t(nodeIndex)] || depth > kMaxNodeDepth)
      fail("node hierarchy has a cycle at node " + std::to_string(nodeIndex));
    mOnPath[size_t(nodeIndex)] = true;
    const tinygltf::Node& node = mModel.nodes[size_t(nodeIndex)];
    const glm::mat4 world = parent * localMatrix(node, nodeIndex);
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= mModel.meshes.size())
        fail("mesh " + std::to_string(node.mesh) + " out of range");
      const tinygltf::Mesh& mesh = mModel.meshes[size_t(node.mesh)];
      for (size_t p = 0; p < mesh.primitives.size(); ++p) addPrimitive(mesh, node.mesh, p, world);
    }
    for (int c : node.children) visit(c, world, depth + 1);
    mOnPath[size_t(nodeIndex)] = false;
  }

  glm::mat4 localMatrix(const tinygltf::Node& node, int nodeIndex) const {
    if (node.matrix.size() == 16) {
      glm::mat4 m;
      for (int i = 0; i < 16; ++i)
        glm::value_ptr(m)[i] = float(node.matrix[size_t(i)]);  // column-major, as glm
      return m;
    }
    if (!node.matrix.empty()) fail("node " + std::to_string(nodeIndex) + ": matrix must have 16 numbers");
    glm::mat4 m(1.0f);
    if (node.translation.size() == 3)
      m = glm::translate(m, glm::vec3(node.translation[0], node.translation[1], node.translation[2]));
    if (node.rotation.size() == 4) {
      // glTF stores (x, y, z, w); glm::quat's constructor takes (w, x, y, z).
      glm::quat q(float(node.rotation[3]), float(node.rotation[0]), float(node.rotation[1]),
                  float(node.rotation[2]));
      const float len = glm::length(q);
      if (len > 0.0f) m = m * glm::mat4_cast(q / len);
    }
    if (node.scale.size() == 3) m = glm::scale(m, glm::vec3(node.scale[0], node.scale[1], node.scale[2]));
    return m;
  }

  // Reads accessor `index` as `components` floats per element (normalised integers are mapped to
  // [0,1]/[-1,1]).
  std::vector<float> readFloats(int index, int components, const std::string& what) const {
    const tinygltf::Accessor& acc = accessor(index, what);
    if (tinygltf::GetNumComponentsInType(uint32_t(acc.type)) != components)
      fail(what + ": expected " + std::to_string(components) + " components per element");
    // Check the data lies inside its buffer before allocating for `count` elements (a broken file can claim
    // any).
    std::pair<const uint8_t*, size_t> dense{nullptr, 0};
    if (acc.bufferView >= 0)
      dense = view(acc.bufferView, acc.byteOffset, acc.count, acc.componentType, acc.type, what);
    else if (acc.count > kMaxElementsWithoutData)
      fail(what + ": too many elements without a buffer view");
    std::vector<float> out(acc.count * size_t(components), 0.0f);
    auto store = [&](size_t element, const uint8_t* src, int componentType, bool normalized) {
      for (int c = 0; c < components; ++c)
        out[element * size_t(components) + size_t(c)] =
            float(readComponent(src, c, componentType, normalized));
    };
    if (dense.first) {
      for (size_t i = 0; i < acc.count; ++i)
        store(i, dense.first + i * dense.second, acc.componentType, acc.normalized);
    }
    if (acc.sparse.isSparse) {
      const size_t n = size_t(std::max(acc.sparse.count, 0));
      const std::vector<uint32_t> idx =
          readIndexData(acc.sparse.indices.bufferView, size_t(std::max(acc.sparse.indices.byteOffset, 0)), n,
                        acc.sparse.indices.componentType, what + " (sparse indices)");
      const auto [data, stride] =
          view(acc.sparse.values.bufferView, size_t(std::max(acc.sparse.values.byteOffset, 0)), n,
               acc.componentType, acc.type, what + " (sparse values)");
      for (size_t i = 0; i < n; ++i) {
        if (idx[i] >= acc.count) fail(what + ": sparse index out of range");
        store(idx[i], data + i * stride, acc.componentType, acc.normalized);
      }
    }
    for (float v : out)
      if (!std::isfinite(v)) fail(what + ": contains NaN or infinity");
    return out;
  }

  std::vector<uint32_t> readIndices(int index, const std::string& what) const {
    const tinygltf::Accessor& acc = accessor(index, what);
    if (acc.type != TINYGLTF_TYPE_SCALAR) fail(what + ": indices must be scalars");
    if (acc.sparse.isSparse) {
      // Rare for indices; read through the float path, exact for values below 2^24.
      std::vector<float> f = readFloats(index, 1, what);
      std::vector<uint32_t> out(f.size());
      for (size_t i = 0; i < f.size(); ++i) out[i] = uint32_t(std::max(f[i], 0.0f));
      return out;
    }
    if (acc.bufferView < 0) {
      if (acc.count > kMaxElementsWithoutData) fail(what + ": too many elements without a buffer view");
      return std::vector<uint32_t>(acc.count, 0);
    }
    return readIndexData(acc.bufferView, acc.byteOffset, acc.count, acc.componentType, what);
  }

  std::vector<uint32_t> readIndexData(int bufferView, size_t byteOffset, size_t count, int componentType,
                                      const std::string& what) const {
    if (componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(what + ": indices must be unsigned integers");
    const auto [data, stride] =
        view(bufferView, byteOffset, count, componentType, TINYGLTF_TYPE_SCALAR, what);
    std::vector<uint32_t> out(count);
    for (size_t i = 0; i < count; ++i)
      out[i] = uint32_t(readComponent(data + i * stride, 0, componentType, false));
    return out;
  }

  const tinygltf::Accessor& accessor(int index, const std::string& what) const {
    if (index < 0 || size_t(index) >= mModel.accessors.size())
      fail(what + ": accessor " + std::to_string(index) + " out of range");
    return mModel.accessors[size_t(index)];
  }

  // The first byte and the stride of `count` elements in a buffer view, after checking that they lie inside
  // it.
  std::pair<const uint8_t*, size_t> view(int bufferViewIndex, size_t byteOffset, size_t count,
                                         int componentType, int type, const std::string& what) const {
    const int componentSize = tinygltf::GetComponentSizeInBytes(uint32_t(componentType));
    const int components = tinygltf::GetNumComponentsInType(uint32_t(type));
    if (componentSize <= 0 || components <= 0) fail(what + ": bad component type or element type");
    if (bufferViewIndex < 0 || size_t(bufferViewIndex) >= mModel.bufferViews.size())
      fail(what + ": buffer view " + std::to_string(bufferViewIndex) + " out of range");
    const tinygltf::BufferView& bv = mModel.bufferViews[size_t(bufferViewIndex)];
    if (bv.buffer < 0 || size_t(bv.buffer) >= mModel.buffers.size())
      fail(what + ": buffer " + std::to_string(bv.buffer) + " out of range");
    const tinygltf::Buffer& buffer = mModel.buffers[size_t(bv.buffer)];
    const size_t elementSize = size_t(componentSize) * size_t(components);
    const size_t stride = bv.byteStride ? bv.byteStride : elementSize;
    // Written to avoid overflow: a broken file may claim any offset, length or count.
    const bool viewInBuffer =
        bv.byteOffset <= buffer.data.size() && bv.byteLength <= buffer.data.size() - bv.byteOffset;
    const bool dataInView =
        count == 0 || (byteOffset <= bv.byteLength && elementSize <= bv.byteLength - byteOffset &&
                       (count - 1) <= (bv.byteLength - byteOffset - elementSize) / stride);
    if (!viewInBuffer || !dataInView) fail(what + ": data lies outside its buffer");
    return {buffer.data.data() + bv.byteOffset + byteOffset, stride};
  }

  static double readComponent(const uint8_t* element, int c, int componentType, bool normalized) {
    auto load = [&](auto zero) {
      decltype(zero) v;
      std::memcpy(&v, element + size_t(c) * sizeof(v), sizeof(v));
      return v;
    };
    switch (componentType) {
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const double v = load(int8_t{});
        return normalized ? std::max(v / 127.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        const double v = load(uint8_t{});
        return normalized ? v / 255.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        const double v = load(int16_t{});
        return normalized ? std::max(v / 32767.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        const double v = load(uint16_t{});
        return normalized ? v / 65535.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_INT:
        return load(int32_t{});
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        return load(uint32_t{});
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return load(float{});
      case TINYGLTF_COMPONENT_TYPE_DOUBLE:
        return load(double{});
      default:
        return 0.0;
    }
  }

  void addPrimitive(const tinygltf::Mesh& gmesh, int meshIndex, size_t primIndex, const glm::mat4& world) {
    const tinygltf::Primitive& prim = gmesh.primitives[primIndex];
    const std::string meshName = gmesh.name.empty() ? "mesh" + std::to_string(meshIndex) : gmesh.name;
    const std::string name = mOptions.namePrefix + "/gltf/" + meshName + "/" + std::to_string(primIndex);
    if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES) {
      logWarning(mFile, ": ", name, ": skipping a primitive of mode ", prim.mode,
                 " (only triangles are supported)");
      return;
    }
    auto attribute = [&](const char* key) {
      auto it = prim.attributes.find(key);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    const int positionAccessor = attribute("POSITION");
    if (positionAccessor < 0) fail(name + ": primitive has no POSITION attribute");
    const std::vector<float> pos = readFloats(positionAccessor, 3, name + ": POSITION");
    const size_t vertexCount = pos.size() / 3;

    std::vector<uint32_t> indices;
    if (prim.indices >= 0) {
      indices = readIndices(prim.indices, name + ": indices");
    } else {
      indices.resize(vertexCount);
      for (size_t i = 0; i < vertexCount; ++i) indices[i] = uint32_t(i);
    }
    if (indices.size() % 3 != 0) {
      logWarning(mFile, ": ", name, ": index count ", indices.size(),
                 " is not a multiple of 3; ignoring the rest");
      indices.resize(indices.size() - indices.size() % 3);
    }
    for (uint32_t i : indices)
      if (i >= vertexCount) fail(name + ": index " + std::to_string(i) + " out of range");
    if (indices.empty()) return;

    std::vector<float> nrm, uv;
    if (const int a = attribute("NORMAL"); a >= 0) {
      nrm = readFloats(a, 3, name + ": NORMAL");
      if (nrm.size() != pos.size()) fail(name + ": NORMAL count differs from POSITION count");
    }
    if (const int a = attribute("TEXCOORD_0"); a >= 0) {
      uv = readFloats(a, 2, name + ": TEXCOORD_0");
      if (uv.size() / 2 != vertexCount) fail(name + ": TEXCOORD_0 count differs from POSITION count");
    }

    Mesh mesh;
    mesh.name = name;
    mesh.material = material(prim.material);
    auto P = [&](size_t v) { return glm::vec3(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]); };
    auto T = [&](size_t v) { return uv.empty() ? glm::vec2(0.0f) : glm::vec2(uv[2 * v], uv[2 * v + 1]); };
    if (!nrm.empty()) {
      mesh.positions.reserve(vertexCount);
      for (size_t v = 0; v < vertexCount; ++v) {
        mesh.positions.push_back(P(v));
        mesh.normals.emplace_back(nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]);
        mesh.uvs.push_back(T(v));
      }
      mesh.indices = std::move(indices);
    } else {
      // Flat normals (the glTF rule when NORMAL is absent): every triangle gets its own three vertices.
      for (size_t t = 0; t < indices.size(); t += 3) {
        const glm::vec3 a = P(indices[t]), b = P(indices[t + 1]), c = P(indices[t + 2]);
        const glm::vec3 n = faceNormal(a, b, c);
        for (int k = 0; k < 3; ++k) {
          mesh.positions.push_back(P(indices[t + size_t(k)]));
          mesh.normals.push_back(n);
          mesh.uvs.push_back(T(indices[t + size_t(k)]));
          mesh.indices.push_back(uint32_t(t) + uint32_t(k));
        }
      }
    }
    transformMesh(mesh, world);
    mTriangles += mesh.indices.size() / 3;
    mScene.meshes.push_back(std::move(mesh));
  }

  int material(int gltfMaterial) {
    if (mOptions.materialOverride >= 0) return mOptions.materialOverride;
    if (gltfMaterial < 0 || size_t(gltfMaterial) >= mModel.materials.size()) {
      if (gltfMaterial >= 0)
        logWarning(mFile, ": material ", gltfMaterial, " out of range; using the default");
      if (mDefaultMaterial < 0) {
        Material m;
        m.name = mOptions.namePrefix + "/gltf/default";
        m.albedo = glm::vec3(kDefaultAlbedo);
        mDefaultMaterial = int(mScene.materials.size());
        mScene.materials.push_back(m);
      }
      return mDefaultMaterial;
    }
    int& mapped = mMaterialMap[size_t(gltfMaterial)];
    if (mapped >= 0) return mapped;
    const tinygltf::Material& gm = mModel.materials[size_t(gltfMaterial)];
    Material m;
    m.name = mOptions.namePrefix + "/gltf/" +
             (gm.name.empty() ? "material" + std::to_string(gltfMaterial) : gm.name);
    const auto& f = gm.pbrMetallicRoughness.baseColorFactor;
    if (f.size() >= 3) m.albedo = glm::clamp(glm::vec3(f[0], f[1], f[2]), 0.0f, 1.0f);
    glm::dvec3 emission(0.0);
    if (gm.emissiveFactor.size() == 3)
      emission = glm::dvec3(gm.emissiveFactor[0], gm.emissiveFactor[1], gm.emissiveFactor[2]);
    if (auto it = gm.extensions.find("KHR_materials_emissive_strength"); it != gm.extensions.end()) {
      if (it->second.Has("emissiveStrength") && it->second.Get("emissiveStrength").IsNumber())
        emission *= it->second.Get("emissiveStrength").GetNumberAsDouble();
    }
    for (int k = 0; k < 3; ++k)
      if (!(emission[k] <= kMaxLightValue))
        throw InputError(mFile, "/materials/" + std::to_string(gltfMaterial),
                         "emissiveFactor x emissiveStrength must be at most 1e30 (the frame's 32-bit floats would "
                         "overflow), got " + std::to_string(emission[k]));
    m.emission = glm::max(glm::vec3(emission), glm::vec3(0.0f));
    const tinygltf::TextureInfo& base = gm.pbrMetallicRoughness.baseColorTexture;
    if (base.index >= 0) {
      if (base.texCoord != 0)
        logWarning(mFile, ": material \"", gm.name, "\" uses TEXCOORD_", base.texCoord,
                   " for its base colour; only TEXCOORD_0 is loaded");
      m.albedoTexture = texture(base.index);
    }
    mapped = int(mScene.materials.size());
    mScene.materials.push_back(m);
    return mapped;
  }

  // Scene::textures index of glTF texture `index`'s image, converted to RGBA8; -1 if it has no usable image.
  int texture(int index) {
    if (index < 0 || size_t(index) >= mModel.textures.size()) {
      logWarning(mFile, ": texture ", index, " out of range; ignoring it");
      return -1;
    }
    const int source = mModel.textures[size_t(index)].source;
    if (source < 0 || size_t(source) >= mModel.images.size()) {
      logWarning(mFile, ": texture ", index, " has no image; ignoring it");
      return -1;
    }
    int& mapped = mImageMap[size_t(source)];
    if (mapped != -2) return mapped;
    mapped = -1;
    const tinygltf::Image& img = mModel.images[size_t(source)];
    const std::string name =
        mFile + ": images/" + std::to_string(source) +
        (img.uri.empty() ? (img.name.empty() ? "" : " (" + img.name + ")") : " (" + img.uri + ")");
    const int comps = img.component;
    const size_t bytesPerChannel = img.bits == 16 ? 2 : img.bits == 8 ? 1 : 0;
    if (img.width <= 0 || img.height <= 0 || comps < 1 || comps > 4 || bytesPerChannel == 0 ||
        img.image.size() < size_t(img.width) * size_t(img.height) * size_t(comps) * bytesPerChannel) {
      logWarning(name, ": image not decoded (", img.width, "x", img.height, ", ", comps, " channels, ",
                 img.bits, " bits); ignoring it");
      return -1;
    }
    Texture tex;
    tex.name = name;
    tex.width = img.width;
    tex.height = img.height;
    tex.srgb = true;
    const size_t texels = size_t(img.width) * size_t(img.height);
    tex.rgba8.resize(texels * 4);
    auto channel = [&](size_t texel, int c) -> uint8_t {
      const size_t at = (texel * size_t(comps) + size_t(c)) * bytesPerChannel;
      if (bytesPerChannel == 1) return img.image[at];
      uint16_t v;
      std::memcpy(&v, &img.image[at], 2);
      return uint8_t((uint32_t(v) * 255u + 32767u) / 65535u);
    };
    for (size_t t = 0; t < texels; ++t) {
      uint8_t* out = &tex.rgba8[t * 4];
      if (comps >= 3) {
        for (int c = 0; c < 3; ++c) out[c] = channel(t, c);
        out[3] = comps == 4 ? channel(t, 3) : 255;
      } else {  // grey, grey + alpha
        out[0] = out[1] = out[2] = channel(t, 0);
        out[3] = comps == 2 ? channel(t, 1) : 255;
      }
    }
    mapped = int(mScene.textures.size());
    mScene.textures.push_back(std::move(tex));
    return mapped;
  }

  std::string mFile;
  const tinygltf::Model& mModel;
  const GltfLoadOptions& mOptions;
  Scene& mScene;
  std::vector<int> mMaterialMap;  // glTF material -> Scene::materials, -1 until used
  std::vector<int> mImageMap;     // glTF image -> Scene::textures, -1 unusable, -2 not yet loaded
  std::vector<bool> mOnPath;      // nodes on the current traversal path (cycle detection)
  int mDefaultMaterial = -1;
  size_t mTriangles = 0;
};

}  // namespace

void loadGltf(const std::filesystem::path& gltfFile, const GltfLoadOptions& options, Scene& scene) {
  std::string ext = gltfFile.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext != ".gltf" && ext != ".glb")
    throw InputError(gltfFile.string(), "", "expected a .gltf or .glb file");
  if (!std::filesystem::is_regular_file(gltfFile)) throw InputError(gltfFile.string(), "", "file not found");

  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    ok = ext == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, gltfFile.string())
                       : loader.LoadASCIIFromFile(&model, &err, &warn, gltfFile.string());
  } catch (const std::exception& e) {
    err = e.what();
  }
  auto trim = [](std::string s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    return s;
  };
  if (!warn.empty()) logWarning(gltfFile.string(), ": ", trim(warn));
  if (!ok)
    throw InputError(gltfFile.string(), "",
                     "cannot load glTF: " + (err.empty() ? "unknown error" : trim(err)));
  // Images are decoded during loading; a failed decode is reported through err even when loading succeeds.
  if (!err.empty()) logWarning(gltfFile.string(), ": ", trim(err));

  GltfReader(gltfFile, model, options, scene).run();
}

}  // namespace ml
