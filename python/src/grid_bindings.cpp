// voxroad.OccupancyGrid, read_map and forest_map.
#include <pybind11/stl.h>

#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "voxroad/grid/forest_generator.hpp"
#include "voxroad/io/read_map.hpp"

namespace voxroad::python {
namespace {

// The array's dims as a map's (nx, ny, nz): a 3D array, or a 2D array as one layer.
Vec3i mapDims(const py::array& a) {
  if (a.ndim() != 2 && a.ndim() != 3) {
    throwInputError(
        "from_numpy: expected an array of shape (nx, ny, nz), or (nx, ny) for a 2D "
        "map, got ",
        a.ndim(), " dimensions");
  }
  for (py::ssize_t k = 0; k < a.ndim(); ++k) {
    if (a.shape(k) <= 0 || a.shape(k) > (py::ssize_t{1} << 30)) {
      throwInputError("from_numpy: dimension ", k, " has ", a.shape(k), " cells");
    }
  }
  return {static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)),
          a.ndim() == 3 ? static_cast<int>(a.shape(2)) : 1};
}

// The occupancy of `array` (bool, or integers 0 / 1) into grid.cells(), x fastest. One copy:
// numpy casts to uint8 in x-fastest (Fortran) order only when it must.
void copyCells(const py::array& array, OccupancyGrid& grid) {
  const py::dtype dt = array.dtype();
  if (dt.kind() != 'b' && dt.kind() != 'i' && dt.kind() != 'u') {
    throwInputError(
        "from_numpy: expected a bool or integer array (0 free, 1 occupied), got "
        "dtype ",
        std::string(py::str(static_cast<const py::handle&>(dt))));
  }
  if (dt.kind() != 'b' && (array.attr("min")().cast<long long>() < 0 ||
                           array.attr("max")().cast<unsigned long long>() > 1)) {
    // Values other than 0 and 1 (a probability map, 255 for occupied) are refused, not
    // guessed: the message says where (this search makes temporaries; the check above none).
    const py::object np = py::module_::import("numpy");
    const py::object flat = array.attr("ravel")("F");
    const py::object bad = np.attr("flatnonzero")(
        np.attr("logical_or")(np.attr("less")(flat, 0), np.attr("greater")(flat, 1)));
    const auto first = bad.attr("__getitem__")(0).cast<std::size_t>();
    const Voxel v = grid.voxelOfIndex(first);
    const py::object value = flat.attr("__getitem__")(static_cast<py::ssize_t>(first));
    throwInputError("from_numpy: cells must be 0 (free) or 1 (occupied), got ",
                    std::string(py::str(value)), " at (", v.x, ", ", v.y, ", ", v.z, ")");
  }
  const auto cells = py::array_t<std::uint8_t, py::array::f_style | py::array::forcecast>::ensure(
      array.attr("astype")("uint8", py::arg("order") = "F", py::arg("copy") = false));
  VOXROAD_ASSERT(static_cast<std::size_t>(cells.size()) == grid.size(), "cell count");
  std::memcpy(grid.cells().data(), cells.data(), grid.size());
}

PyGrid fromNumpy(const py::array& array, double resolution_m, const std::vector<double>& corner_m) {
  if (corner_m.size() != 3) {
    throwInputError("from_numpy: corner_m needs 3 numbers (x, y, z), got ", corner_m.size());
  }
  const Vec3i dims = mapDims(array);
  PyGrid g{OccupancyGrid(dims.x(), dims.y(), dims.z(), resolution_m,
                         Vec3(corner_m[0], corner_m[1], corner_m[2])),
           "numpy array", UnknownPolicy::kOccupied};
  if (array.ndim() == 2) g.grid.markPlanar();
  copyCells(array, g.grid);
  return g;
}

// The cells as a read-only uint8 array of shape (nx, ny, nz) ((nx, ny) on a 2D map), x fastest
// (Fortran order): a view of the grid's memory, kept alive by `owner`.
py::array cellsView(const py::object& owner) {
  const OccupancyGrid& grid = owner.cast<const PyGrid&>().grid;
  const auto nx = static_cast<py::ssize_t>(grid.nx());
  const auto ny = static_cast<py::ssize_t>(grid.ny());
  std::vector<py::ssize_t> shape = {nx, ny};
  std::vector<py::ssize_t> strides = {1, nx};
  if (!grid.frame().isPlanar()) {
    shape.push_back(grid.nz());
    strides.push_back(nx * ny);
  }
  py::array view(py::dtype::of<std::uint8_t>(), shape, strides, grid.cells().data(), owner);
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

std::optional<MapFormat> formatOf(const std::optional<std::string>& name) {
  if (!name) return std::nullopt;
  const std::optional<MapFormat> f = parseMapFormat(*name);
  if (!f) {
    throwInputError("format: unknown format '", *name,
                    "' (nrrd | floorplan | movingai | octomap | pointcloud | mesh)");
  }
  return f;
}

PyGrid readMapFile(const std::string& path, const std::optional<std::string>& format,
                   double resolution_m, const std::string& unknown, bool planar, double height_m,
                   bool floor, bool ceiling, int crop_margin, std::uint64_t max_voxels,
                   const std::optional<std::vector<double>>& crop_m, bool fill) {
  MapReadOptions o;
  o.format = formatOf(format);
  o.resolution_m = resolution_m;
  o.unknown = parseUnknownPolicy(unknown, "unknown");
  if (crop_m) {
    if (crop_m->size() != 6) throwInputError("crop_m: expected 6 numbers x0 y0 z0 x1 y1 z1");
    const std::vector<double>& c = *crop_m;
    o.crop_m = AlignedBox{Vec3(c[0], c[1], c[2]), Vec3(c[3], c[4], c[5])};
  }
  o.floorplan_planar = planar;
  o.floorplan_height_m = height_m;
  o.floorplan_floor = floor;
  o.floorplan_ceiling = ceiling;
  o.movingai_margin_voxels = crop_margin;
  o.max_voxels = max_voxels;
  o.mesh_fill_closed = fill;
  std::vector<std::string> warnings;
  o.on_warning = [&warnings](const std::string& w) { warnings.push_back(w); };
  std::optional<OccupancyGrid> grid;
  readingCall(path, [&] {
    py::gil_scoped_release release;
    grid.emplace(readMap(path, o));
  });
  const py::object warn = py::module_::import("warnings").attr("warn");
  for (const std::string& w : warnings)
    warn(w, py::module_::import("builtins").attr("RuntimeWarning"), 2);
  return PyGrid{std::move(*grid), path, o.unknown};
}

}  // namespace

void bindGrid(py::module_& m) {
  py::class_<PyGrid>(m, "OccupancyGrid",
                     "A dense occupancy map: voxel (i, j, k) spans [corner + (i, j, k) * res, "
                     "corner + (i + 1, j + 1, k + 1) * res); 0 free, 1 occupied; outside the map "
                     "counts as occupied (docs/formats.md).")
      .def_static("from_numpy", &fromNumpy, py::arg("array"), py::arg("resolution_m"),
                  py::arg("corner_m") = std::vector<double>{0.0, 0.0, 0.0},
                  "A map from a bool or integer array of 0 (free) and 1 (occupied): shape (nx, "
                  "ny, nz), array[i, j, k] is voxel (i, j, k); a 2D array (nx, ny) is a 2D map "
                  "of one layer. The cells are copied once (numpy converts to uint8 in x-fastest "
                  "order only when the array is not so already). Raises ValueError for other "
                  "values, dtypes or shapes, or a resolution or corner out of range.")
      .def("to_numpy", &cellsView,
           "The cells as a read-only uint8 array of shape (nx, ny, nz), or (nx, ny) for a 2D "
           "map, in x-fastest (Fortran) order: a view of the map's memory, no copy. "
           "numpy.array(grid.to_numpy()) makes a writable copy.")
      .def_property_readonly(
          "shape",
          [](const PyGrid& g) { return py::make_tuple(g.grid.nx(), g.grid.ny(), g.grid.nz()); },
          "(nx, ny, nz) voxels; nz = 1 for a 2D map")
      .def_property_readonly(
          "resolution_m", [](const PyGrid& g) { return g.grid.resolutionM(); }, "voxel edge (m)")
      .def_property_readonly(
          "corner_m",
          [](const PyGrid& g) {
            const Vec3& c = g.grid.cornerM();
            return py::make_tuple(c.x(), c.y(), c.z());
          },
          "world position of voxel (0, 0, 0)'s lower corner (m)")
      .def_property_readonly(
          "is_planar", [](const PyGrid& g) { return g.grid.frame().isPlanar(); },
          "a 2D map (one layer; points may be given as X Y)")
      .def_property_readonly("free_voxels", [](const PyGrid& g) { return g.grid.countFree(); })
      .def_readonly("source", &PyGrid::source, "the file it was read from, or what made it")
      .def("__repr__", [](const PyGrid& g) {
        return "<voxroad.OccupancyGrid " + std::to_string(g.grid.nx()) + " x " +
               std::to_string(g.grid.ny()) + " x " + std::to_string(g.grid.nz()) + " of " +
               std::string(py::str(py::float_(g.grid.resolutionM()))) + " m" +
               (g.grid.frame().isPlanar() ? " (2D)" : "") + " from " + g.source + ">";
      });

  const MapReadOptions d;
  m.def("read_map", &readMapFile, py::arg("path"), py::kw_only(),
        py::arg("format") = std::optional<std::string>(), py::arg("resolution_m") = d.resolution_m,
        py::arg("unknown") = std::string(toString(d.unknown)),
        py::arg("planar") = d.floorplan_planar, py::arg("height_m") = d.floorplan_height_m,
        py::arg("floor") = d.floorplan_floor, py::arg("ceiling") = d.floorplan_ceiling,
        py::arg("crop_margin") = d.movingai_margin_voxels, py::arg("max_voxels") = d.max_voxels,
        py::arg("crop_m") = std::optional<std::vector<double>>(), py::arg("fill") = false,
        "Reads a map as `voxroad build MAP` does, by extension or `format` (nrrd | floorplan | "
        "movingai | octomap | pointcloud | mesh). Options (each only for the formats that use "
        "it; setting one for another format is a ValueError): resolution_m (--resolution; 0: "
        "the file's own), unknown ('occupied' | 'free'), planar (--2d: a floor plan as a 2D "
        "map), height_m (--extrusion-height), floor / ceiling (False: --no-floor / "
        "--no-ceiling), crop_margin (MovingAI, voxels; -1 none), max_voxels, crop_m (x0 y0 z0 "
        "x1 y1 z1, metres), fill (meshes). The readers' warnings are RuntimeWarnings. Raises "
        "OSError for a file that cannot be read, ValueError for bad content or options. "
        "Releases the GIL while reading.");
  m.def(
      "forest_map",
      [](std::uint64_t seed) {
        ForestOptions o;
        o.seed = seed;
        return PyGrid{generateForest(o), "forest_seed_" + std::to_string(seed),
                      UnknownPolicy::kOccupied};
      },
      py::arg("seed") = 0,
      "The built-in forest map of `voxroad build` without a map (50 x 12 x 12 m, 0.3 m voxels, "
      "400 obstacle cubes; --forest-seed).");
}

}  // namespace voxroad::python
