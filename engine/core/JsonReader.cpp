#include "core/JsonReader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/Error.h"

namespace ml {

namespace {
const char* typeName(const Json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  return "an object";
}
}  // namespace

Json readJsonFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string(), "", "cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  try {
    return Json::parse(buffer.str(), nullptr, true, /*ignore_comments=*/true);
  } catch (const Json::parse_error& e) {
    // nlohmann reports a byte offset; turn it into line:column for the user.
    const std::string text = buffer.str();
    const size_t offset = std::min<size_t>(e.byte, text.size());
    size_t line = 1, column = 1;
    for (size_t i = 0; i + 1 < offset; ++i) {
      if (text[i] == '\n') { ++line; column = 1; } else { ++column; }
    }
    std::string what = e.what();
    const size_t cut = what.find("syntax error");
    throw InputError(file.string(), "",
                     ("line " + std::to_string(line) + ", column " + std::to_string(column)) + ": invalid JSON: " +
                         (cut == std::string::npos ? what : what.substr(cut)));
  }
}

std::string jsonPointerEscape(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

JsonReader::JsonReader(const Json& value, std::string file, std::string path)
    : mValue(&value), mFile(std::move(file)), mPath(std::move(path)) {}

void JsonReader::fail(const std::string& message) const { throw InputError(mFile, pathOr(), message); }

void JsonReader::requireObject() const {
  if (!mValue->is_object()) fail(std::string("expected an object, got ") + typeName(*mValue));
}

void JsonReader::allowOnlyKeys(std::initializer_list<const char*> allowed) const {
  allowOnlyKeys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void JsonReader::allowOnlyKeys(const std::vector<std::string>& allowed) const {
  requireObject();
  for (auto it = mValue->begin(); it != mValue->end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(mFile, mPath + "/" + jsonPointerEscape(it.key()),
                       "unknown key (allowed here: " + list + ")");
    }
  }
}

bool JsonReader::has(const std::string& key) const { return mValue->is_object() && mValue->contains(key); }

JsonReader JsonReader::at(const std::string& key) const {
  requireObject();
  auto it = mValue->find(key);
  if (it == mValue->end()) fail("missing required key \"" + key + "\"");
  return JsonReader(*it, mFile, mPath + "/" + jsonPointerEscape(key));
}

std::optional<JsonReader> JsonReader::find(const std::string& key) const {
  requireObject();
  auto it = mValue->find(key);
  if (it == mValue->end()) return std::nullopt;
  return JsonReader(*it, mFile, mPath + "/" + jsonPointerEscape(key));
}

std::vector<std::string> JsonReader::keys() const {
  requireObject();
  std::vector<std::string> out;
  for (auto it = mValue->begin(); it != mValue->end(); ++it) out.push_back(it.key());
  return out;
}

void JsonReader::requireArray() const {
  if (!mValue->is_array()) fail(std::string("expected an array, got ") + typeName(*mValue));
}

size_t JsonReader::size() const {
  requireArray();
  return mValue->size();
}

JsonReader JsonReader::at(size_t index) const {
  requireArray();
  if (index >= mValue->size()) fail("index " + std::to_string(index) + " out of range");
  return JsonReader((*mValue)[index], mFile, mPath + "/" + std::to_string(index));
}

double JsonReader::asNumber() const {
  if (!mValue->is_number()) fail(std::string("expected a number, got ") + typeName(*mValue));
  const double v = mValue->get<double>();
  if (!std::isfinite(v)) fail("expected a finite number");
  return v;
}

double JsonReader::asNumber(double minValue, double maxValue) const {
  const double v = asNumber();
  if (v < minValue || v > maxValue) {
    std::ostringstream s;
    s << "value " << v << " out of range [" << minValue << ", " << maxValue << "]";
    fail(s.str());
  }
  return v;
}

double JsonReader::asPositive() const {
  const double v = asNumber();
  if (!(v > 0.0)) {
    std::ostringstream s;
    s << "expected a positive number, got " << v;
    fail(s.str());
  }
  return v;
}

int JsonReader::asInt(int minValue, int maxValue) const {
  if (!mValue->is_number_integer() && !(mValue->is_number_float() && std::floor(mValue->get<double>()) ==
                                                                          mValue->get<double>())) {
    fail(std::string("expected an integer, got ") + typeName(*mValue));
  }
  const double v = mValue->get<double>();
  if (v < minValue || v > maxValue) {
    std::ostringstream s;
    s << "value " << v << " out of range [" << minValue << ", " << maxValue << "]";
    fail(s.str());
  }
  return static_cast<int>(v);
}

bool JsonReader::asBool() const {
  if (!mValue->is_boolean()) fail(std::string("expected true or false, got ") + typeName(*mValue));
  return mValue->get<bool>();
}

std::string JsonReader::asString() const {
  if (!mValue->is_string()) fail(std::string("expected a string, got ") + typeName(*mValue));
  return mValue->get<std::string>();
}

std::string JsonReader::asEnum(std::initializer_list<const char*> choices) const {
  const std::string v = asString();
  std::string list;
  for (const char* c : choices) {
    if (v == c) return v;
    list += (list.empty() ? "" : ", ") + std::string(c);
  }
  fail("unknown value \"" + v + "\" (expected one of: " + list + ")");
}

std::vector<double> JsonReader::asNumbers(size_t count) const {
  const std::string expected = "expected " + std::to_string(count) + " numbers";
  if (!mValue->is_array() || mValue->size() != count) fail(expected);
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) {
    const Json& e = (*mValue)[i];
    if (!e.is_number()) fail(expected);
    const double v = e.get<double>();
    if (!std::isfinite(v)) fail(expected + " (finite)");
    out.push_back(v);
  }
  return out;
}

glm::vec2 JsonReader::asVec2() const {
  auto v = asNumbers(2);
  return {v[0], v[1]};
}
glm::vec3 JsonReader::asVec3() const {
  auto v = asNumbers(3);
  return {v[0], v[1], v[2]};
}
glm::vec4 JsonReader::asVec4() const {
  auto v = asNumbers(4);
  return {v[0], v[1], v[2], v[3]};
}

glm::ivec2 JsonReader::asInt2(int minValue, int maxValue) const {
  const std::string expected = "expected 2 integers";
  if (!mValue->is_array() || mValue->size() != 2) fail(expected);
  glm::ivec2 out;
  for (int i = 0; i < 2; ++i) out[i] = at(size_t(i)).asInt(minValue, maxValue);
  return out;
}

double JsonReader::number(const std::string& key, double fallback) const {
  auto r = find(key);
  return r ? r->asNumber() : fallback;
}
bool JsonReader::boolean(const std::string& key, bool fallback) const {
  auto r = find(key);
  return r ? r->asBool() : fallback;
}
std::string JsonReader::string(const std::string& key, const std::string& fallback) const {
  auto r = find(key);
  return r ? r->asString() : fallback;
}
glm::vec3 JsonReader::vec3(const std::string& key, const glm::vec3& fallback) const {
  auto r = find(key);
  return r ? r->asVec3() : fallback;
}

}  // namespace ml
