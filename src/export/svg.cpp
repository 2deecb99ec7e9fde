#include "voxroad/export/svg.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "export/slice_layout.hpp"
#include "output_file.hpp"
#include "voxroad/error.hpp"
#include "voxroad/export/common.hpp"

namespace voxroad {
namespace {

using Point2 = Eigen::Vector2d;

// Clips convex polygon `poly` to {p : n . p <= c}.
std::vector<Point2> clip(const std::vector<Point2>& poly, const Point2& n, double c) {
  std::vector<Point2> out;
  out.reserve(poly.size() + 1);
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point2& p = poly[i];
    const Point2& q = poly[(i + 1) % poly.size()];
    const double dp = n.dot(p) - c;
    const double dq = n.dot(q) - c;
    if (dp <= 0.0) out.push_back(p);
    if ((dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0)) {
      const double t = dp / (dp - dq);
      out.push_back(p + t * (q - p));
    }
  }
  return out;
}

// Removes points within tol of their predecessor and points within tol of the line through
// their neighbours.
std::vector<Point2> simplify(std::vector<Point2> poly, double tol) {
  bool changed = true;
  while (changed && poly.size() >= 3) {
    changed = false;
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Point2& prev = poly[(k + poly.size() - 1) % poly.size()];
      const Point2& cur = poly[k];
      const Point2& next = poly[(k + 1) % poly.size()];
      const Point2 chord = next - prev;
      const double chord_m = chord.norm();
      const Point2 d = cur - prev;
      const double offset_m =
          chord_m > 0.0 ? std::abs(chord.x() * d.y() - chord.y() * d.x()) / chord_m : d.norm();
      if ((cur - prev).norm() <= tol || offset_m <= tol) {
        poly.erase(poly.begin() + static_cast<std::ptrdiff_t>(k));
        changed = true;
        break;
      }
    }
  }
  if (poly.size() < 3) poly.clear();
  return poly;
}

std::string svgPoint(const Point2& p) {
  return formatNumber(p.x()) + ',' + formatNumber(-p.y());
}

}  // namespace

std::vector<Point2> sliceAtHeight(const HPolytope& polytope, double z_m, double tol) {
  const std::vector<Eigen::Vector3d> verts = polytope.vertices();
  if (verts.empty()) return {};
  Eigen::Vector3d lo = verts.front(), hi = verts.front();
  for (const Eigen::Vector3d& v : verts) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  if (z_m < lo.z() - tol || z_m > hi.z() + tol) return {};
  const double margin = 1.0 + (hi - lo).maxCoeff();
  std::vector<Point2> poly = {{lo.x() - margin, lo.y() - margin},
                              {hi.x() + margin, lo.y() - margin},
                              {hi.x() + margin, hi.y() + margin},
                              {lo.x() - margin, hi.y() + margin}};
  for (int r = 0; r < polytope.rows() && !poly.empty(); ++r) {
    const Point2 n(polytope.A()(r, 0), polytope.A()(r, 1));
    const double c = polytope.b()[r] - polytope.A()(r, 2) * z_m;
    if (n.norm() <= tol) {
      if (c < -tol) return {};
      continue;
    }
    poly = clip(poly, n, c);
  }
  return simplify(std::move(poly), tol);
}

void writeSvg(const Roadmap& roadmap, const std::string& path, const SvgOptions& options) {
  const detail::SliceLayout layout = detail::sliceLayout(
      roadmap, "svg", options.z_m, options.fill_opacity, options.width_px, options.path_m);
  const MapInfo& map = roadmap.map();
  const double res = map.frame.resolutionM();
  const Eigen::Vector3d& lo = layout.lo_m;
  const Eigen::Vector3d& hi = layout.hi_m;
  const double z_m = layout.z_m;
  const double width_m = hi.x() - lo.x();
  const double height_m = hi.y() - lo.y();
  const double margin_m = layout.margin_m;
  const double view_w = layout.width_m;
  const double view_h = layout.height_m;
  const double line_m = layout.line_m;

  detail::OutputFile file(path);
  std::ostream& out = file.stream();
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"" << formatNumber(lo.x() - margin_m)
      << ' ' << formatNumber(-hi.y() - margin_m) << ' ' << formatNumber(view_w) << ' '
      << formatNumber(view_h) << "\" width=\"" << formatNumber(options.width_px) << "\" height=\""
      << formatNumber(options.width_px * view_h / view_w) << "\">\n"
      << "<title>voxroad slice at z = " << formatNumber(z_m) << " m (" << roadmap.regions().size()
      << " regions; x right, y up, metres)</title>\n"
      << "<rect id=\"background\" x=\"" << formatNumber(lo.x() - margin_m) << "\" y=\""
      << formatNumber(-hi.y() - margin_m) << "\" width=\"" << formatNumber(view_w) << "\" height=\""
      << formatNumber(view_h) << "\" fill=\"white\"/>\n"
      << "<rect id=\"map\" x=\"" << formatNumber(lo.x()) << "\" y=\"" << formatNumber(-hi.y())
      << "\" width=\"" << formatNumber(width_m) << "\" height=\"" << formatNumber(height_m)
      << "\" fill=\"none\" stroke=\"black\" stroke-width=\"" << formatNumber(line_m) << "\"/>\n";

  // Occupied voxels of the layer, merged into runs along x.
  out << "<g id=\"occupied\" fill=\"#808080\" stroke=\"none\">\n";
  for (const detail::VoxelRun& run : detail::occupiedRuns(roadmap, layout.layer)) {
    out << "<rect x=\"" << formatNumber(lo.x() + res * run.x) << "\" y=\""
        << formatNumber(-(lo.y() + res * (run.y + 1))) << "\" width=\""
        << formatNumber(res * run.length) << "\" height=\"" << formatNumber(res) << "\"/>\n";
  }
  out << "</g>\n";

  out << "<g id=\"regions\" fill-opacity=\"" << formatNumber(options.fill_opacity)
      << "\" stroke-width=\"" << formatNumber(line_m) << "\" stroke-linejoin=\"round\">\n";
  const std::size_t n = roadmap.regions().size();
  const std::vector<char> draw =
      detail::regionsToDraw(roadmap, "svg", options.path_m, options.path_regions_only);
  for (std::size_t r = 0; r < n; ++r) {
    if (!draw[r]) continue;
    const std::vector<Point2> poly = sliceAtHeight(roadmap.regions()[r].polytope, z_m);
    if (poly.empty()) continue;
    const std::string colour = hexColour(regionColour(static_cast<int>(r)));
    out << "<polygon id=\"" << regionName(r, n) << "\" fill=\"" << colour << "\" stroke=\""
        << colour << "\" points=\"";
    for (std::size_t k = 0; k < poly.size(); ++k)
      out << (k > 0 ? " " : "") << svgPoint(poly[k]);
    out << "\"/>\n";
  }
  out << "</g>\n";

  if (!options.path_m.empty()) {
    out << "<polyline id=\"path\" fill=\"none\" stroke=\"black\" stroke-width=\""
        << formatNumber(2.0 * line_m) << "\" stroke-linejoin=\"round\" points=\"";
    for (std::size_t k = 0; k < options.path_m.size(); ++k)
      out << (k > 0 ? " " : "") << svgPoint(options.path_m[k].head<2>());
    out << "\"/>\n";
    const std::pair<const char*, const Eigen::Vector3d*> ends[] = {
        {"start", &options.path_m.front()}, {"goal", &options.path_m.back()}};
    for (const auto& [name, point] : ends) {
      const Point2 c = point->head<2>();
      out << "<circle id=\"" << name << "\" cx=\"" << formatNumber(c.x()) << "\" cy=\""
          << formatNumber(-c.y()) << "\" r=\"" << formatNumber(4.0 * line_m) << "\" fill=\""
          << hexColour(name[0] == 's' ? detail::kStartColour : detail::kGoalColour) << "\"/>\n";
    }
  }

  const double bar_m = layout.bar_m;
  const double bar_y = -layout.bar_y_m;
  out << "<g id=\"scale_bar\">\n<line x1=\"" << formatNumber(lo.x()) << "\" y1=\""
      << formatNumber(bar_y) << "\" x2=\"" << formatNumber(lo.x() + bar_m) << "\" y2=\""
      << formatNumber(bar_y) << "\" stroke=\"black\" stroke-width=\"" << formatNumber(3.0 * line_m)
      << "\"/>\n<text x=\"" << formatNumber(lo.x() + bar_m + 0.5 * margin_m) << "\" y=\""
      << formatNumber(bar_y + 0.35 * margin_m) << "\" font-family=\"sans-serif\" font-size=\""
      << formatNumber(margin_m) << "\">" << bar_m << " m</text>\n</g>\n</svg>\n";
  file.close();
}

}  // namespace voxroad
