/// @file
/// The three error tiers of voxroad, in one place.
///
/// 1. `VOXROAD_ASSERT(cond, msg)` — an internal invariant; a failure is a bug in voxroad and
///    aborts with the file, line and message (active in every build type).
/// 2. `voxroad::InputError` — bad user input (a corrupt file, a bad option value, a query point
///    outside the map). The message names the file, field or option and the offending value.
/// 3. Status enums in result structs — expected outcomes such as "no path" or "time limit".
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace voxroad {

/// Thrown for invalid user input. `what()` names the source (file, option) and the bad value.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// An InputError about a file itself rather than its content: it cannot be opened, read or
/// written (missing, a folder, no permission, a full disk). Front ends that tell the two apart
/// (the Python module: OSError against ValueError) catch this one first.
class FileError : public InputError {
 public:
  /// `error_number`: the errno of the failure, 0 when the system gave none.
  FileError(const std::string& message, std::string path, int error_number)
      : InputError(message), path_(std::move(path)), error_number_(error_number) {}
  const std::string& path() const { return path_; }
  int errorNumber() const { return error_number_; }

 private:
  std::string path_;
  int error_number_ = 0;
};

namespace detail {
[[noreturn]] inline void assertFailed(const char* expr, const char* file, int line,
                                      const std::string& message) {
  std::fprintf(stderr, "voxroad internal error: %s:%d: assertion '%s' failed: %s\n", file, line,
               expr, message.c_str());
  std::abort();
}

/// Concatenates streamable values into one string (used to build error messages).
template <typename... Args>
std::string concat(const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}
}  // namespace detail

/// Throws FileError about `path` (errno `error_number`, 0: none) with the concatenation of the
/// arguments as message.
template <typename... Args>
[[noreturn]] void throwFileError(const std::string& path, int error_number, const Args&... args) {
  throw FileError(detail::concat(args...), path, error_number);
}

/// Throws InputError with the concatenation of the arguments as message.
template <typename... Args>
[[noreturn]] void throwInputError(const Args&... args) {
  throw InputError(detail::concat(args...));
}

}  // namespace voxroad

/// Checks an internal invariant (a bug in voxroad if it fails). Always on.
#define VOXROAD_ASSERT(cond, msg)                                                   \
  do {                                                                              \
    if (!(cond)) ::voxroad::detail::assertFailed(#cond, __FILE__, __LINE__, (msg)); \
  } while (false)
