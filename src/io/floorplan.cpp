#include "voxroad/io/floorplan.hpp"

#include <png.h>

#include <yaml-cpp/yaml.h>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <string_view>
#include <vector>

#include "file_util.hpp"
#include "libpng_callbacks.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

using io_detail::excerpt;
using io_detail::lower;
using io_detail::readWholeFile;
using io_detail::trim;

namespace fs = std::filesystem;

constexpr std::uint64_t kMaxVoxels = std::numeric_limits<std::int32_t>::max();

enum class Cell : std::uint8_t { kFree, kOccupied, kUnknown };
enum class Mode { kTrinary, kScale, kRaw };

/// A decoded image: `channels` interleaved samples per pixel (1 grey, 2 grey + alpha, 3 RGB,
/// 4 RGBA), rows top to bottom, samples in 0..maxval.
struct Image {
  int width = 0;
  int height = 0;
  int channels = 1;
  int maxval = 255;
  std::vector<std::uint8_t> samples;
};

/// The map_server parameters of one plan.
struct PlanSpec {
  double resolution_m = 0.0;
  double origin_x_m = 0.0;
  double origin_y_m = 0.0;
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  Mode mode = Mode::kTrinary;
};

std::optional<double> parseDouble(std::string_view s) {
  const std::optional<double> v = io_detail::parseNumber<double>(trim(s));
  if (!v || !std::isfinite(*v)) return std::nullopt;
  return v;
}

// ---- PGM ------------------------------------------------------------------------------------

/// Throws InputError "PGM '<path>': field '<field>': <details>".
template <typename... Args>
[[noreturn]] void failPgm(const std::string& path, std::string_view field, const Args&... details) {
  throwInputError("PGM '", path, "': field '", field, "': ", details...);
}

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/// Skips whitespace and '#' comments (which run to the end of the line).
void skipSpaceAndComments(std::string_view s, std::size_t& i) {
  while (i < s.size()) {
    if (isSpace(s[i])) {
      ++i;
    } else if (s[i] == '#') {
      while (i < s.size() && s[i] != '\n' && s[i] != '\r') {
        ++i;
      }
    } else {
      break;
    }
  }
}

/// Reads a non-negative decimal header integer after optional whitespace and comments.
std::uint64_t readPgmHeaderInt(const std::string& path, std::string_view s, std::size_t& i,
                               std::string_view field) {
  skipSpaceAndComments(s, i);
  if (i == s.size()) failPgm(path, field, "the file ends before this header value");
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data() + i, s.data() + s.size(), v);
  const std::size_t used = static_cast<std::size_t>(end - (s.data() + i));
  if (ec == std::errc::result_out_of_range) {
    failPgm(path, field, "value '", excerpt(s.substr(i, used)), "' is too large");
  }
  if (ec != std::errc() || (used < s.size() - i && !isSpace(s[i + used]) && s[i + used] != '#')) {
    failPgm(path, field, "expected a non-negative decimal integer, got '",
            excerpt(s.substr(i, std::min<std::size_t>(s.size() - i, 12))), "'");
  }
  i += used;
  return v;
}

Image parsePgm(const std::string& path, std::string_view s) {
  const bool binary = s[1] == '5';
  std::size_t i = 2;
  const std::uint64_t width = readPgmHeaderInt(path, s, i, "width");
  const std::uint64_t height = readPgmHeaderInt(path, s, i, "height");
  const std::uint64_t maxval = readPgmHeaderInt(path, s, i, "maxval");
  if (width == 0) failPgm(path, "width", "must be positive, got 0");
  if (height == 0) failPgm(path, "height", "must be positive, got 0");
  if (width > kMaxVoxels || height > kMaxVoxels || width * height > kMaxVoxels) {
    failPgm(path, "width", width, " x ", height,
            " pixels exceed the supported maximum of 2^31 - 1");
  }
  if (maxval == 0 || maxval > 65535) {
    failPgm(path, "maxval", "must be 1..255, got ", maxval);
  }
  if (maxval > 255) {
    failPgm(path, "maxval", "16-bit PGM (maxval ", maxval,
            ") is not supported; voxroad reads 8-bit plans (maxval 1..255), convert the image");
  }
  Image img;
  img.width = static_cast<int>(width);
  img.height = static_cast<int>(height);
  img.maxval = static_cast<int>(maxval);
  const std::size_t count = static_cast<std::size_t>(width * height);
  if (binary) {
    // Exactly one whitespace byte separates maxval from the raster.
    if (i < s.size() && !isSpace(s[i])) {
      failPgm(path, "maxval", "expected one whitespace byte after maxval, got '",
              excerpt(s.substr(i, 1)), "'");
    }
    if (i < s.size()) ++i;
    const std::size_t available = s.size() - i;
    if (available < count) {
      failPgm(path, "data", "truncated pixel data: expected ", count, " bytes (", width, " x ",
              height, ") after the header, got ", available);
    }
    img.samples.assign(s.begin() + static_cast<std::ptrdiff_t>(i),
                       s.begin() + static_cast<std::ptrdiff_t>(i + count));
    for (std::size_t p = 0; p < count; ++p) {
      if (img.samples[p] > maxval) {
        failPgm(path, "data", "pixel value ", int{img.samples[p]}, " at column ", p % width,
                ", row ", p / width, " exceeds maxval ", maxval);
      }
    }
    return img;
  }
  // Each ASCII value takes a digit and a separator (but the last): check before allocating.
  if (s.size() - std::min(i, s.size()) + 1 < 2 * count) {
    failPgm(path, "data", "truncated pixel data: expected ", count, " values (", width, " x ",
            height, "), the ", s.size() - std::min(i, s.size()),
            " bytes after the header cannot hold them");
  }
  img.samples.resize(count);
  for (std::size_t p = 0; p < count; ++p) {
    skipSpaceAndComments(s, i);
    if (i == s.size()) {
      failPgm(path, "data", "truncated pixel data: expected ", count, " values (", width, " x ",
              height, "), got ", p);
    }
    unsigned v = 0;
    const auto [end, ec] = std::from_chars(s.data() + i, s.data() + s.size(), v);
    const std::size_t used = static_cast<std::size_t>(end - (s.data() + i));
    if (ec != std::errc() || (used < s.size() - i && !isSpace(s[i + used]) && s[i + used] != '#')) {
      failPgm(path, "data", "value ", p, " (column ", p % width, ", row ", p / width,
              ") is not a decimal integer: '",
              excerpt(s.substr(i, std::min<std::size_t>(s.size() - i, 12))), "'");
    }
    if (v > maxval) {
      failPgm(path, "data", "pixel value ", v, " at column ", p % width, ", row ", p / width,
              " exceeds maxval ", maxval);
    }
    img.samples[p] = static_cast<std::uint8_t>(v);
    i += used;
  }
  return img;
}

// ---- PNG ------------------------------------------------------------------------------------

/// State shared with the libpng callbacks. libpng reports errors by longjmp to the setjmp in
/// decodePng, so everything that needs cleaning up lives here, outside that function's frame.
struct PngDecoder {
  png_structp png = nullptr;
  png_infop info = nullptr;
  const std::string* bytes = nullptr;
  std::size_t pos = 0;
  char message[256] = {};
  Image image;
  std::vector<png_bytep> rows;

  ~PngDecoder() {
    if (png) png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
  }
};

void pngRead(png_structp png, png_bytep out, png_size_t n) {
  auto* d = static_cast<PngDecoder*>(png_get_io_ptr(png));
  if (d->bytes->size() - d->pos < n) png_error(png, "truncated data: the file ends early");
  std::memcpy(out, d->bytes->data() + d->pos, n);
  d->pos += n;
}

/// Decodes into d.image; returns false with d.message set on a libpng error. Only trivially
/// destructible locals live here, so the longjmp of an error skips no destructor.
bool decodePng(PngDecoder& d) {
  if (setjmp(png_jmpbuf(d.png))) return false;
  png_set_read_fn(d.png, &d, pngRead);
  png_read_info(d.png, d.info);
  const png_uint_32 width = png_get_image_width(d.png, d.info);
  const png_uint_32 height = png_get_image_height(d.png, d.info);
  if (width == 0 || height == 0 || std::uint64_t{width} * height > kMaxVoxels) {
    std::snprintf(d.message, sizeof(d.message),
                  "%u x %u pixels: sizes must be positive and at most 2^31 - 1 pixels in total",
                  static_cast<unsigned>(width), static_cast<unsigned>(height));
    return false;
  }
  // Before the image is allocated: its rows (at least one filter byte plus one bit per pixel)
  // must fit in the file's compressed bytes, which deflate expands at most 1032 times.
  const png_byte depth = png_get_bit_depth(d.png, d.info);
  const std::uint64_t min_raw =
      std::uint64_t{height} * ((std::uint64_t{width} * depth + 7) / 8 + 1);
  using io_detail::kMaxDeflateRatio;
  if (min_raw > (d.bytes->size() + 1) * kMaxDeflateRatio) {
    std::snprintf(d.message, sizeof(d.message),
                  "%u x %u pixels cannot be held by the %zu bytes of the file (deflate expands at "
                  "most %u times)",
                  static_cast<unsigned>(width), static_cast<unsigned>(height), d.bytes->size(),
                  static_cast<unsigned>(kMaxDeflateRatio));
    return false;
  }
  png_set_expand(d.png);  // palette -> RGB, grey below 8 bits -> 8 bits, tRNS -> alpha
  png_set_strip_16(d.png);
  png_set_interlace_handling(d.png);
  png_read_update_info(d.png, d.info);
  const int channels = png_get_channels(d.png, d.info);
  const std::size_t row_bytes = png_get_rowbytes(d.png, d.info);
  if (channels < 1 || channels > 4 || row_bytes != std::size_t{width} * channels) {
    std::snprintf(d.message, sizeof(d.message), "unsupported pixel layout (%d channels)", channels);
    return false;
  }
  d.image.width = static_cast<int>(width);
  d.image.height = static_cast<int>(height);
  d.image.channels = channels;
  d.image.maxval = 255;
  d.image.samples.resize(row_bytes * height);
  d.rows.resize(height);
  for (png_uint_32 r = 0; r < height; ++r) {
    d.rows[r] = d.image.samples.data() + row_bytes * r;
  }
  png_read_image(d.png, d.rows.data());
  return true;
}

Image parsePng(const std::string& path, const std::string& bytes) {
  PngDecoder d;
  d.bytes = &bytes;
  d.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &d, detail::pngErrorToState<PngDecoder>,
                                 detail::pngIgnoreWarning);
  if (d.png) d.info = png_create_info_struct(d.png);
  if (!d.png || !d.info) throwInputError("PNG '", path, "': cannot initialise libpng");
  if (!decodePng(d)) throwInputError("PNG '", path, "': ", d.message);
  return std::move(d.image);
}

// ---- Image sniffing ---------------------------------------------------------------------------

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

bool isPng(std::string_view s) {
  return s.size() >= 8 && std::memcmp(s.data(), kPngSignature, 8) == 0;
}

bool isPnm(std::string_view s) {
  return s.size() >= 2 && s[0] == 'P' && s[1] >= '1' && s[1] <= '7';
}

/// Decodes the bytes of a PGM or PNG file, recognised by its signature.
Image decodeImage(const std::string& path, const std::string& bytes) {
  if (isPng(bytes)) return parsePng(path, bytes);
  if (isPnm(bytes)) {
    if (bytes[1] == '5' || bytes[1] == '2') return parsePgm(path, bytes);
    throwInputError("Image '", path, "': field 'magic': Netpbm type 'P", bytes[1],
                    "' is not supported; voxroad reads greyscale PGM ('P5', 'P2') and PNG");
  }
  throwInputError("Image '", path,
                  "': field 'magic': not a PGM ('P5' or 'P2') or PNG file; it starts with '",
                  excerpt(std::string_view(bytes).substr(0, 8)), "'");
}

Image readImage(const std::string& path) {
  return decodeImage(path, readWholeFile(path, "Image"));
}

bool hasImageExtension(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  return ext == ".pgm" || ext == ".png" || ext == ".pnm";
}

// ---- yaml -----------------------------------------------------------------------------------

/// One `key: value` line of the flat map_server yaml.
struct YamlEntry {
  int line = 0;
  bool is_list = false;
  bool is_map = false;  // an error only if the field is used
  bool nested = false;  // a list item that is not a single value (an error only if used)
  std::string scalar;
  std::vector<std::string> items;
};

/// Throws InputError "Floorplan '<path>': line <line>: field '<field>': <details>" (no line
/// part when line is 0).
template <typename... Args>
[[noreturn]] void failField(const std::string& path, int line, std::string_view field,
                            const Args&... details) {
  if (line > 0) {
    throwInputError("Floorplan '", path, "': line ", line, ": field '", field, "': ", details...);
  }
  throwInputError("Floorplan '", path, "': field '", field, "': ", details...);
}

/// The top-level fields of a map_server yaml, read with yaml-cpp as map_server reads them: any
/// YAML (quoted strings, block and flow lists, comments), fields it does not use are ignored.
/// A field's value is a scalar or a list of scalars; lines are 1-based.
std::map<std::string, YamlEntry> parseYaml(const std::string& path, std::string_view text) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    throwInputError("Floorplan '", path, "': line ", e.mark.line + 1, ": not valid YAML: ", e.msg);
  }
  std::map<std::string, YamlEntry> entries;
  if (root.IsNull()) return entries;
  if (!root.IsMap()) {
    throwInputError("Floorplan '", path, "': line ", root.Mark().line + 1,
                    ": expected 'key: value' fields at the top level");
  }
  for (const auto& field : root) {
    const int line = field.first.Mark().line + 1;
    if (!field.first.IsScalar()) {
      throwInputError("Floorplan '", path, "': line ", line, ": a key must be a plain value");
    }
    const std::string key = field.first.Scalar();
    const YAML::Node& value = field.second;
    YamlEntry entry;
    entry.line = line;
    if (value.IsSequence()) {
      entry.is_list = true;
      for (const YAML::Node& item : value) {
        entry.items.push_back(item.IsScalar() ? item.Scalar() : std::string());
        entry.nested = entry.nested || !item.IsScalar();
      }
    } else if (value.IsMap()) {
      entry.is_map = true;
    } else if (value.IsScalar()) {
      entry.scalar = value.Scalar();
    }
    const auto [it, inserted] = entries.emplace(key, std::move(entry));
    if (!inserted) {
      failField(path, line, key, "given twice (first on line ", it->second.line, ")");
    }
  }
  return entries;
}

const YamlEntry* findEntry(const std::map<std::string, YamlEntry>& entries, const char* key) {
  const auto it = entries.find(key);
  return it == entries.end() ? nullptr : &it->second;
}

void rejectMapping(const std::string& path, const char* key, const YamlEntry& e) {
  if (e.is_map) failField(path, e.line, key, "mappings are not supported in a map_server yaml");
}

const std::string& scalarOf(const std::string& path, const char* key, const YamlEntry& e) {
  rejectMapping(path, key, e);
  if (e.is_list) failField(path, e.line, key, "expected a single value, got a list");
  if (e.scalar.empty()) failField(path, e.line, key, "empty value");
  return e.scalar;
}

double numberOf(const std::string& path, const char* key, const YamlEntry& e) {
  const std::string& s = scalarOf(path, key, e);
  const std::optional<double> v = parseDouble(s);
  if (!v) failField(path, e.line, key, "'", excerpt(s), "' is not a finite number");
  return *v;
}

/// Reads a threshold field (default if absent), which must lie in [0, 1].
double thresholdOf(const std::string& path, const std::map<std::string, YamlEntry>& entries,
                   const char* key, double fallback) {
  const YamlEntry* e = findEntry(entries, key);
  if (!e) return fallback;
  const double v = numberOf(path, key, *e);
  if (v < 0.0 || v > 1.0) failField(path, e->line, key, "must lie in [0, 1], got ", v);
  return v;
}

/// The spec and image path of a yaml plan.
PlanSpec parseSpec(const std::string& path, const std::map<std::string, YamlEntry>& entries) {
  PlanSpec spec;
  const YamlEntry* res = findEntry(entries, "resolution");
  if (!res) failField(path, 0, "resolution", "missing required field");
  spec.resolution_m = numberOf(path, "resolution", *res);
  if (spec.resolution_m <= 0.0) {
    failField(path, res->line, "resolution", "must be positive, got ", spec.resolution_m);
  }
  if (spec.resolution_m < kMinResolutionM || spec.resolution_m > kMaxResolutionM) {
    failField(path, res->line, "resolution", "must be between ", kMinResolutionM, " and ",
              kMaxResolutionM, " m, got ", spec.resolution_m);
  }
  if (const YamlEntry* o = findEntry(entries, "origin")) {
    rejectMapping(path, "origin", *o);
    if (o->nested) failField(path, o->line, "origin", "list items must be single values");
    if (!o->is_list) {
      failField(path, o->line, "origin", "expected a list [x, y, yaw], got '", excerpt(o->scalar),
                "'");
    }
    // Three numbers per map_server; four are accepted (the fourth ignored) for plans such as
    // upo_lab/robbi_1.yaml.
    if (o->items.size() != 3 && o->items.size() != 4) {
      failField(path, o->line, "origin", "expected [x, y, yaw] (3 numbers; a 4th is ignored), got ",
                o->items.size(), " values");
    }
    double v[3];
    for (int a = 0; a < 3; ++a) {
      const std::optional<double> d = parseDouble(o->items[a]);
      if (!d) {
        failField(path, o->line, "origin", "value ", a + 1, " '", excerpt(o->items[a]),
                  "' is not a finite number");
      }
      v[a] = *d;
    }
    if (o->items.size() == 4 && !parseDouble(o->items[3])) {
      failField(path, o->line, "origin", "value 4 '", excerpt(o->items[3]),
                "' is not a finite number");
    }
    if (v[2] != 0.0) {
      failField(path, o->line, "origin", "yaw ", v[2],
                " rad is not 0; voxroad grids are axis-aligned, so rotated plans are not "
                "supported (rotate the image instead)");
    }
    spec.origin_x_m = v[0];
    spec.origin_y_m = v[1];
  }
  if (const YamlEntry* n = findEntry(entries, "negate")) {
    const std::string s = lower(scalarOf(path, "negate", *n));
    if (s == "1" || s == "true") {
      spec.negate = true;
    } else if (s == "0" || s == "false") {
      spec.negate = false;
    } else {
      failField(path, n->line, "negate", "expected 0, 1, true or false, got '", excerpt(s), "'");
    }
  }
  spec.occupied_thresh = thresholdOf(path, entries, "occupied_thresh", 0.65);
  spec.free_thresh = thresholdOf(path, entries, "free_thresh", 0.196);
  if (spec.free_thresh > spec.occupied_thresh) {
    const YamlEntry* f = findEntry(entries, "free_thresh");
    failField(path, f ? f->line : 0, "free_thresh", spec.free_thresh, " is above occupied_thresh ",
              spec.occupied_thresh);
  }
  if (const YamlEntry* m = findEntry(entries, "mode")) {
    const std::string s = lower(scalarOf(path, "mode", *m));
    if (s == "trinary") {
      spec.mode = Mode::kTrinary;
    } else if (s == "scale") {
      spec.mode = Mode::kScale;
    } else if (s == "raw") {
      spec.mode = Mode::kRaw;
    } else {
      failField(path, m->line, "mode", "expected trinary, scale or raw, got '", excerpt(s), "'");
    }
  }
  return spec;
}

// ---- Classification and extrusion
// ----------------------------------------------------------------

Cell threshold(double p, const PlanSpec& spec) {
  if (p > spec.occupied_thresh) return Cell::kOccupied;
  if (p < spec.free_thresh) return Cell::kFree;
  return Cell::kUnknown;
}

Cell classify(const std::uint8_t* px, int channels, int maxval, const PlanSpec& spec) {
  const bool has_alpha = channels == 2 || channels == 4;
  const int colours = has_alpha ? channels - 1 : channels;
  int sum = 0;
  for (int c = 0; c < colours; ++c) {
    sum += px[c];
  }
  const double mean = static_cast<double>(sum) / colours;
  if (spec.mode == Mode::kRaw) {
    double v = mean * 255.0 / maxval;
    if (spec.negate) v = 255.0 - v;
    v = std::round(v);
    return v > 100.0 ? Cell::kUnknown : threshold(v / 100.0, spec);
  }
  if (spec.mode == Mode::kScale && has_alpha && px[channels - 1] == 0) return Cell::kUnknown;
  const double p = spec.negate ? mean / maxval : (maxval - mean) / maxval;
  return threshold(p, spec);
}

/// Cells of res along an axis of n plan cells of plan_res (the last one may reach beyond).
int resampledCells(int n, double plan_res, double res) {
  const double cells = std::ceil(n * plan_res / res * (1.0 - 1e-12));
  // Clamped before the cast (a cast out of int's range is undefined); the grid size check that
  // follows refuses such a plan.
  if (!(cells < static_cast<double>(std::numeric_limits<int>::max()))) {
    return std::numeric_limits<int>::max();
  }
  return std::max(1, static_cast<int>(cells));
}

/// The plan's layer (nx x ny cells of plan_res, x fastest, y up) resampled to mx x my cells of
/// res (resampledCells), conservatively: a cell is occupied if any plan cell it overlaps is
/// occupied, or if it reaches beyond the plan.
std::vector<std::uint8_t> resampleLayer(const std::vector<std::uint8_t>& layer, int nx, int ny,
                                        int mx, int my, double plan_res, double res) {
  // The plan cells [first, last] a coarse cell k overlaps along one axis of n plan cells
  // (last >= n: it reaches beyond the plan). A relative slack keeps exact alignments exact.
  const auto span = [&](int k, int n, int* first, int* last) {
    const double lo = k * res / plan_res;
    const double hi = (k + 1) * res / plan_res;
    *first = static_cast<int>(std::floor(lo + 1e-9));
    *last = static_cast<int>(std::ceil(hi - 1e-9)) - 1;
    return *last < n;
  };
  std::vector<std::uint8_t> out(static_cast<std::size_t>(mx) * static_cast<std::size_t>(my));
  for (int j = 0; j < my; ++j) {
    int y0 = 0;
    int y1 = 0;
    const bool inside_y = span(j, ny, &y0, &y1);
    for (int i = 0; i < mx; ++i) {
      int x0 = 0;
      int x1 = 0;
      const bool inside_x = span(i, nx, &x0, &x1);
      bool occupied = !(inside_x && inside_y);
      for (int y = y0; y <= std::min(y1, ny - 1) && !occupied; ++y) {
        for (int x = x0; x <= std::min(x1, nx - 1) && !occupied; ++x) {
          occupied = layer[static_cast<std::size_t>(x) +
                           static_cast<std::size_t>(nx) * static_cast<std::size_t>(y)] == kOccupied;
        }
      }
      out[static_cast<std::size_t>(i) +
          static_cast<std::size_t>(mx) * static_cast<std::size_t>(j)] =
          occupied ? kOccupied : kFree;
    }
  }
  return out;
}

OccupancyGrid extrude(const std::string& path, const Image& img, const PlanSpec& spec,
                      const FloorplanOptions& options, bool resample) {
  const double res = resample ? options.resolution_m : spec.resolution_m;
  const double layers = options.height_m / res;
  // A small tolerance so that e.g. 2.5 m / 0.05 m gives 50 layers, not 51.
  const double nz_real = options.planar ? 1.0 : std::ceil(layers * (1.0 - 1e-12));
  const bool floor = options.floor && !options.planar;
  const bool ceiling = options.ceiling && !options.planar;
  const int walls = (floor ? 1 : 0) + (ceiling ? 1 : 0);
  int width = img.width;
  int height = img.height;
  if (resample) {
    width = resampledCells(img.width, spec.resolution_m, res);
    height = resampledCells(img.height, spec.resolution_m, res);
  }
  const std::uint64_t plane = static_cast<std::uint64_t>(width) * height;
  if (nz_real > static_cast<double>(kMaxVoxels) ||
      static_cast<double>(plane) * nz_real > static_cast<double>(kMaxVoxels)) {
    throwInputError("Floorplan '", path, "': ", width, " x ", height, " x ", nz_real,
                    " voxels (height ", options.height_m, " m at resolution ", res,
                    " m) exceed the supported maximum of 2^31 - 1");
  }
  const int nz = std::max(1, static_cast<int>(nz_real));
  if (nz <= walls) {
    throwInputError("Floorplan '", path, "': option 'height_m': ", options.height_m,
                    " m at resolution ", res, " m gives ", nz,
                    " layer(s), none left between floor and ceiling");
  }
  const std::uint8_t unknown = options.unknown == UnknownPolicy::kFree ? kFree : kOccupied;
  std::vector<std::uint8_t> layer(static_cast<std::size_t>(img.width) *
                                  static_cast<std::size_t>(img.height));
  const std::size_t nx = static_cast<std::size_t>(img.width);
  for (int r = 0; r < img.height; ++r) {
    const std::size_t y = static_cast<std::size_t>(img.height - 1 - r);  // row 0 is the top
    const std::uint8_t* row = img.samples.data() + nx * img.channels * r;
    for (std::size_t c = 0; c < nx; ++c) {
      const Cell cell = classify(row + c * img.channels, img.channels, img.maxval, spec);
      std::uint8_t value = unknown;
      if (cell == Cell::kOccupied) value = kOccupied;
      if (cell == Cell::kFree) value = kFree;
      layer[c + nx * y] = value;
    }
  }
  if (resample) {
    layer = resampleLayer(layer, img.width, img.height, width, height, spec.resolution_m, res);
  }
  OccupancyGrid grid(width, height, nz, res, Vec3(spec.origin_x_m, spec.origin_y_m, 0.0));
  if (options.planar) grid.markPlanar();
  std::vector<std::uint8_t>& cells = grid.cells();
  for (int k = 0; k < nz; ++k) {
    auto begin = cells.begin() + static_cast<std::ptrdiff_t>(plane * k);
    if ((k == 0 && floor) || (k == nz - 1 && ceiling)) {
      std::fill(begin, begin + static_cast<std::ptrdiff_t>(plane), kOccupied);
    } else {
      std::copy(layer.begin(), layer.end(), begin);
    }
  }
  return grid;
}

}  // namespace

void FloorplanOptions::validate() const {
  if (!std::isfinite(height_m) || height_m <= 0.0) {
    throwInputError("FloorplanOptions: height_m must be positive and finite, got ", height_m);
  }
  if (!std::isfinite(resolution_m) || resolution_m < 0.0) {
    throwInputError("FloorplanOptions: resolution_m must be 0 (not given) or positive, got ",
                    resolution_m);
  }
  if (unknown != UnknownPolicy::kOccupied && unknown != UnknownPolicy::kFree) {
    throwInputError("FloorplanOptions: unknown must be UnknownPolicy::kOccupied or kFree, got ",
                    static_cast<int>(unknown));
  }
}

OccupancyGrid readFloorplan(const std::string& path, const FloorplanOptions& options) {
  options.validate();
  const std::string bytes = readWholeFile(path, "Floorplan");
  if (isPng(bytes) || isPnm(bytes) || hasImageExtension(path)) {
    if (options.resolution_m == 0.0) {
      throwInputError("Floorplan '", path,
                      "': option 'resolution_m': a bare image records no resolution; set "
                      "FloorplanOptions::resolution_m (e.g. 0.05) or read its map_server yaml");
    }
    PlanSpec spec;
    spec.resolution_m = options.resolution_m;
    return extrude(path, decodeImage(path, bytes), spec, options, false);
  }
  const std::map<std::string, YamlEntry> entries = parseYaml(path, bytes);
  const YamlEntry* image_entry = findEntry(entries, "image");
  if (!image_entry) failField(path, 0, "image", "missing required field");
  const fs::path image_name(scalarOf(path, "image", *image_entry));
  const PlanSpec spec = parseSpec(path, entries);
  std::string image_path =
      (image_name.is_absolute() ? image_name : fs::path(path).parent_path() / image_name).string();
  std::error_code ec;
  if (image_name.is_absolute() && !fs::exists(image_path, ec)) {
    // A map saved on another machine: its image is often next to the yaml.
    const std::string beside = (fs::path(path).parent_path() / image_name.filename()).string();
    if (fs::exists(beside, ec)) {
      if (options.on_warning) {
        options.on_warning("map '" + path + "': image '" + image_path + "' does not exist; read '" +
                           beside + "' next to the yaml instead");
      }
      image_path = beside;
    }
  }
  if (!fs::exists(image_path, ec)) {
    failField(path, image_entry->line, "image", "image file '", image_path,
              "' not found (a relative path is resolved against the yaml's folder)");
  }
  Image img;
  try {
    img = readImage(image_path);
  } catch (const InputError& e) {
    failField(path, image_entry->line, "image", e.what());
  }
  const bool resample =
      options.resolution_m > 0.0 &&
      std::abs(options.resolution_m - spec.resolution_m) > 1e-12 * spec.resolution_m;
  return extrude(path, img, spec, options, resample);
}

}  // namespace voxroad
