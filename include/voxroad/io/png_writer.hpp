/// @file
/// A small PNG encoder (libpng): 8-bit RGBA images, for the raster exports.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace voxroad {

/// Writes an 8-bit RGBA PNG (non-interlaced, default compression). `rgba` holds width x height
/// pixels, rows top to bottom, 4 bytes (r, g, b, alpha; alpha 255 = opaque) per pixel.
/// @throws InputError "PNG '<path>': ..." if width or height is not positive or above libpng's
/// limit of 1 000 000, if rgba.size() is not 4 x width x height (nothing is written then), or if
/// the file cannot be opened or written.
void writePngRgba(const std::string& path, int width, int height,
                  const std::vector<std::uint8_t>& rgba);

}  // namespace voxroad
