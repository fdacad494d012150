#include "core/Error.h"

namespace ml {

namespace {
std::string formatInputError(const std::string& file, const std::string& path, const std::string& message) {
  std::string s;
  if (!file.empty()) s += file + ": ";
  if (!path.empty()) s += path + ": ";
  return s + message;
}
}  // namespace

InputError::InputError(std::string file, std::string jsonPath, std::string message)
    : std::runtime_error(formatInputError(file, jsonPath, message)),
      mFile(std::move(file)),
      mJsonPath(std::move(jsonPath)),
      mMessage(std::move(message)) {}

}  // namespace ml
