#include "scene/SceneLoader.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/Error.h"
#include "core/JsonReader.h"
#include "core/Log.h"
#include "scene/GltfLoader.h"
#include "scene/Scatter.h"
#include "scene/ScenePose.h"
#include "scene/Shapes.h"
#include "scene/VdbLoader.h"

namespace ml {

namespace {

constexpr int kSceneFormatVersion = 1;
// Spot shadow maps are perspective projections: beyond ~85 degrees half-angle the frustum degenerates.
constexpr double kMaxCutoffDeg = 85.0;
constexpr int kMaxSphereSubdivisions = 7;  // 20 * 4^7 = 327,680 triangles
constexpr int kDefaultSphereSubdivisions = 4;
// Scatter objects: bounds that keep a scene loadable in seconds and its triangles within 32-bit index ranges.
constexpr int kMaxScatterCount = 1000000;
constexpr int kMaxScatterSubdivisions = 5;          // 20 * 4^5 = 20,480 triangles a copy
constexpr size_t kMaxScatterTriangles = 8000000;    // per scatter object
// Below this sine of the angle between up and the view direction, the camera basis is undefined.
constexpr float kMinUpSine = 1e-4f;
// Media the renderer composites (one grid texture, one AVSM per light); more is refused, naming /media.
constexpr size_t kMaxMedia = 1;

std::string formatNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

glm::vec3 positiveVec3(const JsonReader& r) {
  const glm::vec3 v = r.asVec3();
  for (size_t k = 0; k < 3; ++k) r.at(k).asPositive();
  return v;
}

// A transform object as a TransformValue (the rotation as a quaternion), for animation keys.
TransformValue parseTransformValue(const JsonReader& t) {
  t.allowOnlyKeys({"translate", "rotate_deg", "scale"});
  TransformValue v;
  v.translate = t.vec3("translate", glm::vec3(0.0f));
  if (auto r = t.find("rotate_deg")) {
    const glm::vec4 a = r->asVec4();
    const glm::vec3 axis(a);
    if (!(glm::length(axis) > 0.0f)) r->fail("rotation axis (the first 3 numbers) must not be zero");
    v.rotation = glm::angleAxis(glm::radians(a.w), glm::normalize(axis));
  }
  if (auto s = t.find("scale")) {
    if (s->isNumber())
      v.scale = glm::vec3(float(s->asPositive()));
    else if (s->isArray() && s->json().size() == 3)
      v.scale = positiveVec3(*s);
    else
      s->fail("expected a positive number or 3 positive numbers");
  }
  return v;
}

// One animated property: {"keys": [{"time": s, "value": V}, ...], "interpolation": "linear" | "step", "loop": b}.
template <class T, class ParseValue>
Track<T> parseTrack(const JsonReader& p, ParseValue parseValue) {
  p.allowOnlyKeys({"keys", "interpolation", "loop"});
  Track<T> track;
  const JsonReader keys = p.at("keys");
  keys.requireArray();
  if (keys.size() == 0) keys.fail("an animated property needs at least one key");
  for (size_t i = 0; i < keys.size(); ++i) {
    const JsonReader k = keys.at(i);
    k.allowOnlyKeys({"time", "value"});
    const JsonReader time = k.at("time");
    const double t = time.asNumber(-1e9, 1e9);
    if (!track.times.empty() && !(t > track.times.back()))
      time.fail("key times must increase strictly (previous key at " + formatNumber(track.times.back()) +
                " s, this one at " + formatNumber(t) + " s)");
    track.times.push_back(t);
    track.values.push_back(parseValue(k.at("value")));
  }
  if (auto i = p.find("interpolation"))
    track.interpolation = i->asEnum({"linear", "step"}) == "step" ? Interpolation::Step : Interpolation::Linear;
  if (auto l = p.find("loop")) track.loop = l->asBool();
  return track;
}

// An "animation" block: only the properties in `movable` may appear; each is handed to `parse`.
template <class Parse>
void parseAnimationBlock(const JsonReader& a, const std::vector<std::string>& movable, const char* what,
                         Parse parse) {
  a.requireObject();
  for (const std::string& key : a.keys()) {
    if (std::find(movable.begin(), movable.end(), key) == movable.end()) {
      std::string list;
      for (const auto& m : movable) list += (list.empty() ? "" : ", ") + m;
      a.at(key).fail(std::string("\"") + key + "\" of " + what + " cannot be animated (animatable: " + list + ")");
    }
    parse(key, a.at(key));
  }
}

glm::vec3 intensityValue(const JsonReader& v) {
  const glm::vec3 i = v.asVec3();
  for (size_t k = 0; k < 3; ++k) {
    if (i[int(k)] < 0.0f) v.at(k).fail("intensity must be >= 0");
    if (v.at(k).asNumber() > kMaxLightValue)
      v.at(k).fail("intensity must be at most 1e30 (the frame's 32-bit floats would overflow), got " +
                   formatNumber(v.at(k).asNumber()));
  }
  return i;
}

float fovValue(const JsonReader& fov) {
  const double f = fov.asNumber();
  if (!(f > 0.0 && f < 180.0)) fov.fail("field of view must be in (0, 180) degrees, got " + formatNumber(f));
  return float(f);
}

// The "animation" of an object or a medium (its transform only); an animated transform excludes a static one.
std::optional<TransformTrack> parseTransformAnimation(const JsonReader& element, const std::string& what) {
  std::optional<TransformTrack> track;
  if (auto a = element.find("animation")) {
    parseAnimationBlock(*a, {"transform"}, what.c_str(), [&](const std::string&, const JsonReader& p) {
      track = parseTrack<TransformValue>(p, parseTransformValue);
    });
    if (track && element.has("transform"))
      element.at("transform").fail(what + " with an animated transform takes it from its keys: give \"transform\" "
                                   "or animation/transform, not both");
  }
  return track;
}

glm::mat4 parseTransform(const JsonReader& t) {
  t.allowOnlyKeys({"translate", "rotate_deg", "scale"});
  const glm::vec3 translate = t.vec3("translate", glm::vec3(0.0f));
  glm::vec3 axis(0.0f, 1.0f, 0.0f);
  float angle = 0.0f;
  if (auto r = t.find("rotate_deg")) {
    const glm::vec4 v = r->asVec4();
    axis = glm::vec3(v);
    angle = v.w;
    if (!(glm::length(axis) > 0.0f)) r->fail("rotation axis (the first 3 numbers) must not be zero");
  }
  glm::vec3 scale(1.0f);
  if (auto s = t.find("scale")) {
    if (s->isNumber())
      scale = glm::vec3(float(s->asPositive()));
    else if (s->isArray() && s->json().size() == 3)
      scale = positiveVec3(*s);
    else
      s->fail("expected a positive number or 3 positive numbers");
  }
  return composeTransform(translate, axis, angle, scale);
}

class SceneParser {
 public:
  SceneParser(const std::filesystem::path& file, Scene& scene)
      : mFile(file), mFileName(file.string()), mScene(scene) {}

  void parse(const Json& json) {
    const JsonReader root(json, mFileName);
    root.allowOnlyKeys({"version", "camera", "materials", "objects", "lights", "media", "render", "duration"});
    if (auto v = root.find("version")) {
      const int version = v->asInt(-1000000, 1000000);
      if (version != kSceneFormatVersion)
        v->fail("unsupported scene format version " + std::to_string(version) +
                " (this program reads version " + std::to_string(kSceneFormatVersion) + ")");
    }
    parseCamera(root.at("camera"));
    if (auto m = root.find("materials")) parseMaterials(*m);
    const JsonReader objects = root.at("objects");
    for (size_t i = 0; i < objects.size(); ++i) parseObject(objects.at(i), i);
    if (objects.size() == 0) logWarning(mFileName, ": /objects: the scene has no objects");
    if (auto l = root.find("lights")) {
      for (size_t i = 0; i < l->size(); ++i) parseLight(l->at(i), i);
    }
    if (auto m = root.find("media")) {
      m->requireArray();
      if (m->size() > kMaxMedia)
        m->fail("at most " + std::to_string(kMaxMedia) + " medium is supported, got " + std::to_string(m->size()));
      for (size_t i = 0; i < m->size(); ++i) parseMedium(m->at(i), i);
    }
    if (auto r = root.find("render")) mScene.render.setFromJson(r->json(), mFileName, r->path(), "render");
    if (auto d = root.find("duration")) mScene.duration = d->asNumber(0.0, 1e9);
    mScene.baseCamera = mScene.camera;
    mScene.baseLights = mScene.lights;
    mScene.lightAnimations.resize(mScene.lights.size());
    if (mScene.animated()) {
      computeAnimatedBounds(mScene);
      poseScene(mScene, 0.0);
      mScene.camera = cameraAt(mScene, 0.0);
    }
  }

 private:
  void parseCamera(const JsonReader& c) {
    c.allowOnlyKeys({"position", "target", "up", "fov_y_deg", "animation"});
    Camera& cam = mScene.camera;
    cam.position = c.at("position").asVec3();
    cam.target = c.at("target").asVec3();
    const JsonReader up = c.at("up");
    cam.up = up.asVec3();
    cam.fovYDeg = fovValue(c.at("fov_y_deg"));
    if (auto a = c.find("animation")) {
      CameraAnimation& anim = mScene.cameraAnimation;
      parseAnimationBlock(*a, {"position", "target", "fov_y_deg"}, "the camera", [&](const std::string& key,
                                                                                       const JsonReader& p) {
        if (key == "fov_y_deg")
          anim.fovYDeg = parseTrack<float>(p, fovValue);
        else
          (key == "position" ? anim.position : anim.target) =
              parseTrack<glm::vec3>(p, [](const JsonReader& v) { return v.asVec3(); });
      });
    }
    const glm::vec3 view = cam.target - cam.position;
    if (!(glm::length(view) > 0.0f)) c.at("target").fail("camera target must differ from its position");
    if (!(glm::length(cam.up) > 0.0f)) up.fail("up vector must not be zero");
    cam.up = glm::normalize(cam.up);
    if (glm::length(glm::cross(glm::normalize(view), cam.up)) < kMinUpSine)
      up.fail("up vector must not be parallel to the view direction");
  }

  void parseMaterials(const JsonReader& mats) {
    mats.requireObject();
    for (const std::string& name : mats.keys()) {  // nlohmann's object is a std::map: name order
      const JsonReader m = mats.at(name);
      m.allowOnlyKeys({"albedo", "emission"});
      Material mat;
      mat.name = name;
      const JsonReader albedo = m.at("albedo");
      mat.albedo = albedo.asVec3();
      for (size_t k = 0; k < 3; ++k) albedo.at(k).asNumber(0.0, 1.0);
      if (auto e = m.find("emission")) {
        mat.emission = e->asVec3();
        for (size_t k = 0; k < 3; ++k) {
          if (mat.emission[int(k)] < 0.0f) e->at(k).fail("emission must be >= 0");
          if (e->at(k).asNumber() > kMaxLightValue)
            e->at(k).fail("emission must be at most 1e30 (the frame's 32-bit floats would overflow), got " +
                          formatNumber(e->at(k).asNumber()));
        }
      }
      mMaterialIndex[name] = int(mScene.materials.size());
      mScene.materials.push_back(mat);
    }
  }

  int materialRef(const JsonReader& r) const {
    const std::string name = r.asString();
    auto it = mMaterialIndex.find(name);
    if (it == mMaterialIndex.end()) {
      std::string known;
      for (const auto& [k, v] : mMaterialIndex) known += (known.empty() ? "" : ", ") + k;
      r.fail("unknown material \"" + name + "\" (defined: " + (known.empty() ? "none" : known) + ")");
    }
    return it->second;
  }

  void parseObject(const JsonReader& o, size_t index) {
    o.requireObject();
    const std::string type = o.at("type").asEnum({"quad", "box", "sphere", "scatter", "gltf"});
    const std::vector<std::string> common = {"type", "material", "transform", "name", "animation"};
    auto allow = [&](std::initializer_list<const char*> extra) {
      std::vector<std::string> keys = common;
      keys.insert(keys.end(), extra.begin(), extra.end());
      o.allowOnlyKeys(keys);
    };
    if (type == "quad")
      allow({"size"});
    else if (type == "box")
      allow({"size"});
    else if (type == "sphere")
      allow({"radius", "subdivisions", "inward"});
    else if (type == "scatter")
      allow({"shape", "count", "region_min", "region_max", "size_range", "subdivisions", "seed"});
    else
      allow({"file"});

    const std::string name = o.string("name", "objects/" + std::to_string(index));
    SceneObject object;
    object.name = name;
    object.jsonPath = o.path();
    object.firstMesh = mScene.meshes.size();
    object.animation = parseTransformAnimation(o, "an object");
    glm::mat4 transform(1.0f);
    if (auto t = o.find("transform")) transform = parseTransform(*t);
    // Animated objects keep object-space vertices; poseScene places them.
    const auto finish = [&] {
      object.meshCount = mScene.meshes.size() - object.firstMesh;
      for (size_t k = object.firstMesh; k < mScene.meshes.size(); ++k) {
        Mesh& m = mScene.meshes[k];
        m.object = int(mScene.objects.size());
        if (object.animation) {
          m.objectPositions = m.positions;
          m.objectNormals = m.normals;
          m.objectNormals.resize(m.positions.size(), glm::vec3(0.0f, 0.0f, 1.0f));
        }
      }
      mScene.objects.push_back(std::move(object));
    };

    if (type == "gltf") {
      GltfLoadOptions options;
      options.transform = transform;
      options.namePrefix = name;
      if (auto m = o.find("material")) options.materialOverride = materialRef(*m);
      const JsonReader f = o.at("file");
      const std::filesystem::path gltfFile = mFile.parent_path() / f.asString();
      if (!std::filesystem::is_regular_file(gltfFile)) f.fail("glTF file not found: " + gltfFile.string());
      try {
        loadGltf(gltfFile, options, mScene);
      } catch (const InputError& e) {
        f.fail(e.what());
      }
      finish();
      return;
    }

    const int material = materialRef(o.at("material"));
    Mesh mesh;
    if (type == "quad") {
      const JsonReader s = o.at("size");
      const glm::vec2 size = s.asVec2();
      for (size_t k = 0; k < 2; ++k) s.at(k).asPositive();
      mesh = makeQuad(size);
    } else if (type == "box") {
      mesh = makeBox(positiveVec3(o.at("size")));
    } else if (type == "scatter") {
      mesh = parseScatter(o);
    } else {
      const float radius = float(o.at("radius").asPositive());
      int subdivisions = kDefaultSphereSubdivisions;
      if (auto s = o.find("subdivisions")) subdivisions = s->asInt(0, kMaxSphereSubdivisions);
      mesh = makeIcosphere(radius, subdivisions, o.boolean("inward", false));
    }
    mesh.name = name;
    mesh.material = material;
    transformMesh(mesh, transform);
    mScene.meshes.push_back(std::move(mesh));
    finish();
  }

  // `scatter`: `count` copies of `shape` (sphere | box) with centres uniform in [region_min, region_max] and
  // sizes (sphere radius, box edge) uniform in size_range, deterministic from `seed`.
  static Mesh parseScatter(const JsonReader& o) {
    ScatterParams p;
    p.shape = o.at("shape").asEnum({"sphere", "box"});
    p.count = o.at("count").asInt(1, kMaxScatterCount);
    p.regionMin = o.at("region_min").asVec3();
    const JsonReader regionMax = o.at("region_max");
    p.regionMax = regionMax.asVec3();
    for (int k = 0; k < 3; ++k)
      if (!(p.regionMax[k] >= p.regionMin[k])) regionMax.at(size_t(k)).fail("region_max must be >= region_min");
    const JsonReader range = o.at("size_range");
    const glm::vec2 size = range.asVec2();
    for (size_t k = 0; k < 2; ++k) range.at(k).asPositive();
    if (!(size.y >= size.x)) range.at(1).fail("the largest size must be >= the smallest");
    p.sizeMin = size.x;
    p.sizeMax = size.y;
    if (auto s = o.find("subdivisions")) {
      if (p.shape != "sphere") s->fail("subdivisions apply to spheres only");
      p.subdivisions = s->asInt(0, kMaxScatterSubdivisions);
    }
    if (auto s = o.find("seed")) p.seed = uint32_t(s->asInt(0, 2147483647));
    if (scatterTrianglesPerCopy(p) * size_t(p.count) > kMaxScatterTriangles)
      o.at("count").fail("count × triangles per copy = " + std::to_string(scatterTrianglesPerCopy(p) * size_t(p.count)) +
                         " exceeds " + std::to_string(kMaxScatterTriangles) + " triangles");
    return makeScatter(p);
  }

  void parseMedium(const JsonReader& m, size_t index) {
    m.allowOnlyKeys({"name", "vdb", "grid", "transform", "sigma_t_scale", "albedo", "g", "convert", "animation"});
    Medium medium;
    medium.name = m.string("name", "media/" + std::to_string(index));
    const JsonReader vdb = m.at("vdb");
    medium.vdb = mFile.parent_path() / vdb.asString();
    medium.gridName = m.string("grid", "density");
    bool convert = false;
    if (auto c = m.find("convert")) convert = c->asEnum({"none", "sdf_to_fog"}) == "sdf_to_fog";
    if (auto s = m.find("sigma_t_scale")) {
      const double v = s->asNumber();
      if (!(v >= 0.0 && std::isfinite(v))) s->fail("sigma_t_scale must be a finite number >= 0 (1/m), got " + formatNumber(v));
      medium.sigmaTScale = float(v);
    }
    if (auto a = m.find("albedo")) {
      medium.albedo = a->asVec3();
      for (size_t k = 0; k < 3; ++k)
        if (!(medium.albedo[int(k)] >= 0.0f && medium.albedo[int(k)] <= 1.0f))
          a->at(k).fail("albedo must be in [0, 1]");
    }
    if (auto g = m.find("g")) {
      const double v = g->asNumber();
      if (!(v > -1.0 && v < 1.0)) g->fail("g (Henyey-Greenstein anisotropy) must be in (-1, 1), got " + formatNumber(v));
      medium.g = float(v);
    }
    medium.animation = parseTransformAnimation(m, "a medium");
    const glm::mat4 objectToWorld = m.has("transform") ? parseTransform(m.at("transform")) : glm::mat4(1.0f);
    VdbSource source;
    source.file = medium.vdb;
    source.gridName = medium.gridName;
    source.convertSdfToFog = convert;
    source.sceneFile = mFileName;
    source.jsonPath = m.path();
    medium.grid = loadDensityGrid(source);
    medium.gridToObject = medium.grid.indexToWorld;
    medium.grid.indexToWorld = objectToWorld * medium.grid.indexToWorld;
    mScene.media.push_back(std::move(medium));
  }

  void parseLight(const JsonReader& l, size_t index) {
    l.allowOnlyKeys({"type", "name", "position", "direction", "target", "intensity", "cutoff_angle_deg",
                     "beam_width_deg", "animation"});
    l.at("type").asEnum({"spot"});
    SpotLight light;
    light.name = l.string("name", "lights/" + std::to_string(index));
    light.position = l.at("position").asVec3();
    const auto direction = l.find("direction");
    const auto target = l.find("target");
    if (direction && target) l.fail("give either \"direction\" or \"target\", not both");
    if (!direction && !target) l.fail("missing \"direction\" or \"target\"");
    if (direction) {
      const glm::vec3 d = direction->asVec3();
      if (!(glm::length(d) > 0.0f)) direction->fail("direction must not be zero");
      light.direction = glm::normalize(d);
    } else {
      const glm::vec3 d = target->asVec3() - light.position;
      if (!(glm::length(d) > 0.0f)) target->fail("target must differ from the light's position");
      light.direction = glm::normalize(d);
    }
    light.intensity = intensityValue(l.at("intensity"));
    LightAnimation anim;
    if (target) anim.staticTarget = target->asVec3();
    if (auto a = l.find("animation")) {
      const auto vec3 = [](const JsonReader& v) { return v.asVec3(); };
      parseAnimationBlock(*a, {"position", "direction", "target", "intensity"}, "a light",
                          [&](const std::string& key, const JsonReader& p) {
                            if (key == "position") anim.position = parseTrack<glm::vec3>(p, vec3);
                            else if (key == "direction") anim.direction = parseTrack<glm::vec3>(p, vec3);
                            else if (key == "target") anim.target = parseTrack<glm::vec3>(p, vec3);
                            else anim.intensity = parseTrack<glm::vec3>(p, intensityValue);
                          });
      if (anim.direction && anim.target)
        a->at("target").fail("animate either \"direction\" or \"target\", not both");
    }
    mScene.lightAnimations.resize(index);
    mScene.lightAnimations.push_back(std::move(anim));
    const JsonReader cutoff = l.at("cutoff_angle_deg");
    const double c = cutoff.asNumber();
    if (!(c > 0.0 && c <= kMaxCutoffDeg))
      cutoff.fail("cutoff angle must be in (0, " + formatNumber(kMaxCutoffDeg) +
                  "] degrees (spot shadow maps are perspective), got " + formatNumber(c));
    const JsonReader beam = l.at("beam_width_deg");
    const double b = beam.asNumber();
    if (!(b >= 0.0 && b <= c))
      beam.fail("beam width must be in [0, cutoff_angle_deg = " + formatNumber(c) + "] degrees, got " +
                formatNumber(b));
    light.cutoffAngleDeg = float(c);
    light.beamWidthDeg = float(b);
    mScene.lights.push_back(light);
  }

  std::filesystem::path mFile;
  std::string mFileName;
  Scene& mScene;
  std::map<std::string, int> mMaterialIndex;
};

}  // namespace

Scene loadScene(const std::filesystem::path& file, const PropertyRegistry& registry) {
  Scene scene(registry);
  scene.file = file;
  const Json json = readJsonFile(file);
  SceneParser(file, scene).parse(json);
  return scene;
}

}  // namespace ml
