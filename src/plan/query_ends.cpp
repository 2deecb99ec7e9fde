#include "plan/query_ends.hpp"

#include <algorithm>

namespace voxroad {

Vec3 entryPoint(const HPolytope& poly, const Vec3& p, const Vec3& c) {
  const Vec3 d = c - p;
  double lo = 0.0;
  for (int i = 0; i < poly.rows(); ++i) {
    const Vec3 n = poly.A().row(i).transpose();
    const double nd = n.dot(d);
    if (nd < 0.0) lo = std::max(lo, (poly.b()[i] - n.dot(p)) / nd);
  }
  const Vec3 x = p + std::min(1.0, lo + 1e-6) * d;
  return poly.contains(x) ? x : c;
}

bool endsShareComponent(const Roadmap& roadmap, const QueryEnd& start, const QueryEnd& goal) {
  std::vector<char> goal_component(static_cast<std::size_t>(roadmap.componentCount()), 0);
  for (const int r : goal.regions)
    goal_component[static_cast<std::size_t>(roadmap.componentOf(r))] = 1;
  bool shared = false;
  for (const int r : start.regions)
    shared |= goal_component[static_cast<std::size_t>(roadmap.componentOf(r))] != 0;
  return shared;
}

}  // namespace voxroad
