// Roadmap.plan, voxroad.PlanResult, Roadmap.corridor and voxroad.Corridor, and the point
// arrays the queries take.
#include <pybind11/stl.h>

#include <array>
#include <chrono>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "voxroad/plan/region_corridor.hpp"

namespace voxroad::python {

using Points = py::array_t<double, py::array::c_style | py::array::forcecast>;

namespace {

// "(4, 2)": an array's shape for messages.
std::string shapeText(const py::array& a) {
  std::string text = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k)
    text += (k ? ", " : "") + std::to_string(a.shape(k));
  return text + (a.ndim() == 1 ? ",)" : ")");
}

}  // namespace

Points pointsArray(const py::handle& points, bool planar, const char* what) {
  Points p = Points::ensure(points);
  if (!p) {
    PyErr_Clear();
    throwInputError(what, ": expected an array of numbers");
  }
  const std::string given = shapeText(p);
  if (p.ndim() == 1) p = p.reshape({py::ssize_t{1}, p.shape(0)});
  const py::ssize_t dims = p.ndim() == 2 ? p.shape(1) : -1;
  if (p.ndim() != 2 || (dims != 3 && !(planar && dims == 2))) {
    throwInputError(what,
                    planar ? ": expected points of 2 or 3 coordinates (X Y on a 2D roadmap)"
                           : ": expected points of 3 coordinates X Y Z",
                    ", got an array of shape ", given);
  }
  return p;
}

Vec3 pointAt(const Points& points, py::ssize_t k, const VoxelFrame& frame) {
  const auto p = points.unchecked<2>();
  if (points.shape(1) == 2) return frame.pointOnPlane(p(k, 0), p(k, 1));
  return Vec3(p(k, 0), p(k, 1), p(k, 2));
}

namespace {

/// voxroad.PlanResult: the C++ result, and the roadmap it is a path of (for corridor()).
struct PyPlanResult {
  PlanResult result;
  std::shared_ptr<const PyRoadmap> roadmap;
};

/// voxroad.Corridor.
struct PyCorridor {
  RegionCorridor corridor;
  py::list regions;   ///< [(A, b)] in local order
  int dimension = 3;  ///< 2 on a 2D roadmap: its points are X Y
};

py::array_t<double> endArray(const Vec3& p, int dimension) {
  py::array_t<double> a(dimension);
  std::copy(p.data(), p.data() + dimension, a.mutable_data());
  return a;
}

PlannerOptions plannerOptions(double time_limit_s, int alternatives, double heuristic_weight,
                              bool straighten) {
  PlannerOptions o;
  o.time_limit_s = time_limit_s;
  o.alternatives = alternatives;
  o.heuristic_weight = heuristic_weight;
  o.straighten = straighten;
  o.validate();
  return o;
}

// One start and one goal from the arguments: ValueError with `voxroad plan`'s message (naming
// them "start" and "goal") for an end outside the map, occupied or in no region.
std::pair<Vec3, Vec3> endsOf(const Roadmap& rm, const py::handle& start, const py::handle& goal) {
  const Points s = pointsArray(start, rm.isPlanar(), "start");
  const Points g = pointsArray(goal, rm.isPlanar(), "goal");
  if (s.shape(0) != 1 || g.shape(0) != 1) {
    throwInputError("plan: expected one start and one goal point");
  }
  return {pointAt(s, 0, rm.frame()), pointAt(g, 0, rm.frame())};
}

PyPlanResult plan(const std::shared_ptr<PyRoadmap>& self, const py::handle& start,
                  const py::handle& goal, double time_limit_s, int alternatives,
                  double heuristic_weight, bool straighten,
                  const std::optional<std::array<double, 2>>& height_band) {
  const Roadmap& rm = self->roadmap();
  const auto [a, b] = endsOf(rm, start, goal);
  const PlannerOptions options =
      plannerOptions(time_limit_s, alternatives, heuristic_weight, straighten);
  // The band's engine is held here: another thread may replace the kept one meanwhile.
  const std::shared_ptr<const RoadmapQuery> band_query =
      height_band ? self->bandQuery(*height_band) : nullptr;
  const RoadmapQuery& query = band_query ? *band_query : self->query();
  PyPlanResult out{PlanResult{}, self};
  {
    py::gil_scoped_release release;
    out.result = query.plan(a, b, options);
  }
  const std::string bad_end = endFailureMessage(rm, out.result, a, b);
  if (!bad_end.empty()) throw InputError(bad_end);
  return out;
}

// (k, 3) points ((k, 2) on a 2D roadmap).
py::array pointsOf(const PyPlanResult& r, const std::vector<Vec3>& w) {
  const int dims = r.roadmap->roadmap().isPlanar() ? 2 : 3;
  py::array_t<double> path({static_cast<py::ssize_t>(w.size()), static_cast<py::ssize_t>(dims)});
  auto p = path.mutable_unchecked<2>();
  for (std::size_t k = 0; k < w.size(); ++k)
    for (int c = 0; c < dims; ++c)
      p(static_cast<py::ssize_t>(k), c) = w[k][c];
  return path;
}

py::array pathArray(const PyPlanResult& r) {
  return pointsOf(r, r.result.waypoints);
}
py::array regionPathArray(const PyPlanResult& r) {
  return pointsOf(r, r.result.region_path);
}

PyCorridor corridor(const PyRoadmap& self, const PyPlanResult& r, int hops) {
  if (r.roadmap.get() != &self) {
    throwInputError("corridor: the plan result is of another roadmap");
  }
  PyCorridor c{RegionCorridor{}, py::list(), self.roadmap().isPlanar() ? 2 : 3};
  {
    py::gil_scoped_release release;
    c.corridor = corridorOfPlan(self.roadmap(), r.result, hops);
  }
  for (const int id : c.corridor.regions)
    c.regions.append(polytopeArrays(self.roadmap().region(id).polytope));
  return c;
}

template <class T>
py::array_t<std::int64_t> intArray(const std::vector<T>& v) {
  py::array_t<std::int64_t> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::list pairList(const std::vector<std::array<int, 2>>& edges) {
  py::list out;
  for (const auto& e : edges)
    out.append(py::make_tuple(e[0], e[1]));
  return out;
}

// Seconds the C++ queries take, called in a C++ loop over the rows of `starts` and `goals`
// (the baseline of the module's overhead figure, docs/python.md).
double planLoopSeconds(const std::shared_ptr<PyRoadmap>& self, const py::handle& starts,
                       const py::handle& goals, double time_limit_s, int alternatives,
                       double heuristic_weight, bool straighten) {
  const Roadmap& rm = self->roadmap();
  const Points s = pointsArray(starts, rm.isPlanar(), "starts");
  const Points g = pointsArray(goals, rm.isPlanar(), "goals");
  if (s.shape(0) != g.shape(0)) throwInputError("starts and goals differ in length");
  const PlannerOptions options =
      plannerOptions(time_limit_s, alternatives, heuristic_weight, straighten);
  const RoadmapQuery& query = self->query();
  py::gil_scoped_release release;
  const auto t0 = std::chrono::steady_clock::now();
  for (py::ssize_t k = 0; k < s.shape(0); ++k) {
    const PlanResult r = query.plan(pointAt(s, k, rm.frame()), pointAt(g, k, rm.frame()), options);
    if (r.status == PlanStatus::kValidationFailed)
      throw std::runtime_error("a query failed its check");
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void bindPlan(py::module_& m, RoadmapClass& cls) {
  const PlannerOptions d;
  py::class_<PyPlanResult>(m, "PlanResult", "The outcome of Roadmap.plan.")
      .def_property_readonly(
          "status", [](const PyPlanResult& r) { return toString(r.result.status); },
          "'solved', or why not: 'goal unreachable', 'timeout', ...")
      .def_property_readonly(
          "solved", [](const PyPlanResult& r) { return r.result.status == PlanStatus::kSolved; })
      .def_property_readonly("path", &pathArray,
                             "(k, 3) waypoints, start first, goal last ((k, 2) on a 2D roadmap); "
                             "empty unless solved")
      .def_property_readonly("length_m", [](const PyPlanResult& r) { return r.result.length_m; })
      .def_property_readonly(
          "regions", [](const PyPlanResult& r) { return intArray(r.result.regions); },
          "(k - 1,) region holding each path segment; -1 for a segment in no one region (one "
          "that joins an end lying in no polytope, or a straightened one)")
      .def_property_readonly("region_path", &regionPathArray,
                             "the path inside the regions, before the straightening (equal to "
                             "path with straighten=False); Roadmap.corridor's path")
      .def_property_readonly(
          "region_path_regions",
          [](const PyPlanResult& r) { return intArray(r.result.region_path_regions); },
          "region holding each segment of region_path (-1: a joining segment)")
      .def_property_readonly("message", [](const PyPlanResult& r) { return r.result.message; })
      .def_property_readonly(
          "total_ms", [](const PyPlanResult& r) { return r.result.total_ms; },
          "time the query took in C++ (ms)")
      .def("__bool__", [](const PyPlanResult& r) { return r.result.status == PlanStatus::kSolved; })
      .def("__repr__", [](const PyPlanResult& r) {
        return std::string("<voxroad.PlanResult ") + toString(r.result.status) +
               (r.result.status == PlanStatus::kSolved
                    ? ", " + std::to_string(r.result.waypoints.size()) + " waypoints, " +
                          std::string(py::str(py::float_(r.result.length_m))) + " m"
                    : "") +
               ">";
      });

  py::class_<PyCorridor>(
      m, "Corridor",
      "The regions of a path and their neighbours within `hops` edges, with the edges among "
      "them, renumbered 0 .. n - 1 (local indices): what Drake's "
      "GcsTrajectoryOptimization.AddRegions(regions, edges, order) takes.")
      .def_readonly("regions", &PyCorridor::regions,
                    "[(A, b)] of the corridor's regions, in local order (ascending roadmap id)")
      .def_property_readonly(
          "region_ids", [](const PyCorridor& c) { return intArray(c.corridor.regions); },
          "(n,) roadmap id of each local region")
      .def_property_readonly(
          "hops", [](const PyCorridor& c) { return intArray(c.corridor.hops); },
          "(n,) edges from each region to the path's nearest one (0: a path region)")
      .def_property_readonly(
          "edges", [](const PyCorridor& c) { return pairList(c.corridor.directedEdges()); },
          "[(u, v)] directed local edges, each roadmap edge among the regions both ways, sorted "
          "(AddRegions' edges_between_regions)")
      .def_property_readonly(
          "undirected_edges",
          [](const PyCorridor& c) {
            py::array_t<std::int64_t> a(
                {static_cast<py::ssize_t>(c.corridor.edges.size()), py::ssize_t{2}});
            auto au = a.mutable_unchecked<2>();
            for (std::size_t k = 0; k < c.corridor.edges.size(); ++k)
              for (int e = 0; e < 2; ++e)
                au(static_cast<py::ssize_t>(k), e) = c.corridor.edges[k][e];
            return a;
          },
          "(m, 2) each edge once, u < v, sorted")
      .def_property_readonly(
          "start_regions", [](const PyCorridor& c) { return c.corridor.start_regions; },
          "local indices of the regions holding start_m (where a GCS source connects)")
      .def_property_readonly(
          "goal_regions", [](const PyCorridor& c) { return c.corridor.goal_regions; },
          "local indices of the regions holding goal_m")
      .def_property_readonly(
          "start_m", [](const PyCorridor& c) { return endArray(c.corridor.start_m, c.dimension); },
          "the point start_regions hold: the path's start, or when the start lies in no region, "
          "the end of the path's first segment (which joins it to a region)")
      .def_property_readonly(
          "goal_m", [](const PyCorridor& c) { return endArray(c.corridor.goal_m, c.dimension); },
          "the point goal_regions hold: the path's goal, or the start of its last segment")
      .def("__len__", [](const PyCorridor& c) { return c.corridor.regions.size(); })
      .def("__repr__", [](const PyCorridor& c) {
        return "<voxroad.Corridor " + std::to_string(c.corridor.regions.size()) + " regions, " +
               std::to_string(c.corridor.edges.size()) + " edges>";
      });

  cls.def("plan", &plan, py::arg("start"), py::arg("goal"), py::kw_only(),
          py::arg("time_limit_s") = d.time_limit_s, py::arg("alternatives") = d.alternatives,
          py::arg("heuristic_weight") = d.heuristic_weight, py::arg("straighten") = d.straighten,
          py::arg("height_band") = py::none(),
          "Shortest path from start to goal through the regions, as `voxroad plan` finds it (the "
          "same options and defaults: --time-limit, --alternatives, --heuristic-weight; "
          "straighten=False is --in-regions: every segment inside one region; height_band=(z0, "
          "z1) is --height-band, its engine kept for the next call with that band). No "
          "path (another component, the time limit) is a status, not an error; a start or goal "
          "outside the map, occupied or in no region is a ValueError. The GIL is released "
          "while it works.")
      .def("corridor", &corridor, py::arg("plan_result"), py::arg("hops") = 1,
           "The corridor of a solved plan: its regions and every region within `hops` edges of "
           "them, with the edges among them (a Corridor). ValueError for an unsolved plan.")
      .def("_plan_loop_seconds", &planLoopSeconds, py::arg("starts"), py::arg("goals"),
           py::kw_only(), py::arg("time_limit_s") = d.time_limit_s,
           py::arg("alternatives") = d.alternatives,
           py::arg("heuristic_weight") = d.heuristic_weight, py::arg("straighten") = d.straighten);
}

}  // namespace voxroad::python
