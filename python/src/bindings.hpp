// Shared parts of the Python module's sources: the Python-side objects and the translation of
// voxroad's errors into Python exceptions.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "voxroad/error.hpp"
#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/grid/unknown_policy.hpp"
#include "voxroad/plan/roadmap_query.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad::python {

namespace py = pybind11;

/// voxroad.OccupancyGrid: a map with what a build records of where it came from.
struct PyGrid {
  OccupancyGrid grid;
  std::string source;  ///< file name, or what made the map
  UnknownPolicy unknown = UnknownPolicy::kOccupied;
};

/// voxroad.Roadmap: a roadmap (shared with the results that refer to it), the build's figures
/// when it was built here, and the query engine, made on the first plan.
class PyRoadmap {
 public:
  PyRoadmap(Roadmap roadmap, py::object build_stats);
  const Roadmap& roadmap() const { return *roadmap_; }
  const py::object& buildStats() const { return build_stats_; }
  /// The query engine, made on first use with the GIL released (on a roadmap with grids it
  /// builds the voxel index: seconds on a large map); threads asking meanwhile wait for it.
  /// Call with the GIL held.
  const RoadmapQuery& query() const;
  /// The query engine of a height band (QueryEngineOptions::height_band_m), made with the GIL
  /// released; the last band's engine is kept for the next call with the same band. Call with
  /// the GIL held.
  std::shared_ptr<const RoadmapQuery> bandQuery(const std::array<double, 2>& band) const;

 private:
  std::shared_ptr<const Roadmap> roadmap_;
  py::object build_stats_;
  std::unique_ptr<std::once_flag> query_once_ = std::make_unique<std::once_flag>();
  /// Set once query_ is made: later calls skip releasing the GIL.
  std::unique_ptr<std::atomic<bool>> query_ready_ = std::make_unique<std::atomic<bool>>(false);
  mutable std::unique_ptr<RoadmapQuery> query_;
  mutable std::unique_ptr<std::mutex> band_mutex_ = std::make_unique<std::mutex>();
  mutable std::shared_ptr<const RoadmapQuery> band_query_;  ///< of the last band asked for
};

/// Raises OSError(error_number, message, path): the subclass of the errno (FileNotFoundError,
/// PermissionError, ...), with `filename`.
[[noreturn]] void throwOSError(int error_number, const std::string& message,
                               const std::string& path);

/// Runs `call`, which reads the file `path`. A FileError becomes OSError (as everywhere, by the
/// module's translator); another InputError too when `path` cannot be opened for reading (a
/// reader that found it missing in its own words), else ValueError.
template <class Call>
auto readingCall(const std::string& path, Call&& call) -> decltype(call());

/// OSError for `path` if it cannot be opened for reading, else ValueError, with `message`.
[[noreturn]] void throwReadError(const std::string& path, const std::string& message);

template <class Call>
auto readingCall(const std::string& path, Call&& call) -> decltype(call()) {
  try {
    return call();
  } catch (const FileError&) {
    throw;
  } catch (const InputError& e) {
    throwReadError(path, e.what());
  }
}

/// A float64 (n, dims) array of points from any array-like of shape (n, dims) or (dims,);
/// `what` names the argument in errors. dims is 3, or 2 or 3 on a 2D roadmap (`planar`).
py::array_t<double, py::array::c_style | py::array::forcecast> pointsArray(const py::handle& points,
                                                                           bool planar,
                                                                           const char* what);

/// Point k of pointsArray's result in world metres: X Y on a 2D map lies at its layer's height.
Vec3 pointAt(const py::array_t<double, py::array::c_style | py::array::forcecast>& points,
             py::ssize_t k, const VoxelFrame& frame);

/// (A, b) numpy arrays of a polytope: A (rows, 3), b (rows,).
py::tuple polytopeArrays(const HPolytope& p);

using RoadmapClass = py::class_<PyRoadmap, std::shared_ptr<PyRoadmap>>;

void bindGrid(py::module_& m);
RoadmapClass bindRoadmap(py::module_& m);
void bindPlan(py::module_& m, RoadmapClass& roadmap);

}  // namespace voxroad::python
