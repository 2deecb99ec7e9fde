/// @file
/// libpng callbacks shared by the PNG reader (floor plans) and writer (not installed).
#pragma once

#include <png.h>

#include <cstdio>

namespace voxroad::detail {

/// libpng error callback: copies libpng's message into `State::message` (a char array) of the
/// state object registered as the error pointer and jumps back to the caller's setjmp.
template <typename State>
void pngErrorToState(png_structp png, png_const_charp message) {
  auto* state = static_cast<State*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof(state->message), "%s", message);
  png_longjmp(png, 1);
}

/// libpng warning callback: warnings (e.g. an unknown ancillary chunk) are not errors.
inline void pngIgnoreWarning(png_structp, png_const_charp) {}

}  // namespace voxroad::detail
