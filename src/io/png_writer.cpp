#include "voxroad/io/png_writer.hpp"

#include <png.h>

#include <cstdio>
#include <string>

#include "internal/atomic_file.hpp"
#include "libpng_callbacks.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

// libpng's default user limit on the image width and height (png_set_user_limits).
constexpr int kMaxSide = 1000000;

/// State shared with the libpng callbacks. libpng reports errors by longjmp to the setjmp in
/// encodePng, so everything that needs cleaning up lives here, outside that function's frame.
struct PngEncoder {
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::string encoded;  // the file's bytes, written atomically once complete
  char message[256] = {};
  std::vector<png_const_bytep> rows;

  ~PngEncoder() {
    if (png) png_destroy_write_struct(&png, info ? &info : nullptr);
  }
};

void pngWrite(png_structp png, png_bytep data, png_size_t n) {
  static_cast<PngEncoder*>(png_get_io_ptr(png))->encoded.append(reinterpret_cast<char*>(data), n);
}

void pngFlush(png_structp) {}

/// Encodes e.rows into e.encoded; returns false with e.message set on a libpng or write error.
/// Only trivially destructible locals live here, so the longjmp of an error skips no destructor.
bool encodePng(PngEncoder& e, int width, int height) {
  if (setjmp(png_jmpbuf(e.png))) return false;
  png_set_write_fn(e.png, &e, pngWrite, pngFlush);
  png_set_IHDR(e.png, e.info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(e.png, e.info);
  // libpng does not modify the rows it writes; its API just predates const.
  png_write_image(e.png, const_cast<png_bytepp>(e.rows.data()));
  png_write_end(e.png, e.info);
  return true;
}

}  // namespace

void writePngRgba(const std::string& path, int width, int height,
                  const std::vector<std::uint8_t>& rgba) {
  if (width <= 0 || height <= 0 || width > kMaxSide || height > kMaxSide) {
    throwInputError("PNG '", path, "': image size ", width, " x ", height, " px: sides must be 1..",
                    kMaxSide);
  }
  const std::size_t row_bytes = 4 * static_cast<std::size_t>(width);
  const std::size_t expected = row_bytes * static_cast<std::size_t>(height);
  if (rgba.size() != expected) {
    throwInputError("PNG '", path, "': ", rgba.size(), " bytes of RGBA data for ", width, " x ",
                    height, " px, expected ", expected);
  }
  PngEncoder e;
  e.rows.resize(static_cast<std::size_t>(height));
  for (std::size_t r = 0; r < e.rows.size(); ++r)
    e.rows[r] = rgba.data() + row_bytes * r;
  e.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &e, detail::pngErrorToState<PngEncoder>,
                                  detail::pngIgnoreWarning);
  if (e.png) e.info = png_create_info_struct(e.png);
  if (!e.png || !e.info) throwInputError("PNG '", path, "': cannot initialise libpng");
  if (!encodePng(e, width, height)) throwInputError("PNG '", path, "': ", e.message);
  detail::writeFileAtomically(path, "PNG", e.encoded.data(), e.encoded.size());
}

}  // namespace voxroad
