// The module `voxroad._voxroad`, re-exported by the package `voxroad` (python/voxroad).
#include <pybind11/pybind11.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "bindings.hpp"
#include "voxroad/error.hpp"

namespace voxroad::python {

void throwFileOrValueError(const std::string& path, bool reading, const std::string& message) {
  int error = 0;
  if (reading) {
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in) error = errno != 0 ? errno : ENOENT;
  } else {
    // A write fails for the file's sake only (the caller checked the content): the folder's
    // errno when it is not writable, else EIO.
    const std::filesystem::path parent = std::filesystem::absolute(path).parent_path();
    error = ::access(parent.c_str(), W_OK) != 0 ? errno : EIO;
  }
  if (error == 0) throw py::value_error(message);
  // OSError(errno, message, filename) picks the subclass of the errno (FileNotFoundError, ...).
  PyObject* args = Py_BuildValue("(iss)", error, message.c_str(), path.c_str());
  PyErr_SetObject(PyExc_OSError, args);
  Py_XDECREF(args);
  throw py::error_already_set();
}

}  // namespace voxroad::python

PYBIND11_MODULE(_voxroad, m) {
  namespace vp = voxroad::python;
  m.doc() =
      "voxroad: roadmaps of convex free-space regions of 3D occupancy maps, and planning through "
      "them (docs/python.md).";
  m.attr("__version__") = VOXROAD_PYTHON_VERSION;
  // Bad input anywhere (an option value, a point outside the map) is a ValueError with the
  // library's message; the file functions turn unreadable files into OSError first.
  pybind11::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const voxroad::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  vp::bindGrid(m);
  vp::RoadmapClass roadmap = vp::bindRoadmap(m);
  vp::bindPlan(m, roadmap);
}
