#include "voxroad/io/movingai.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string_view>

#include "file_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

using io_detail::excerpt;
using io_detail::readWholeFile;

constexpr std::uint64_t kMaxVoxels = std::numeric_limits<std::int32_t>::max();

bool isBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/// Splits a buffer into lines and each line into whitespace-separated tokens, without copies.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}

  /// Advances to the next line; false at the end of the text.
  bool next() {
    if (pos_ >= text_.size()) return false;
    ++line_no_;
    const std::size_t nl = text_.find('\n', pos_);
    const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
    line_ = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    cursor_ = 0;
    return true;
  }

  int lineNo() const { return line_no_; }
  std::string_view line() const { return line_; }

  /// The next token of the current line, or an empty view at its end.
  std::string_view token() {
    while (cursor_ < line_.size() && isBlank(line_[cursor_])) {
      ++cursor_;
    }
    const std::size_t begin = cursor_;
    while (cursor_ < line_.size() && !isBlank(line_[cursor_])) {
      ++cursor_;
    }
    return line_.substr(begin, cursor_ - begin);
  }

  /// True if the current line holds no more tokens.
  bool atLineEnd() {
    while (cursor_ < line_.size() && isBlank(line_[cursor_])) {
      ++cursor_;
    }
    return cursor_ == line_.size();
  }

  /// True if the whole current line is blank.
  bool blankLine() const {
    return std::all_of(line_.begin(), line_.end(), [](char c) { return isBlank(c); });
  }

 private:
  std::string_view text_;
  std::string_view line_;
  std::size_t pos_ = 0;
  std::size_t cursor_ = 0;
  int line_no_ = 0;
};

template <typename T>
bool parseNumber(std::string_view s, T& value) {
  const std::optional<T> v = io_detail::parseNumber<T>(s);
  if (v) value = *v;
  return v.has_value();
}

/// Throws InputError "MovingAI map '<path>': line <n>: <details>".
template <typename... Args>
[[noreturn]] void failMap(const std::string& path, int line, const Args&... details) {
  throwInputError("MovingAI map '", path, "': line ", line, ": ", details...);
}

/// Throws InputError "MovingAI scenario '<path>': line <n>: <details>".
template <typename... Args>
[[noreturn]] void failScen(const std::string& path, int line, const Args&... details) {
  throwInputError("MovingAI scenario '", path, "': line ", line, ": ", details...);
}

}  // namespace

void MovingAiOptions::validate() const {
  if (!std::isfinite(resolution_m) || resolution_m <= 0.0) {
    throwInputError("MovingAiOptions: resolution_m must be positive and finite, got ",
                    resolution_m);
  }
  if (margin_voxels < -1) {
    throwInputError("MovingAiOptions: margin_voxels must be -1 (no crop) or >= 0, got ",
                    margin_voxels);
  }
  if (max_voxels == 0) throwInputError("MovingAiOptions: max_voxels must be positive");
}

OccupancyGrid readMovingAiMap(const std::string& path, const MovingAiOptions& options) {
  options.validate();
  const std::string text = readWholeFile(path, "MovingAI map");
  LineReader in(text);
  if (!in.next()) failMap(path, 1, "empty file; expected the header 'voxel X Y Z'");
  std::array<int, 3> dims{};
  if (in.token() != "voxel") {
    failMap(path, 1, "expected the header 'voxel X Y Z', got '", excerpt(in.line()), "'");
  }
  for (int a = 0; a < 3; ++a) {
    const std::string_view t = in.token();
    if (!parseNumber(t, dims[a]) || dims[a] <= 0) {
      failMap(path, 1, "size ", a + 1, " of 'voxel X Y Z' must be a positive integer, got '",
              excerpt(t), "'");
    }
  }
  if (!in.atLineEnd()) {
    failMap(path, 1, "extra text after 'voxel X Y Z': '", excerpt(in.line()), "'");
  }

  std::vector<std::array<int, 3>> blocked;
  blocked.reserve(text.size() / 9);
  std::array<int, 3> lo = dims;
  std::array<int, 3> hi{-1, -1, -1};
  while (in.next()) {
    if (in.blankLine()) continue;
    std::array<int, 3> v{};
    for (int a = 0; a < 3; ++a) {
      const std::string_view t = in.token();
      if (t.empty()) {
        failMap(path, in.lineNo(), "expected 'x y z' of a blocked voxel, got '", excerpt(in.line()),
                "'");
      }
      if (!parseNumber(t, v[a])) {
        failMap(path, in.lineNo(), "coordinate ", a + 1, " '", excerpt(t), "' is not an integer");
      }
      if (v[a] < 0 || v[a] >= dims[a]) {
        failMap(path, in.lineNo(), "voxel (", excerpt(in.line()),
                ") is outside the map: ", "coordinate ", a + 1, " must be in 0..", dims[a] - 1);
      }
    }
    if (!in.atLineEnd()) {
      failMap(path, in.lineNo(), "expected exactly 'x y z', got '", excerpt(in.line()), "'");
    }
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], v[a]);
      hi[a] = std::max(hi[a], v[a]);
    }
    blocked.push_back(v);
  }

  std::array<int, 3> first{0, 0, 0};  // first kept voxel of the file's map
  std::array<int, 3> size = dims;
  if (options.margin_voxels >= 0 && !blocked.empty()) {
    for (int a = 0; a < 3; ++a) {
      const long long m = options.margin_voxels;
      first[a] = static_cast<int>(std::max<long long>(0, lo[a] - m));
      const int last = static_cast<int>(std::min<long long>(dims[a] - 1, hi[a] + m));
      size[a] = last - first[a] + 1;
    }
  }
  const std::uint64_t total =
      std::uint64_t(size[0]) * std::uint64_t(size[1]) * std::uint64_t(size[2]);
  if (total > kMaxVoxels) {
    throwInputError("MovingAI map '", path, "': ", size[0], " x ", size[1], " x ", size[2],
                    " voxels exceed the supported maximum of 2^31 - 1");
  }
  if (total > options.max_voxels) {
    const std::string blocked_box =
        blocked.empty() ? std::string("no voxel is blocked")
                        : detail::concat("the blocked voxels span (", lo[0], ", ", lo[1], ", ",
                                         lo[2], ") - (", hi[0], ", ", hi[1], ", ", hi[2], ")");
    throwInputError("MovingAI map '", path, "': ", size[0], " x ", size[1], " x ", size[2], " = ",
                    total, " voxels, more than the limit of ", options.max_voxels,
                    " (MovingAiOptions::max_voxels, --max-voxels); ", blocked_box,
                    options.margin_voxels < 0 ? ": --crop-margin 5 crops to them" : "");
  }
  const double res = options.resolution_m;
  OccupancyGrid grid(size[0], size[1], size[2], res, res * Vec3(first[0], first[1], first[2]));
  std::vector<std::uint8_t>& cells = grid.cells();
  for (const std::array<int, 3>& v : blocked) {
    cells[grid.linearIndex(v[0] - first[0], v[1] - first[1], v[2] - first[2])] = kOccupied;
  }
  return grid;
}

std::vector<MovingAiProblem> readMovingAiScenarios(const std::string& path, std::string* map_name) {
  const std::string text = readWholeFile(path, "MovingAI scenario");
  LineReader in(text);
  if (!in.next()) failScen(path, 1, "empty file; expected 'version 1'");
  {
    const std::string_view key = in.token();
    const std::string_view version = in.token();
    double v = 0.0;
    if (key != "version" || !parseNumber(version, v) || !in.atLineEnd()) {
      failScen(path, 1, "expected 'version 1', got '", excerpt(in.line()), "'");
    }
    if (v != 1.0) {
      failScen(path, 1, "unsupported version '", excerpt(version), "'; voxroad reads version 1");
    }
  }
  if (!in.next() || in.blankLine()) failScen(path, 2, "expected the map's file name");
  const std::string_view name = in.token();
  if (!in.atLineEnd()) {
    failScen(path, 2, "expected the map's file name alone on the line, got '", excerpt(in.line()),
             "'");
  }
  if (map_name) *map_name = std::string(name);

  std::vector<MovingAiProblem> problems;
  problems.reserve(text.size() / 40);
  while (in.next()) {
    if (in.blankLine()) continue;
    MovingAiProblem p;
    for (int a = 0; a < 6; ++a) {
      const std::string_view t = in.token();
      int c = 0;
      if (t.empty()) {
        failScen(path, in.lineNo(), "expected 8 values 'sx sy sz gx gy gz optimal_length ",
                 "heuristic_ratio', got '", excerpt(in.line()), "'");
      }
      if (!parseNumber(t, c) || c < 0) {
        failScen(path, in.lineNo(), "value ", a + 1, " '", excerpt(t),
                 "' is not a non-negative integer voxel coordinate");
      }
      (a < 3 ? p.start : p.goal)[a % 3] = c;
    }
    for (int a = 0; a < 2; ++a) {
      const std::string_view t = in.token();
      double d = 0.0;
      if (t.empty()) {
        failScen(path, in.lineNo(), "expected 8 values 'sx sy sz gx gy gz optimal_length ",
                 "heuristic_ratio', got '", excerpt(in.line()), "'");
      }
      if (!parseNumber(t, d) || !std::isfinite(d) || d < 0.0) {
        failScen(path, in.lineNo(), a == 0 ? "optimal_length" : "heuristic_ratio", " '", excerpt(t),
                 "' is not a finite non-negative number");
      }
      (a == 0 ? p.optimal_length : p.heuristic_ratio) = d;
    }
    if (!in.atLineEnd()) {
      failScen(path, in.lineNo(), "more than 8 values in '", excerpt(in.line()), "'");
    }
    problems.push_back(p);
  }
  return problems;
}

}  // namespace voxroad
