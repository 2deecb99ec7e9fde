# The Python module `voxroad` (pybind11 + numpy; docs/python.md): the package folder
# python/voxroad with its compiled part _voxroad, laid out in the build tree as it is installed,
# so that PYTHONPATH=<build>/python imports it.
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/voxroad)
pybind11_add_module(voxroad_python MODULE
  src/module.cpp
  src/grid_bindings.cpp
  src/roadmap_bindings.cpp
  src/plan_bindings.cpp
)
set_target_properties(voxroad_python PROPERTIES OUTPUT_NAME _voxroad
                      LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(voxroad_python PRIVATE voxroad::maps voxroad::roadmap voxroad::plan
                                             voxroad::export voxroad_internal)
target_compile_definitions(voxroad_python PRIVATE VOXROAD_PYTHON_VERSION="${PROJECT_VERSION}")

set(package_files __init__.py _voxroad.pyi py.typed)
foreach(file ${package_files})
  configure_file(voxroad/${file} ${package_dir}/${file} COPYONLY)
endforeach()

# Installed into the interpreter's site-packages under the install prefix (site_dir.py), or
# VOXROAD_PYTHON_INSTALL_DIR; a folder under the prefix is kept relative to it, so that
# `cmake --install --prefix P` moves it along.
if(NOT VOXROAD_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/site_dir.py ${CMAKE_INSTALL_PREFIX}
    OUTPUT_VARIABLE site_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
  file(RELATIVE_PATH relative_site_dir ${CMAKE_INSTALL_PREFIX} ${site_dir})
  if(NOT relative_site_dir MATCHES "^\\.\\.")
    set(site_dir ${relative_site_dir})
  endif()
  set(VOXROAD_PYTHON_INSTALL_DIR ${site_dir} CACHE PATH
      "Folder the Python package voxroad is installed into, absolute or relative to the install prefix (default: the interpreter's site-packages under CMAKE_INSTALL_PREFIX)")
endif()
install(TARGETS voxroad_python LIBRARY DESTINATION ${VOXROAD_PYTHON_INSTALL_DIR}/voxroad)
list(TRANSFORM package_files PREPEND voxroad/)
install(FILES ${package_files} DESTINATION ${VOXROAD_PYTHON_INSTALL_DIR}/voxroad)
