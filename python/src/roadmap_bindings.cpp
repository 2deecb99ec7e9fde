// build_roadmap, load_roadmap and voxroad.Roadmap: regions, edges, components, point location,
// files.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "internal/run_on_threads.hpp"
#include "roadmap/roadmap_text.hpp"
#include "voxroad/export/drake.hpp"
#include "voxroad/grid/free_components.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad::python {
namespace {

using Doubles = std::optional<std::vector<double>>;

RobotBody robotOf(double radius_m, const Doubles& box_m, const Doubles& cylinder_m) {
  const int bodies = (radius_m != 0.0) + box_m.has_value() + cylinder_m.has_value();
  if (bodies > 1) {
    throwInputError("robot: give one body, robot_radius_m, robot_box_m or robot_cylinder_m");
  }
  if (box_m) {
    if (box_m->size() != 3) throwInputError("robot_box_m: expected 3 half-extents HX HY HZ (m)");
    return RobotBody::box(Vec3((*box_m)[0], (*box_m)[1], (*box_m)[2]));
  }
  if (cylinder_m) {
    if (cylinder_m->size() != 2) throwInputError("robot_cylinder_m: expected R H (m)");
    return RobotBody::cylinder((*cylinder_m)[0], (*cylinder_m)[1]);
  }
  return RobotBody::sphere(radius_m);
}

py::dict robotDict(const RobotBody& robot) {
  py::dict d;
  d["shape"] = toString(robot.shape);
  if (robot.shape == RobotShape::kSphere || robot.shape == RobotShape::kCylinder) {
    d["radius_m"] = robot.radius_m;
  }
  if (robot.shape == RobotShape::kBox) {
    d["half_extents_m"] = py::make_tuple(robot.half_extents_m.x(), robot.half_extents_m.y(),
                                         robot.half_extents_m.z());
  }
  if (robot.shape == RobotShape::kCylinder) d["height_m"] = robot.height_m;
  return d;
}

// The figures of `voxroad build --json` that a build gives (the volume coverage and the peak
// memory, which the tool measures itself, are not among them).
py::dict statsDict(const RoadmapStats& s) {
  py::dict d;
  d["status"] = toString(s.status);
  d["regions"] = s.regions;
  d["cover_regions"] = s.cover.regions;
  d["bridge_regions"] = s.bridge_regions;
  d["edges"] = s.edges;
  d["grid_coverage"] = s.grid_coverage;
  d["centre_coverage"] = s.centre_coverage;
  d["graph_components"] = s.graph_components;
  d["free_components"] = s.free_components;
  d["dropped_free_components"] = s.dropped_free_components;
  d["dropped_free_voxels"] = s.dropped_free_voxels;
  d["tiles"] = s.cover.tiles;
  d["tile_voxels"] = s.cover.tile_voxels;
  d["inflate_ms"] = s.inflate_ms;
  d["cover_ms"] = s.cover_ms;
  d["graph_ms"] = s.graph_ms;
  d["bridge_ms"] = s.bridge_ms;
  d["total_ms"] = s.total_ms;
  return d;
}

using ProgressCallback = std::function<void(const std::string&, double)>;

PyRoadmap build(const PyGrid& grid, double robot_radius_m, const Doubles& robot_box_m,
                const Doubles& robot_cylinder_m, const std::string& mode, int max_expansions,
                bool centre_repair, int centre_repair_expansions, double centre_goal,
                int tile_voxels, int threads, double min_free_volume_m3, double min_free_area_m2,
                const std::optional<ProgressCallback>& progress) {
  RoadmapOptions o;
  o.robot = robotOf(robot_radius_m, robot_box_m, robot_cylinder_m);
  o.cover.decomposition.mode = parseExpansionMode(mode);
  o.cover.decomposition.max_expansions = max_expansions;
  o.cover.centre_repair = centre_repair;
  o.cover.centre_repair_expansions = centre_repair_expansions;
  o.cover.centre_coverage_goal = centre_goal;
  o.cover.tile_voxels = tile_voxels;
  if (threads < 0) throwInputError("threads: must be >= 0 (0: all cores), got ", threads);
  o.cover.threads = resolveThreads(threads);
  o.graph.threads = o.cover.threads;
  o.source = grid.source;
  o.unknown_policy = grid.unknown;
  o.min_free_component_m3 = min_free_volume_m3;
  o.min_free_component_m2 = min_free_area_m2;
  // The callback runs with the GIL; an exception it raises is kept and raised after the build
  // (which cannot be stopped), and it is not called again.
  std::exception_ptr callback_error;
  BuildProgress report;
  if (progress) {
    report = [&](BuildStage stage, double fraction) {
      if (callback_error) return;
      py::gil_scoped_acquire gil;
      try {
        (*progress)(toString(stage), fraction);
      } catch (...) {
        callback_error = std::current_exception();
      }
    };
  }
  RoadmapStats stats;
  std::optional<Roadmap> rm;
  {
    py::gil_scoped_release release;
    rm.emplace(buildRoadmap(grid.grid, o, &stats, report));
  }
  if (callback_error) std::rethrow_exception(callback_error);
  if (stats.status != RoadmapStatus::kOk) {
    const std::string why = stats.status == RoadmapStatus::kNoFreeSpace
                                ? "the map has no free voxel; the roadmap is empty"
                                : "the region graph has " + std::to_string(stats.graph_components) +
                                      " components but free space has " +
                                      std::to_string(stats.free_components);
    py::module_::import("warnings")
        .attr("warn")(why, py::module_::import("builtins").attr("RuntimeWarning"), 2);
  }
  return PyRoadmap(std::move(*rm), statsDict(stats));
}

PyRoadmap load(const std::string& path, bool grids) {
  return readingCall(path, [&] {
    py::gil_scoped_release release;
    RoadmapLoadOptions options;
    // Without the grids, a query decodes one from the file's grid blocks when it needs it;
    // a file of version 4 or older has no such blocks.
    options.keep_voxels = grids || roadmapFileVersion(path) < 5;
    Roadmap rm = loadRoadmap(path, nullptr, options);
    py::gil_scoped_acquire gil;
    return PyRoadmap(std::move(rm), py::none());
  });
}

const Region& regionAt(const Roadmap& rm, py::ssize_t i) {
  const auto n = static_cast<py::ssize_t>(rm.regionCount());
  if (i < 0 || i >= n) {
    throw py::index_error("region " + std::to_string(i) + " is not in the roadmap (" +
                          std::to_string(n) + " regions)");
  }
  return rm.region(static_cast<int>(i));
}

// The edges as arrays: i < j, a witness point in both polytopes, the radius of a ball around it
// in both, the distance between the interior points.
py::dict edgeArrays(const Roadmap& rm) {
  const std::vector<RegionEdgeRecord> edges = rm.edges();
  const auto m = static_cast<py::ssize_t>(edges.size());
  py::array_t<std::int64_t> i(m), j(m);
  py::array_t<double> witness({m, py::ssize_t{3}}), radius(m), length(m);
  auto iu = i.mutable_unchecked<1>();
  auto ju = j.mutable_unchecked<1>();
  auto w = witness.mutable_unchecked<2>();
  auto r = radius.mutable_unchecked<1>();
  auto l = length.mutable_unchecked<1>();
  for (py::ssize_t k = 0; k < m; ++k) {
    const RegionEdgeRecord& e = edges[static_cast<std::size_t>(k)];
    iu(k) = e.u;
    ju(k) = e.v;
    for (int c = 0; c < 3; ++c)
      w(k, c) = e.edge.witness_m[c];
    r(k) = e.edge.overlap_radius_m;
    l(k) = e.edge.length_m;
  }
  py::dict d;
  d["i"] = i;
  d["j"] = j;
  d["witness_m"] = witness;
  d["radius_m"] = radius;
  d["length_m"] = length;
  return d;
}

// For each point the lowest id of a region whose polytope contains it, -1 for none.
py::array_t<std::int64_t> locateAll(const PyRoadmap& self, const py::handle& points, double tol_m) {
  const Roadmap& rm = self.roadmap();
  const auto p = pointsArray(points, rm.isPlanar(), "points");
  const py::ssize_t n = p.shape(0);
  py::array_t<std::int64_t> out(n);
  auto o = out.mutable_unchecked<1>();
  {
    py::gil_scoped_release release;
    const RegionLocator locator = rm.locator();
    for (py::ssize_t k = 0; k < n; ++k) {
      const std::vector<int> ids = locator.locate(pointAt(p, k, rm.frame()), tol_m);
      o(k) = ids.empty() ? -1 : ids.front();
    }
  }
  return out;
}

// `voxroad reachable --from` for one point: its component (None if no region holds it), the
// component's regions and the free volume (area on a 2D map) connected to the point.
py::dict reachable(const PyRoadmap& self, const py::handle& point) {
  const Roadmap& rm = self.roadmap();
  const auto p = pointsArray(point, rm.isPlanar(), "point");
  if (p.shape(0) != 1) throwInputError("reachable: expected one point, got ", p.shape(0));
  const Vec3 q = pointAt(p, 0, rm.frame());
  const std::optional<std::size_t> voxel = rm.frame().linearAt(q);
  if (!voxel) {
    throwInputError("point ", pointText(rm.map(), q), " is outside the map ", mapBoxText(rm.map()));
  }
  if (rm.isOccupied(*voxel)) {
    throwInputError("point ", pointText(rm.map(), q), " is in an occupied voxel",
                    robotReachNote(rm.map()));
  }
  std::vector<int> holders;
  double cells = 0.0;
  {
    py::gil_scoped_release release;
    holders = rm.locate(q);
    if (holders.empty() && rm.canFindGrids()) holders = rm.regionsHolding(*voxel);
    cells = static_cast<double>(connectedFreeVoxels(rm.frame().dims(), rm.occupancyBits(), *voxel));
  }
  py::dict d;
  const double res = rm.frame().resolutionM();
  d["free_voxels"] = static_cast<std::int64_t>(cells);
  if (rm.isPlanar()) {
    d["free_area_m2"] = cells * res * res;
  } else {
    d["free_volume_m3"] = cells * res * res * res;
  }
  if (holders.empty()) {
    d["component"] = py::none();
    d["regions"] = py::array_t<std::int64_t>(0);
    return d;
  }
  const int component = rm.componentOf(holders.front());
  std::vector<std::int64_t> regions;
  for (std::size_t r = 0; r < rm.regionCount(); ++r)
    if (rm.componentOf(static_cast<int>(r)) == component)
      regions.push_back(static_cast<std::int64_t>(r));
  d["component"] = component;
  d["regions"] =
      py::array_t<std::int64_t>(static_cast<py::ssize_t>(regions.size()), regions.data());
  return d;
}

void save(const PyRoadmap& self, const std::string& path) {
  if (!self.roadmap().hasGrids()) {
    throwInputError(
        "save: the roadmap was loaded without its grids (load_roadmap(path, "
        "grids=True) keeps them)");
  }
  py::gil_scoped_release release;
  saveRoadmap(self.roadmap(), path);
}

void exportDrake(const PyRoadmap& self, const std::string& path,
                 const std::optional<std::string>& edges_path,
                 const std::optional<std::vector<int>>& regions) {
  DrakeOptions options;
  if (edges_path) options.edges_path = *edges_path;
  options.regions = regions;
  writeDrake(self.roadmap(), path, options);
}

}  // namespace

py::tuple polytopeArrays(const HPolytope& p) {
  // A is stored row by row (HPolytope::Matrix is row-major), as numpy's default order.
  py::array_t<double> A({static_cast<py::ssize_t>(p.rows()), py::ssize_t{3}});
  py::array_t<double> b(static_cast<py::ssize_t>(p.rows()));
  std::copy(p.A().data(), p.A().data() + 3 * p.rows(), A.mutable_data());
  std::copy(p.b().data(), p.b().data() + p.rows(), b.mutable_data());
  return py::make_tuple(A, b);
}

PyRoadmap::PyRoadmap(Roadmap roadmap, py::object build_stats)
    : roadmap_(std::make_shared<const Roadmap>(std::move(roadmap))),
      build_stats_(std::move(build_stats)) {}

const RoadmapQuery& PyRoadmap::query() const {
  if (!query_ready_->load(std::memory_order_acquire)) {
    py::gil_scoped_release release;
    std::call_once(*query_once_, [this] {
      query_ = std::make_unique<RoadmapQuery>(*roadmap_);
      query_ready_->store(true, std::memory_order_release);
    });
  }
  return *query_;
}

std::shared_ptr<const RoadmapQuery> PyRoadmap::bandQuery(const std::array<double, 2>& band) const {
  py::gil_scoped_release release;
  const std::lock_guard<std::mutex> lock(*band_mutex_);
  if (!band_query_ || band_query_->options().height_band_m != band) {
    QueryEngineOptions options;
    options.height_band_m = band;
    band_query_ = std::make_shared<const RoadmapQuery>(*roadmap_, options);
  }
  return band_query_;
}

RoadmapClass bindRoadmap(py::module_& m) {
  const CoverOptions cover;
  m.def("build_roadmap", &build, py::arg("grid"), py::kw_only(), py::arg("robot_radius_m") = 0.0,
        py::arg("robot_box_m") = Doubles(), py::arg("robot_cylinder_m") = Doubles(),
        py::arg("mode") = std::string(toString(cover.decomposition.mode)),
        py::arg("max_expansions") = cover.decomposition.max_expansions,
        py::arg("centre_repair") = cover.centre_repair,
        py::arg("centre_repair_expansions") = cover.centre_repair_expansions,
        py::arg("centre_goal") = cover.centre_coverage_goal,
        py::arg("tile_voxels") = cover.tile_voxels, py::arg("threads") = 0,
        py::arg("min_free_volume_m3") = 0.0, py::arg("min_free_area_m2") = 0.0,
        py::arg("progress") = std::optional<ProgressCallback>(),
        "Builds the roadmap of `grid` as `voxroad build` does, with its options and defaults "
        "(docs/python.md has the table): robot_radius_m (--robot-radius), robot_box_m "
        "(--robot-box HX HY HZ), robot_cylinder_m (--robot-cylinder R H), mode "
        "('shape_aware' | 'legacy'), max_expansions (-n), centre_repair (False: "
        "--no-centre-repair), centre_repair_expansions, centre_goal, tile_voxels (0: "
        "automatic), threads (0: all cores), min_free_volume_m3 (--min-free-volume), "
        "min_free_area_m2 (--min-free-area, 2D maps). progress(stage, fraction) is called as "
        "the build goes. The GIL is released while it works. A map without free space, or a "
        "graph whose components differ from free space's, gives a RuntimeWarning; "
        "roadmap.build_stats has the figures. Raises ValueError for a bad option.");
  m.def("load_roadmap", &load, py::arg("path"), py::kw_only(), py::arg("grids") = false,
        "Reads a roadmap file (.vrm). grids=False (default), as `voxroad plan` loads: the "
        "regions' convex grids stay compressed and are decoded only when a query point lies "
        "in no polytope; such a roadmap cannot be saved. Raises OSError for a file that "
        "cannot be read, ValueError for a corrupt one.");

  RoadmapClass cls(m, "Roadmap",
                   "Convex free-space regions of a map, their exact region graph and the "
                   "map's (inflated) occupancy.");
  cls.def("__len__", [](const PyRoadmap& s) { return s.roadmap().regionCount(); })
      .def_property_readonly("region_count",
                             [](const PyRoadmap& s) { return s.roadmap().regionCount(); })
      .def_property_readonly("edge_count",
                             [](const PyRoadmap& s) { return s.roadmap().edgeCount(); })
      .def_property_readonly("is_planar", [](const PyRoadmap& s) { return s.roadmap().isPlanar(); })
      .def_property_readonly(
          "dimension", [](const PyRoadmap& s) { return s.roadmap().isPlanar() ? 2 : 3; },
          "2 for a 2D map's roadmap (its regions are prisms over the layer), "
          "else 3")
      .def_property_readonly(
          "shape",
          [](const PyRoadmap& s) {
            const Vec3i& d = s.roadmap().frame().dims();
            return py::make_tuple(d.x(), d.y(), d.z());
          },
          "the map's (nx, ny, nz) voxels")
      .def_property_readonly("resolution_m",
                             [](const PyRoadmap& s) { return s.roadmap().frame().resolutionM(); })
      .def_property_readonly("corner_m",
                             [](const PyRoadmap& s) {
                               const Vec3& c = s.roadmap().frame().cornerM();
                               return py::make_tuple(c.x(), c.y(), c.z());
                             })
      .def_property_readonly("source", [](const PyRoadmap& s) { return s.roadmap().map().source; })
      .def_property_readonly(
          "robot", [](const PyRoadmap& s) { return robotDict(s.roadmap().map().robot); },
          "the body the map was inflated for")
      .def(
          "occupancy",
          [](const PyRoadmap& s) {
            return PyGrid{s.roadmap().occupancyGrid(), s.roadmap().map().source,
                          s.roadmap().map().unknown_policy};
          },
          "The occupancy the regions were grown on (inflated for the robot body, small free "
          "components dropped) as an OccupancyGrid (a copy)")
      .def_property_readonly("has_grids", [](const PyRoadmap& s) { return s.roadmap().hasGrids(); })
      .def_property_readonly("build_stats", &PyRoadmap::buildStats,
                             "the figures of build_roadmap (those of `voxroad build --json`), "
                             "None for a loaded roadmap")
      .def(
          "region",
          [](const PyRoadmap& s, py::ssize_t i) {
            return polytopeArrays(regionAt(s.roadmap(), i).polytope);
          },
          py::arg("i"),
          "(A, b) of region i: {x : A x <= b}, A of shape (m, 3) with unit rows, world metres "
          "(the irredundant rows, those `export -f drake` writes for a 3D map)")
      .def(
          "regions",
          [](const PyRoadmap& s) {
            py::list out;
            for (const Region& r : s.roadmap().regions())
              out.append(polytopeArrays(r.polytope));
            return out;
          },
          "[(A, b)] of every region, in id order")
      .def(
          "chebyshev_centres",
          [](const PyRoadmap& s) {
            const auto n = static_cast<py::ssize_t>(s.roadmap().regionCount());
            py::array_t<double> c({n, py::ssize_t{3}});
            auto cu = c.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < n; ++i)
              for (int k = 0; k < 3; ++k)
                cu(i, k) = s.roadmap().region(static_cast<int>(i)).interior_point_m[k];
            return c;
          },
          "(n, 3) centres of the regions' largest inscribed balls (discs on a 2D map)")
      .def(
          "chebyshev_radii",
          [](const PyRoadmap& s) {
            const auto n = static_cast<py::ssize_t>(s.roadmap().regionCount());
            py::array_t<double> r(n);
            auto ru = r.mutable_unchecked<1>();
            for (py::ssize_t i = 0; i < n; ++i)
              ru(i) = s.roadmap().region(static_cast<int>(i)).inscribed_radius_m;
            return r;
          },
          "(n,) radii of those balls (m)")
      .def(
          "edges", [](const PyRoadmap& s) { return edgeArrays(s.roadmap()); },
          "The region graph's edges, each once with i < j, sorted: a dict of arrays i, j "
          "(int64), witness_m (m, 3; a point inside both polytopes), radius_m (a ball of that "
          "radius around the witness lies in both) and length_m (between the regions' "
          "Chebyshev centres)")
      .def(
          "components",
          [](const PyRoadmap& s) {
            const std::vector<int>& c = s.roadmap().components().component;
            py::array_t<std::int64_t> out(static_cast<py::ssize_t>(c.size()));
            std::copy(c.begin(), c.end(), out.mutable_data());
            return out;
          },
          "(n,) the graph component of each region")
      .def_property_readonly("component_count",
                             [](const PyRoadmap& s) { return s.roadmap().componentCount(); })
      .def("locate", &locateAll, py::arg("points"), py::arg("tol_m") = kGeometryTolerance,
           "For each point of an (N, 3) array (or (N, 2) on a 2D roadmap; one point gives "
           "shape (1,)) the lowest id of a region whose polytope contains it within tol_m, or "
           "-1. The GIL is released while it works.")
      .def(
          "locate_all",
          [](const PyRoadmap& s, const py::handle& point, double tol_m) {
            const auto p = pointsArray(point, s.roadmap().isPlanar(), "point");
            if (p.shape(0) != 1)
              throwInputError("locate_all: expected one point, got ", p.shape(0));
            return s.roadmap().locate(pointAt(p, 0, s.roadmap().frame()), tol_m);
          },
          py::arg("point"), py::arg("tol_m") = kGeometryTolerance,
          "Ids (ascending) of every region whose polytope contains the point within tol_m")
      .def("reachable", &reachable, py::arg("point"),
           "What the robot reaches from a free point, as `voxroad reachable`: a dict of its "
           "graph component (None if no region holds the point), the regions of that component "
           "(array of ids), and the free voxels connected to the point with their volume "
           "(free_volume_m3; free_area_m2 on a 2D map). ValueError for a point outside the map "
           "or in an occupied voxel.")
      .def("save", &save, py::arg("path"),
           "Writes the roadmap file (.vrm) atomically. Raises OSError if it cannot be written.")
      .def("export_drake", &exportDrake, py::arg("path"), py::kw_only(),
           py::arg("edges_path") = std::optional<std::string>(),
           py::arg("regions") = std::optional<std::vector<int>>(),
           "Writes the regions as Drake IrisRegions YAML (and the edges JSON to edges_path), as "
           "`voxroad export -f drake`; `regions` (ascending ids, e.g. a corridor's region_ids) "
           "writes only those and the edges among them.")
      .def("__repr__", [](const PyRoadmap& s) {
        return "<voxroad.Roadmap " + std::to_string(s.roadmap().regionCount()) + " regions, " +
               std::to_string(s.roadmap().edgeCount()) + " edges" +
               (s.roadmap().isPlanar() ? " (2D)" : "") + " of " + s.roadmap().map().source + ">";
      });
  return cls;
}

}  // namespace voxroad::python
