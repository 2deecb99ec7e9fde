// The module `voxroad._voxroad`, re-exported by the package `voxroad` (python/voxroad).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "bindings.hpp"
#include "voxroad/error.hpp"

namespace voxroad::python {

void throwOSError(int error_number, const std::string& message, const std::string& path) {
  // OSError(errno, message, filename) picks the subclass of the errno. Texts that are not
  // UTF-8 (a file name) are decoded as the file system does.
  py::object os_error = py::reinterpret_borrow<py::object>(PyExc_OSError);
  py::object text = py::reinterpret_steal<py::object>(
      PyUnicode_DecodeUTF8(message.data(), static_cast<py::ssize_t>(message.size()), "replace"));
  py::object name = py::reinterpret_steal<py::object>(
      PyUnicode_DecodeFSDefaultAndSize(path.data(), static_cast<py::ssize_t>(path.size())));
  if (!text || !name) throw py::error_already_set();
  const py::object error = os_error(error_number, text, name);
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(error.ptr())), error.ptr());
  throw py::error_already_set();
}

void throwReadError(const std::string& path, const std::string& message) {
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (in) throw py::value_error(message);
  throwOSError(errno != 0 ? errno : ENOENT, message, path);
}

}  // namespace voxroad::python

PYBIND11_MODULE(_voxroad, m) {
  namespace vp = voxroad::python;
  m.doc() =
      "voxroad: roadmaps of convex free-space regions of 3D occupancy maps, and planning through "
      "them (docs/python.md).";
  m.attr("__version__") = VOXROAD_PYTHON_VERSION;
  // pybind11 looks numpy's C API up once, on the first array, inside a function-local static:
  // made first from two threads that released the GIL, the lookup (which takes the GIL) and
  // the static's guard deadlock. One array now makes it before any thread can.
  (void)pybind11::array_t<double>(0);
  // A file that cannot be opened, read or written is an OSError; other bad input (an option
  // value, a point outside the map, a corrupt file) a ValueError, with the library's message.
  pybind11::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const voxroad::FileError& e) {
      try {
        vp::throwOSError(e.errorNumber() != 0 ? e.errorNumber() : EIO, e.what(), e.path());
      } catch (pybind11::error_already_set& set) {
        set.restore();
      }
    } catch (const voxroad::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  vp::bindGrid(m);
  vp::RoadmapClass roadmap = vp::bindRoadmap(m);
  vp::bindPlan(m, roadmap);
}
