// Internal: what a RoadmapQuery precomputes once and shares between its queries (arcs, packed
// rows, boxes, the point locator), and the per-query workspaces it lends out.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "plan/refinement.hpp"
#include "voxroad/geometry/hpolytope.hpp"
#include "voxroad/graph/region_locator.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

struct QueryEngine {
  /// 32 bytes: the search scans every arc of each expanded region (about 70 on BC1) and
  /// evaluates few, so only what the scan needs is here (the witness is read by edge).
  struct Arc {
    int to;
    int edge;
    /// The intersection of the two regions' grid boxes (which contains the polytopes'
    /// intersection), rounded outwards to float: the search's lower bounds.
    Eigen::Vector3f lo;
    Eigen::Vector3f hi;
  };
  /// The arcs of every region, region r's in arcs[arc_begin[r] .. arc_begin[r + 1]).
  std::vector<Arc> arcs;
  std::vector<std::size_t> arc_begin;
  struct ArcRange {
    const Arc* first;
    const Arc* last;
    const Arc* begin() const { return first; }
    const Arc* end() const { return last; }
    std::size_t size() const { return static_cast<std::size_t>(last - first); }
    const Arc& operator[](std::size_t k) const { return first[k]; }
  };
  ArcRange arcsOf(int r) const {
    const auto i = static_cast<std::size_t>(r);
    return {arcs.data() + arc_begin[i], arcs.data() + arc_begin[i + 1]};
  }
  std::vector<Vec3> witness;              ///< per edge
  std::vector<std::pair<int, int>> ends;  ///< per edge (u, v)
  /// `band_rows`: rows added to every region's (the height band's two, or none).
  QueryEngine(const Roadmap& roadmap, const std::vector<Eigen::Vector4d>& band_rows)
      : packed(roadmap.regions(), nullptr, band_rows), locator(roadmap.locator()) {}
  PackedRows packed;  ///< every region's polytope rows (cut to the height band)
  /// QueryEngineOptions::height_band_m.
  std::optional<std::array<double, 2>> height_band_m;
  RegionLocator locator;
  /// World box of every region's convex grid, which contains its polytope (the six box faces
  /// are among its rows).
  std::vector<AlignedBox> boxes;

  /// HPolytope::contains of region r's polytope, after a test against its box (most points
  /// the shortcut tries are far from the region).
  bool contains(int r, const Vec3& p, double tol = kGeometryTolerance) const {
    const auto i = static_cast<std::size_t>(r);
    const AlignedBox& box = boxes[i];
    // Padded: the box faces and the polytope's face rows may round differently.
    const double pad = tol + 1e-9;
    if ((p.array() < box.lo.array() - pad).any() || (p.array() > box.hi.array() + pad).any())
      return false;
    return packed.of(r).contains(p, tol);
  }

  /// Roadmap::locate with the packed rows (no box test: within tol of the rows a point may lie
  /// further than tol outside the box when a box face was redundant).
  std::vector<int> locate(const Vec3& p, double tol) const {
    std::vector<int> found = locator.candidates(p, tol);
    found.erase(std::remove_if(found.begin(), found.end(),
                               [&](int r) { return !packed.of(r).contains(p, tol); }),
                found.end());
    return found;
  }

  /// An unevaluated arc of an expanded region r, in lazy_pool[lazy_begin[r], lazy_end[r]), a
  /// min-heap (only ~10 % of them are ever evaluated, so sorting them all costs more).
  struct LazyArc {
    double f;  ///< estimate of the arc's f (see the lazy evaluation; not a bound)
    int arc;   ///< index in the region's adjacency
    int to;    ///< the arc's region (kept here: reading the arc again would miss the cache)
    bool operator>(const LazyArc& o) const { return f != o.f ? f > o.f : arc > o.arc; }
  };
  /// An entry of the search's open list.
  struct Item {
    double f;
    int node;
    int from;  ///< region the arc leaves (-1: an evaluated entry)
    int arc;   ///< index of the arc in from's adjacency
    bool operator>(const Item& o) const {
      if (f != o.f) return f > o.f;
      if (node != o.node) return node > o.node;
      if (from != o.from) return from > o.from;
      return arc > o.arc;
    }
  };
  /// The region search's arrays over all regions. Kept between queries: allocating and
  /// zeroing them for each query cost page faults and memory traffic in the order of a tenth
  /// of a BC1 query. One per concurrent query.
  struct Workspace {
    std::vector<double> cost;
    std::vector<int> parent;
    std::vector<int> entry;   ///< entry edge, -1 for a start region
    std::vector<Vec3> point;  ///< entry point
    std::vector<char> closed;
    std::vector<std::size_t> lazy_begin;
    std::vector<std::size_t> lazy_end;
    std::vector<LazyArc> lazy_pool;
    std::vector<Item> open;
    /// Regions whose cost the last search set: cost is infinite and closed 0 everywhere else.
    std::vector<int> touched;
    std::vector<int> index_in_s;   ///< per region, see plan()
    std::vector<int> index_in_g;   ///< per region, see plan()
    std::vector<int> end_regions;  ///< regions of the last query's ends: index_in_* 0 elsewhere
  };
  /// A workspace taken from the idle ones (or a new one) for one query, given back at the end.
  class Lease {
   public:
    explicit Lease(QueryEngine& impl) : impl_(impl) {
      {
        const std::lock_guard<std::mutex> lock(impl_.workspace_mutex);
        if (!impl_.idle.empty()) {
          workspace_ = std::move(impl_.idle.back());
          impl_.idle.pop_back();
          return;
        }
        // Room for every workspace in the pool, so that giving one back cannot throw.
        impl_.idle.reserve(++impl_.workspaces);
      }
      workspace_ = std::make_unique<Workspace>();
    }
    ~Lease() {
      const std::lock_guard<std::mutex> lock(impl_.workspace_mutex);
      impl_.idle.push_back(std::move(workspace_));
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Workspace& operator*() const { return *workspace_; }

   private:
    QueryEngine& impl_;
    std::unique_ptr<Workspace> workspace_;
  };
  std::mutex workspace_mutex;
  std::vector<std::unique_ptr<Workspace>> idle;
  std::size_t workspaces = 0;  ///< created so far (idle's capacity is at least this)
};

}  // namespace voxroad
