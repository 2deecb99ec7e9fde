#include "voxroad/export/common.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "export/slice_layout.hpp"
#include "voxroad/error.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {
namespace {

// Golden-ratio conjugate: consecutive multiples are spread evenly over the hue circle.
constexpr double kGoldenHueStep = 0.6180339887498949;
constexpr double kFirstHue = 0.08;

Rgb hsvToRgb(double hue, double saturation, double value) {
  const double h6 = hue * 6.0;
  const int sector = static_cast<int>(h6) % 6;
  const double f = h6 - std::floor(h6);
  const double p = value * (1.0 - saturation);
  const double q = value * (1.0 - saturation * f);
  const double t = value * (1.0 - saturation * (1.0 - f));
  double r = 0.0, g = 0.0, b = 0.0;
  switch (sector) {
    case 0:
      r = value, g = t, b = p;
      break;
    case 1:
      r = q, g = value, b = p;
      break;
    case 2:
      r = p, g = value, b = t;
      break;
    case 3:
      r = p, g = q, b = value;
      break;
    case 4:
      r = t, g = p, b = value;
      break;
    default:
      r = value, g = p, b = q;
      break;
  }
  const auto byte = [](double c) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0, 1.0) * 255.0));
  };
  return {byte(r), byte(g), byte(b)};
}

}  // namespace

Rgb regionColour(int region) {
  const auto id = static_cast<std::uint64_t>(std::max(region, 0));
  // The fractional part of id * step, computed from an exact product of integers modulo a
  // large power of two so that the result does not drift for large ids.
  constexpr std::uint64_t kScale = std::uint64_t{1} << 32;
  const auto step = static_cast<std::uint64_t>(kGoldenHueStep * static_cast<double>(kScale));
  const std::uint64_t turns = (id * step) % kScale;
  double hue = kFirstHue + static_cast<double>(turns) / static_cast<double>(kScale);
  if (hue >= 1.0) hue -= 1.0;
  const bool even = id % 2 == 0;
  return hsvToRgb(hue, even ? 0.65 : 0.5, even ? 0.9 : 0.75);
}

std::string hexColour(const Rgb& colour) {
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", colour.r, colour.g, colour.b);
  return text;
}

std::string regionName(std::size_t region, std::size_t region_count) {
  std::size_t digits = 1;
  for (std::size_t n = region_count > 0 ? region_count - 1 : 0; n >= 10; n /= 10)
    ++digits;
  digits = std::max<std::size_t>(digits, 5);
  std::string id = std::to_string(region);
  if (id.size() < digits) id.insert(0, digits - id.size(), '0');
  return "region_" + id;
}

namespace {

// True if the segment a -> b meets the polytope (rows relaxed by tol_m): the segment clipped
// against every row keeps a parameter.
bool segmentMeets(const HPolytope& polytope, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  double tol_m) {
  const Eigen::Vector3d d = b - a;
  double lo = 0.0;
  double hi = 1.0;
  for (int i = 0; i < polytope.rows(); ++i) {
    const Eigen::Vector3d n = polytope.A().row(i).transpose();
    const double slack = polytope.b()[i] + tol_m - n.dot(a);
    const double rate = n.dot(d);
    if (rate == 0.0) {
      if (slack < 0.0) return false;
    } else if (rate > 0.0) {
      hi = std::min(hi, slack / rate);
    } else {
      lo = std::max(lo, slack / rate);
    }
    if (lo > hi) return false;
  }
  return true;
}

}  // namespace

std::vector<int> regionsAlongPath(const Roadmap& roadmap,
                                  const std::vector<Eigen::Vector3d>& path_m, double tol_m) {
  std::vector<int> out;
  // The segments; a path of one point is one segment of length 0.
  const std::size_t segments = path_m.size() > 1 ? path_m.size() - 1 : path_m.size();
  for (std::size_t r = 0; r < roadmap.regions().size(); ++r) {
    const HPolytope& polytope = roadmap.regions()[r].polytope;
    for (std::size_t k = 0; k < segments; ++k) {
      const Eigen::Vector3d& a = path_m[k];
      const Eigen::Vector3d& b = path_m[std::min(k + 1, path_m.size() - 1)];
      if (segmentMeets(polytope, a, b, tol_m)) {
        out.push_back(static_cast<int>(r));
        break;
      }
    }
  }
  return out;
}

std::string formatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::array<char, 40> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  std::string text(buffer.data(), result.ptr);
  const std::size_t exponent = text.find('e');
  const std::size_t mantissa_end = exponent == std::string::npos ? text.size() : exponent;
  if (text.find('.') == std::string::npos) text.insert(mantissa_end, ".0");
  return text;
}

namespace detail {

double niceLength(double target) {
  const double decade = std::pow(10.0, std::floor(std::log10(target)));
  for (double f : {5.0, 2.0, 1.0}) {
    if (f * decade <= target) return f * decade;
  }
  return decade;
}

std::vector<char> regionsToDraw(const Roadmap& roadmap, const std::string& format,
                                const std::vector<Eigen::Vector3d>& path_m,
                                bool path_regions_only) {
  if (!path_regions_only) return std::vector<char>(roadmap.regions().size(), 1);
  if (path_m.empty()) throwInputError(format, " path_regions_only is set without a path");
  std::vector<char> draw(roadmap.regions().size(), 0);
  for (const int r : regionsAlongPath(roadmap, path_m))
    draw[static_cast<std::size_t>(r)] = 1;
  return draw;
}

SliceLayout sliceLayout(const Roadmap& roadmap, const std::string& format,
                        std::optional<double> z_m, double fill_opacity, double width_px,
                        const std::vector<Eigen::Vector3d>& path_m) {
  const MapInfo& map = roadmap.map();
  const double res = map.frame.resolutionM();
  SliceLayout s;
  s.lo_m = map.frame.cornerM();
  s.hi_m = map.frame.cornerM() + res * map.frame.dims().cast<double>();
  if (map.frame.voxelCount() == 0) throwInputError(format, ": the roadmap's map has no voxels");
  s.z_m = z_m.value_or(0.5 * (s.lo_m.z() + s.hi_m.z()));
  if (!(s.z_m >= s.lo_m.z() && s.z_m <= s.hi_m.z())) {
    throwInputError(format, " height z_m = ", s.z_m, " is outside the map's z range [", s.lo_m.z(),
                    ", ", s.hi_m.z(), "]");
  }
  if (!(fill_opacity >= 0.0 && fill_opacity <= 1.0))
    throwInputError(format, " fill_opacity = ", fill_opacity, " is outside [0, 1]");
  if (!(width_px > 0.0 && std::isfinite(width_px)))
    throwInputError(format, " width_px = ", width_px, " must be positive");
  for (const Eigen::Vector3d& p : path_m) {
    if (!p.allFinite()) throwInputError(format, " path point (", p.transpose(), ") is not finite");
  }
  s.layer = std::clamp(static_cast<int>(std::floor((s.z_m - s.lo_m.z()) / res)), 0,
                       std::max(map.frame.dims().z() - 1, 0));
  const double map_w = s.hi_m.x() - s.lo_m.x();
  const double map_h = s.hi_m.y() - s.lo_m.y();
  s.margin_m = 0.04 * std::max(map_w, map_h);
  s.left_m = s.lo_m.x() - s.margin_m;
  s.top_m = s.hi_m.y() + s.margin_m;
  s.width_m = map_w + 2.0 * s.margin_m;
  s.height_m = map_h + s.margin_m + 2.5 * s.margin_m;
  s.line_m = 0.06 * s.margin_m;
  s.bar_m = niceLength(0.25 * map_w);
  s.bar_y_m = s.lo_m.y() - 1.2 * s.margin_m;
  return s;
}

std::vector<VoxelRun> occupiedRuns(const Roadmap& roadmap, int layer) {
  std::vector<VoxelRun> runs;
  const int nx = roadmap.frame().dims().x(), ny = roadmap.frame().dims().y();
  if (roadmap.frame().voxelCount() == 0) return runs;
  for (int y = 0; y < ny; ++y) {
    const std::size_t row = static_cast<std::size_t>(nx) *
                            (static_cast<std::size_t>(y) +
                             static_cast<std::size_t>(ny) * static_cast<std::size_t>(layer));
    for (int x = 0; x < nx;) {
      if (!roadmap.isOccupied(row + static_cast<std::size_t>(x))) {
        ++x;
        continue;
      }
      int end = x + 1;
      while (end < nx && roadmap.isOccupied(row + static_cast<std::size_t>(end)))
        ++end;
      runs.push_back({x, y, end - x});
      x = end;
    }
  }
  return runs;
}

}  // namespace detail
}  // namespace voxroad
