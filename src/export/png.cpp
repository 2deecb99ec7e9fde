#include "voxroad/export/png.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "export/slice_layout.hpp"
#include "voxroad/error.hpp"
#include "voxroad/export/common.hpp"
#include "voxroad/export/svg.hpp"
#include "voxroad/io/png_writer.hpp"

namespace voxroad {
namespace {

using Point2 = Eigen::Vector2d;

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kGrey{128, 128, 128};
/// The path's start and goal discs: radius (pixels) and sides of the polygon drawn.
constexpr double kMarkerRadiusPx = 4.0;
constexpr int kMarkerSides = 16;

/// An opaque RGBA image; shapes are given in pixel coordinates (x right, y down, pixel (i, j)
/// covering [i, i + 1) x [j, j + 1)) and paint the pixels whose centres they contain.
class Canvas {
 public:
  Canvas(int width, int height, Rgb background)
      : width_(width), height_(height), rgba_(4 * std::size_t(width) * std::size_t(height)) {
    for (std::size_t p = 0; p < rgba_.size(); p += 4) {
      rgba_[p] = background.r;
      rgba_[p + 1] = background.g;
      rgba_[p + 2] = background.b;
      rgba_[p + 3] = 255;
    }
  }

  const std::vector<std::uint8_t>& rgba() const { return rgba_; }

  /// Paints the inside of a polygon (even-odd rule, so any simple polygon) with `colour` at
  /// `alpha` over what is there; each pixel at most once.
  void fillPolygon(const std::vector<Point2>& poly, Rgb colour, double alpha = 1.0) {
    if (poly.size() < 3) return;
    double y_lo = poly.front().y(), y_hi = y_lo;
    for (const Point2& p : poly) {
      y_lo = std::min(y_lo, p.y());
      y_hi = std::max(y_hi, p.y());
    }
    const int j0 = std::max(0, firstCentreAtOrAbove(y_lo));
    const int j1 = std::min(height_, firstCentreAtOrAbove(y_hi));
    std::vector<double> xs;
    for (int j = j0; j < j1; ++j) {
      const double yc = j + 0.5;
      xs.clear();
      for (std::size_t k = 0; k < poly.size(); ++k) {
        const Point2& a = poly[k];
        const Point2& b = poly[(k + 1) % poly.size()];
        // Half-open in y, so that a vertex on the scanline is counted once.
        if ((a.y() <= yc && yc < b.y()) || (b.y() <= yc && yc < a.y()))
          xs.push_back(a.x() + (yc - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
      }
      std::sort(xs.begin(), xs.end());
      for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
        const int i0 = std::max(0, firstCentreAtOrAbove(xs[k]));
        const int i1 = std::min(width_, firstCentreAtOrAbove(xs[k + 1]));
        for (int i = i0; i < i1; ++i)
          blend(i, j, colour, alpha);
      }
    }
  }

  /// Paints a segment of the given width (pixels) in `colour`; `square_cap` extends it by half
  /// the width at both ends (so that the segments of a polyline join without gaps).
  void strokeSegment(const Point2& a, const Point2& b, double width, Rgb colour,
                     bool square_cap = true) {
    const double half = 0.5 * width;
    const Point2 d = b - a;
    const double length = d.norm();
    if (!(length > 1e-9)) {
      if (square_cap) {
        fillPolygon({a + Point2(-half, -half), a + Point2(half, -half), a + Point2(half, half),
                     a + Point2(-half, half)},
                    colour);
      }
      return;
    }
    const Point2 u = d * (half / length);
    const Point2 n(-u.y(), u.x());
    const Point2 p = square_cap ? a - u : a;
    const Point2 q = square_cap ? b + u : b;
    fillPolygon({p + n, q + n, q - n, p - n}, colour);
  }

  /// Paints the outline of a closed polygon.
  void strokeClosed(const std::vector<Point2>& poly, double width, Rgb colour) {
    for (std::size_t k = 0; k < poly.size(); ++k)
      strokeSegment(poly[k], poly[(k + 1) % poly.size()], width, colour);
  }

 private:
  // Index of the first pixel whose centre (index + 0.5) is at or after coordinate t, clamped
  // to a range that fits an int.
  static int firstCentreAtOrAbove(double t) {
    return static_cast<int>(std::clamp(std::ceil(t - 0.5), -1.0, 1.0 + kPngMaxSidePx));
  }

  void blend(int i, int j, Rgb c, double alpha) {
    std::uint8_t* px = &rgba_[4 * (std::size_t(j) * std::size_t(width_) + std::size_t(i))];
    const auto mix = [alpha](std::uint8_t under, std::uint8_t over) {
      return static_cast<std::uint8_t>(std::lround((1.0 - alpha) * under + alpha * over));
    };
    px[0] = mix(px[0], c.r);
    px[1] = mix(px[1], c.g);
    px[2] = mix(px[2], c.b);
  }

  int width_;
  int height_;
  std::vector<std::uint8_t> rgba_;
};

/// A 5 x 7 pixel glyph: 7 rows top to bottom, bit 4 = leftmost column.
struct Glyph {
  char c;
  std::array<std::uint8_t, 7> rows;
};

// The characters of a scale bar label (a number as written by std::ostream, a space and "m").
constexpr Glyph kGlyphs[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
    {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}},
    {'e', {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E}},
    {'m', {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11}},
};

/// Draws `text` with its left end at x and its baseline at y (pixels), each glyph pixel a
/// dot x dot square; characters without a glyph are left blank.
void drawText(Canvas& canvas, const std::string& text, double x, double y, int dot, Rgb colour) {
  for (const char c : text) {
    for (const Glyph& g : kGlyphs) {
      if (g.c != c) continue;
      for (int row = 0; row < 7; ++row) {
        for (int col = 0; col < 5; ++col) {
          if (!((g.rows[row] >> (4 - col)) & 1U)) continue;
          const double x0 = x + dot * col, y0 = y - dot * (7 - row);
          canvas.fillPolygon({{x0, y0}, {x0 + dot, y0}, {x0 + dot, y0 + dot}, {x0, y0 + dot}},
                             colour);
        }
      }
    }
    x += 6.0 * dot;
  }
}

Rgb darker(Rgb c) {
  const auto scale = [](std::uint8_t v) { return static_cast<std::uint8_t>(v * 3 / 5); };
  return {scale(c.r), scale(c.g), scale(c.b)};
}

}  // namespace

void writePng(const Roadmap& roadmap, const std::string& path, const PngOptions& options) {
  const detail::SliceLayout layout =
      detail::sliceLayout(roadmap, "png", options.z_m, options.fill_opacity,
                          static_cast<double>(options.width_px), options.path_m);
  const double scale = options.width_px / layout.width_m;  // pixels per metre
  const double height_px = std::max(1.0, std::round(layout.height_m * scale));
  if (options.width_px > kPngMaxSidePx || height_px > kPngMaxSidePx) {
    throwInputError("png width_px = ", options.width_px, " gives a ", options.width_px, " x ",
                    height_px, " px image; at most ", kPngMaxSidePx, " px a side");
  }
  const auto toPx = [&](double x_m, double y_m) {
    return Point2((x_m - layout.left_m) * scale, (layout.top_m - y_m) * scale);
  };
  const auto rectPx = [&](double x0_m, double y0_m, double x1_m, double y1_m) {
    return std::vector<Point2>{toPx(x0_m, y0_m), toPx(x1_m, y0_m), toPx(x1_m, y1_m),
                               toPx(x0_m, y1_m)};
  };
  const Eigen::Vector3d& lo = layout.lo_m;
  const Eigen::Vector3d& hi = layout.hi_m;
  const double res = roadmap.frame().resolutionM();

  Canvas canvas(options.width_px, static_cast<int>(height_px), kWhite);
  canvas.strokeClosed(rectPx(lo.x(), lo.y(), hi.x(), hi.y()), 1.0, kBlack);

  for (const detail::VoxelRun& run : detail::occupiedRuns(roadmap, layout.layer)) {
    canvas.fillPolygon(rectPx(lo.x() + res * run.x, lo.y() + res * run.y,
                              lo.x() + res * (run.x + run.length), lo.y() + res * (run.y + 1)),
                       kGrey);
  }

  const std::vector<char> draw =
      detail::regionsToDraw(roadmap, "png", options.path_m, options.path_regions_only);
  for (std::size_t r = 0; r < roadmap.regions().size(); ++r) {
    if (!draw[r]) continue;
    std::vector<Point2> poly = sliceAtHeight(roadmap.regions()[r].polytope, layout.z_m);
    if (poly.empty()) continue;
    for (Point2& p : poly)
      p = toPx(p.x(), p.y());
    const Rgb colour = regionColour(static_cast<int>(r));
    canvas.fillPolygon(poly, colour, options.fill_opacity);
    canvas.strokeClosed(poly, 1.0, darker(colour));
  }

  for (std::size_t k = 0; k + 1 < options.path_m.size(); ++k) {
    canvas.strokeSegment(toPx(options.path_m[k].x(), options.path_m[k].y()),
                         toPx(options.path_m[k + 1].x(), options.path_m[k + 1].y()), 2.0, kBlack);
  }
  if (options.path_m.size() == 1) {
    const Point2 p = toPx(options.path_m[0].x(), options.path_m[0].y());
    canvas.strokeSegment(p, p, 2.0, kBlack);
  }
  if (!options.path_m.empty()) {
    const auto disc = [&](const Eigen::Vector3d& centre, Rgb colour) {
      const Point2 c = toPx(centre.x(), centre.y());
      std::vector<Point2> poly;
      for (int k = 0; k < kMarkerSides; ++k) {
        const double a = 2.0 * M_PI * k / kMarkerSides;
        poly.push_back(c + kMarkerRadiusPx * Point2(std::cos(a), std::sin(a)));
      }
      canvas.fillPolygon(poly, colour);
    };
    disc(options.path_m.front(), detail::kStartColour);
    disc(options.path_m.back(), detail::kGoalColour);
  }

  // Scale bar: as in the svg, 3 line widths thick (at least 2 px), labelled to its right with
  // a glyph height (7 dots) of about 0.7 margins.
  const double margin_px = layout.margin_m * scale;
  canvas.strokeSegment(toPx(lo.x(), layout.bar_y_m), toPx(lo.x() + layout.bar_m, layout.bar_y_m),
                       std::max(2.0, std::round(3.0 * layout.line_m * scale)), kBlack, false);
  std::ostringstream label;
  label << layout.bar_m << " m";
  const Point2 text_at =
      toPx(lo.x() + layout.bar_m + 0.5 * layout.margin_m, layout.bar_y_m - 0.35 * layout.margin_m);
  drawText(canvas, label.str(), text_at.x(), text_at.y(),
           std::max(1, static_cast<int>(std::lround(0.1 * margin_px))), kBlack);

  writePngRgba(path, options.width_px, static_cast<int>(height_px), canvas.rgba());
}

}  // namespace voxroad
