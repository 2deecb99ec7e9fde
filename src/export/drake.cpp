#include "voxroad/export/drake.hpp"

#include <algorithm>
#include <optional>
#include <tuple>
#include <vector>

#include "output_file.hpp"
#include "voxroad/error.hpp"
#include "voxroad/export/common.hpp"

namespace voxroad {
namespace {

/// [x, y, z], or [x, y] for a 2D roadmap (dimension 2).
void writeVector(std::ostream& out, const Eigen::Vector3d& v, int dimension) {
  out << '[' << formatNumber(v.x()) << ", " << formatNumber(v.y());
  if (dimension == 3) out << ", " << formatNumber(v.z());
  out << ']';
}

/// The rows a region is written with: all of them, or for a 2D roadmap the vertical ones (its
/// regions are prisms over the layer, so the others are its bottom and top faces).
std::vector<int> rowsToWrite(const HPolytope& p, int dimension) {
  std::vector<int> rows;
  for (int r = 0; r < p.rows(); ++r) {
    if (dimension == 3 || isVerticalRow(p, r)) rows.push_back(r);
  }
  return rows;
}

/// The ids options.regions names (checked), or every id.
std::vector<std::size_t> regionsToWrite(const Roadmap& roadmap,
                                        const std::optional<std::vector<int>>& regions) {
  const std::size_t n = roadmap.regionCount();
  std::vector<std::size_t> ids;
  if (!regions) {
    ids.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      ids[i] = i;
    return ids;
  }
  ids.reserve(regions->size());
  for (const int id : *regions) {
    if (id < 0 || static_cast<std::size_t>(id) >= n) {
      throwInputError("DrakeOptions.regions: region ", id, " is not in the roadmap (", n,
                      " regions)");
    }
    if (!ids.empty() && static_cast<std::size_t>(id) <= ids.back()) {
      throwInputError("DrakeOptions.regions: must be ascending without repeats, got ", id,
                      " after ", ids.back());
    }
    ids.push_back(static_cast<std::size_t>(id));
  }
  return ids;
}

struct DirectedEdge {
  std::size_t from = 0;
  std::size_t to = 0;
  const RegionEdge* edge = nullptr;
};

}  // namespace

void writeDrake(const Roadmap& roadmap, const std::string& path, const DrakeOptions& options) {
  const std::vector<std::size_t> ids = regionsToWrite(roadmap, options.regions);
  detail::OutputFile file(path);
  std::ostream& out = file.stream();
  const std::size_t n = roadmap.regions().size();
  out << "# voxroad regions as Drake IrisRegions (name -> HPolyhedron {x : A x <= b}), world "
         "metres; "
      << ids.size() << " regions";
  if (options.regions) out << " of " << n;
  out << "\n";
  if (ids.empty()) out << "{}\n";
  const int dimension = roadmap.isPlanar() ? 2 : 3;
  for (const std::size_t i : ids) {
    const HPolytope& p = roadmap.regions()[i].polytope;
    const std::vector<int> rows = rowsToWrite(p, dimension);
    out << regionName(i, n) << ":\n  ambient_dimension: " << dimension << "\n  A:";
    if (rows.empty()) out << " []";
    out << '\n';
    for (const int r : rows) {
      out << "    - ";
      writeVector(out, p.A().row(r).transpose(), dimension);
      out << '\n';
    }
    out << "  b: [";
    for (std::size_t k = 0; k < rows.size(); ++k)
      out << (k > 0 ? ", " : "") << formatNumber(p.b()[rows[k]]);
    out << "]\n";
  }
  // The edges file first: if it fails, the YAML is not replaced either.
  if (!options.edges_path.empty()) {
    writeRegionEdgesJson(roadmap, options.edges_path,
                         options.regions ? &*options.regions : nullptr);
  }
  file.close();
}

void writeRegionEdgesJson(const Roadmap& roadmap, const std::string& path,
                          const std::vector<int>* regions) {
  const std::vector<std::size_t> ids =
      regionsToWrite(roadmap, regions ? std::optional(*regions) : std::nullopt);
  // Position of each written region in the list (kNone: not written).
  constexpr std::size_t kNone = ~std::size_t{0};
  std::vector<std::size_t> position(roadmap.regionCount(), kNone);
  for (std::size_t k = 0; k < ids.size(); ++k)
    position[ids[k]] = k;
  const RegionGraph& g = roadmap.graph();
  std::vector<DirectedEdge> edges;
  for (auto [it, end] = boost::edges(g); it != end; ++it) {
    const auto u = static_cast<std::size_t>(boost::source(*it, g));
    const auto v = static_cast<std::size_t>(boost::target(*it, g));
    if (position[u] == kNone || position[v] == kNone) continue;
    edges.push_back({u, v, &g[*it]});
    edges.push_back({v, u, &g[*it]});
  }
  std::sort(edges.begin(), edges.end(), [](const DirectedEdge& a, const DirectedEdge& b) {
    return std::tie(a.from, a.to) < std::tie(b.from, b.to);
  });

  detail::OutputFile file(path);
  std::ostream& out = file.stream();
  const std::size_t n = roadmap.regions().size();
  const int dimension = roadmap.isPlanar() ? 2 : 3;
  out << "{\n  \"format\": \"voxroad_region_edges\",\n  \"version\": 1,\n"
      << "  \"units\": \"m\",\n  \"ambient_dimension\": " << dimension
      << ",\n  \"region_count\": " << ids.size();
  if (regions) out << ",\n  \"roadmap_region_count\": " << n;
  out << ",\n  \"edges\": [";
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const DirectedEdge& e = edges[i];
    out << (i > 0 ? "," : "") << "\n    {\"from\": \"" << regionName(e.from, n) << "\", \"to\": \""
        << regionName(e.to, n) << "\", \"from_index\": " << position[e.from]
        << ", \"to_index\": " << position[e.to] << ", \"witness_m\": ";
    writeVector(out, e.edge->witness_m, dimension);
    out << ", \"overlap_radius_m\": " << formatNumber(e.edge->overlap_radius_m)
        << ", \"length_m\": " << formatNumber(e.edge->length_m) << '}';
  }
  out << (edges.empty() ? "]\n}\n" : "\n  ]\n}\n");
  file.close();
}

}  // namespace voxroad
