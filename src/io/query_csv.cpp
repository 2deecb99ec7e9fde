#include "voxroad/io/query_csv.hpp"

#include <cerrno>
#include <cmath>
#include <fstream>
#include <string_view>

#include "file_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

using io_detail::trim;

constexpr const char* kHeader3 = "start_x,start_y,start_z,goal_x,goal_y,goal_z";
constexpr const char* kHeader2 = "start_x,start_y,goal_x,goal_y";

}  // namespace

QueryCsv readQueryCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throwFileError(path, errno != 0 ? errno : ENOENT, "query CSV '", path,
                   "': cannot open the file for reading");
  }
  const auto skipped = [](std::string_view l) { return l.empty() || l.front() == '#'; };
  std::string line;
  std::size_t line_no = 0;
  const std::string header = io_detail::readCsvHeader(in, line_no, true);
  QueryCsv out;
  if (header == kHeader3) {
    out.dimensions = 3;
  } else if (header == kHeader2) {
    out.dimensions = 2;
  } else {
    throwInputError("query CSV '", path, "' line ", line_no == 0 ? 1 : line_no,
                    ": expected the header '", kHeader3, "' (or '", kHeader2,
                    "' for a 2D roadmap), got '", header, "'");
  }
  const int fields = 2 * out.dimensions;
  while (std::getline(in, line)) {
    ++line_no;
    std::string_view l = trim(line);
    if (skipped(l)) continue;
    double v[6] = {};
    for (int f = 0; f < fields; ++f) {
      const std::size_t comma = l.find(',');
      const bool last = f + 1 == fields;
      if (last != (comma == std::string_view::npos)) {
        throwInputError("query CSV '", path, "' line ", line_no, ": expected ", fields,
                        " comma-separated numbers, got '", trim(line), "'");
      }
      const std::string_view field = trim(l.substr(0, comma));
      const std::optional<double> number = io_detail::parseNumber<double>(field);
      if (!number || !std::isfinite(*number)) {
        throwInputError("query CSV '", path, "' line ", line_no, ": field ", f + 1, " '", field,
                        "' is not a finite number");
      }
      v[f] = *number;
      if (!last) l.remove_prefix(comma + 1);
    }
    if (out.dimensions == 3) {
      out.starts.emplace_back(v[0], v[1], v[2]);
      out.goals.emplace_back(v[3], v[4], v[5]);
    } else {
      out.starts.emplace_back(v[0], v[1], 0.0);
      out.goals.emplace_back(v[2], v[3], 0.0);
    }
    out.lines.push_back(line_no);
  }
  if (in.bad()) throwInputError("query CSV '", path, "': reading failed");
  if (out.starts.empty()) {
    throwInputError("query CSV '", path, "' line ", line_no + 1, ": no query after the header");
  }
  return out;
}

}  // namespace voxroad
