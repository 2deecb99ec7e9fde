#include "voxroad/io/path_csv.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>

#include "file_util.hpp"
#include "internal/atomic_file.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

using io_detail::trim;

/// Parses one finite double, the whole field.
bool parseFinite(std::string_view s, double& value) {
  const std::optional<double> v = io_detail::parseNumber<double>(s);
  if (!v || !std::isfinite(*v)) return false;
  value = *v;
  return true;
}

}  // namespace

std::vector<Vec3> readPathCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throwFileError(path, errno != 0 ? errno : ENOENT, "path CSV '", path,
                   "': cannot open the file for reading");
  }
  std::string line;
  std::size_t line_no = 0;
  const std::string header = io_detail::readCsvHeader(in, line_no, false);
  if (header != "x,y,z") {
    throwInputError("path CSV '", path, "' line ", line_no == 0 ? 1 : line_no,
                    ": expected the header 'x,y,z', got '", header, "'");
  }
  std::vector<Vec3> points;
  while (std::getline(in, line)) {
    ++line_no;
    std::string_view l = trim(line);
    if (l.empty()) continue;
    Vec3 p;
    for (int a = 0; a < 3; ++a) {
      const std::size_t comma = l.find(',');
      const bool last = a == 2;
      if (last != (comma == std::string_view::npos)) {
        throwInputError("path CSV '", path, "' line ", line_no,
                        ": expected 3 comma-separated numbers x,y,z, got '", trim(line), "'");
      }
      const std::string_view field = trim(l.substr(0, comma));
      if (!parseFinite(field, p[a])) {
        throwInputError("path CSV '", path, "' line ", line_no, ": column ", "xyz"[a], " '", field,
                        "' is not a finite number");
      }
      if (!last) l.remove_prefix(comma + 1);
    }
    points.push_back(p);
  }
  if (in.bad()) throwInputError("path CSV '", path, "': reading failed");
  if (points.empty()) {
    throwInputError("path CSV '", path, "' line ", line_no + 1,
                    ": the path is empty (no waypoint after the header)");
  }
  return points;
}

void writePathCsv(const std::vector<Vec3>& points, const std::string& path) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throwInputError("path CSV '", path, "': waypoint ", i, " is not finite");
    }
  }
  std::string text = "x,y,z\n";
  char buf[64];
  for (const Vec3& p : points) {
    for (int a = 0; a < 3; ++a) {
      // to_chars without a precision gives the shortest text that reads back bit-identically.
      const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), p[a]);
      VOXROAD_ASSERT(ec == std::errc(), "to_chars failed for a double");
      text.append(buf, end);
      text += a < 2 ? ',' : '\n';
    }
  }
  detail::writeFileAtomically(path, "path CSV", text.data(), text.size());
}

}  // namespace voxroad
