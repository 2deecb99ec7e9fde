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

namespace voxroad {

/// Thrown for invalid user input. `what()` names the source (file, option) and the bad value.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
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
