#pragma once
// Strict, path-aware reading of JSON input files. Every accessor that fails throws InputError naming the file and
// the JSON pointer of the offending value, e.g. "scenes/x.json: /objects/3/size: expected 3 numbers".
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

namespace ml {

using Json = nlohmann::json;

// Reads and parses a JSON file; a syntax error names the file, line and column.
Json readJsonFile(const std::filesystem::path& file);

class JsonReader {
 public:
  JsonReader(const Json& value, std::string file, std::string path = "");

  const Json& json() const { return *mValue; }
  const std::string& file() const { return mFile; }
  const std::string& path() const { return mPath; }
  std::string pathOr(const char* rootName = "/") const { return mPath.empty() ? rootName : mPath; }

  [[noreturn]] void fail(const std::string& message) const;

  // Objects.
  void requireObject() const;
  // Fails on the first key that is not in `allowed`, naming it.
  void allowOnlyKeys(std::initializer_list<const char*> allowed) const;
  void allowOnlyKeys(const std::vector<std::string>& allowed) const;
  bool has(const std::string& key) const;
  JsonReader at(const std::string& key) const;  // fails if missing
  std::optional<JsonReader> find(const std::string& key) const;
  std::vector<std::string> keys() const;

  // Arrays.
  void requireArray() const;
  size_t size() const;
  JsonReader at(size_t index) const;

  // Scalars and small vectors.
  bool isNumber() const { return mValue->is_number(); }
  bool isString() const { return mValue->is_string(); }
  bool isArray() const { return mValue->is_array(); }
  bool isObject() const { return mValue->is_object(); }
  double asNumber() const;
  double asNumber(double minValue, double maxValue) const;  // inclusive range
  double asPositive() const;                                // > 0
  int asInt(int minValue, int maxValue) const;
  bool asBool() const;
  std::string asString() const;
  std::string asEnum(std::initializer_list<const char*> choices) const;
  glm::vec2 asVec2() const;
  glm::vec3 asVec3() const;
  glm::vec4 asVec4() const;
  glm::ivec2 asInt2(int minValue, int maxValue) const;
  std::vector<double> asNumbers(size_t count) const;

  // Convenience: optional members with defaults.
  double number(const std::string& key, double fallback) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  glm::vec3 vec3(const std::string& key, const glm::vec3& fallback) const;

 private:
  const Json* mValue;
  std::string mFile;
  std::string mPath;
};

// Escapes a key for use in a JSON pointer (RFC 6901: "~" -> "~0", "/" -> "~1").
std::string jsonPointerEscape(const std::string& key);

}  // namespace ml
