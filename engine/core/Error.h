#pragma once
// Errors with context. InputError is the user's fault (bad file, bad field, bad flag): the program prints one line
// naming the file and the JSON path and exits with status 2. RuntimeError is everything else (GL, I/O): status 1.
#include <stdexcept>
#include <string>

namespace ml {

class InputError : public std::runtime_error {
 public:
  // file: the file at fault (may be empty for command-line input); jsonPath: a JSON pointer such as
  // "/objects/3/size" (may be empty); message: what is wrong, e.g. "expected 3 numbers".
  InputError(std::string file, std::string jsonPath, std::string message);
  const std::string& file() const { return mFile; }
  const std::string& jsonPath() const { return mJsonPath; }
  const std::string& message() const { return mMessage; }

 private:
  std::string mFile, mJsonPath, mMessage;
};

class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Exit statuses shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRuntimeError = 1;
inline constexpr int kExitInputError = 2;

}  // namespace ml
