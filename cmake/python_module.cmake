# The Python module (python/, docs/python.md), built when pybind11, the Python headers and numpy
# are found for the interpreter: by default Debian's /usr/bin/python3, the one that Debian's
# python3-numpy and pybind11-dev serve (the first python3 on the PATH may be another, without
# numpy). -DPython3_EXECUTABLE=/path/to/python builds for another interpreter.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the voxroad module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG QUIET)
set(numpy_found FALSE)
if(Python3_Interpreter_FOUND)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy"
                  RESULT_VARIABLE numpy_status OUTPUT_QUIET ERROR_QUIET)
  if(numpy_status EQUAL 0)
    set(numpy_found TRUE)
  endif()
endif()
if(Python3_Development.Module_FOUND AND pybind11_FOUND AND numpy_found AND TARGET voxroad_export)
  add_subdirectory(python)
  message(STATUS "voxroad Python module: for ${Python3_EXECUTABLE} (${Python3_VERSION})")
else()
  message(STATUS "voxroad Python module not built: it needs pybind11 (Debian pybind11-dev), the "
                 "Python headers (python3-dev) and numpy (python3-numpy) for "
                 "'${Python3_EXECUTABLE}'")
endif()
