# Optional map readers with heavy dependencies (OctoMap, PCL, assimp): targets voxroad_io_octomap,
# voxroad_io_pcl, voxroad_io_mesh.
#
# Each reader is its own library linking voxroad::io PUBLIC and its dependency PRIVATE; no public
# header includes an OctoMap, PCL or assimp header. When a dependency is missing (or the option is OFF)
# the target is skipped with a status message and the rest of voxroad builds as usual.
# VOXROAD_HAVE_OCTOMAP / VOXROAD_HAVE_PCL / VOXROAD_HAVE_ASSIMP (ON/OFF) tell voxroadConfig.cmake which were built.

option(VOXROAD_WITH_OCTOMAP "Build voxroad::io_octomap (OctoMap .bt/.ot reader) if OctoMap is found" ON)
option(VOXROAD_WITH_PCL "Build voxroad::io_pcl (PCD/PLY point cloud reader) if PCL is found" ON)
option(VOXROAD_WITH_ASSIMP "Build voxroad::io_mesh (DAE/OBJ/STL mesh reader) if assimp is found" ON)

set(VOXROAD_HAVE_OCTOMAP OFF)
set(VOXROAD_HAVE_PCL OFF)
set(VOXROAD_HAVE_ASSIMP OFF)

# ---- voxroad::io_octomap ----
if(VOXROAD_WITH_OCTOMAP)
  find_package(octomap QUIET)
  # OctoMap >= 1.8 exports the imported target `octomap` (it links `octomath`).
  if(octomap_FOUND AND TARGET octomap)
    add_library(voxroad_io_octomap src/io/octomap_reader.cpp)
    add_library(voxroad::io_octomap ALIAS voxroad_io_octomap)
    set_target_properties(voxroad_io_octomap PROPERTIES EXPORT_NAME io_octomap
      OUTPUT_NAME voxroad_io_octomap POSITION_INDEPENDENT_CODE ON)
    target_link_libraries(voxroad_io_octomap PUBLIC voxroad_io
      PRIVATE octomap $<BUILD_INTERFACE:voxroad_internal>)
    install(TARGETS voxroad_io_octomap EXPORT voxroadTargets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
      RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    set(VOXROAD_HAVE_OCTOMAP ON)
    message(STATUS "voxroad: building voxroad::io_octomap (OctoMap ${octomap_VERSION})")
  else()
    message(STATUS "voxroad: OctoMap (with its CMake target 'octomap') not found, skipping "
                   "voxroad::io_octomap "
                   "(install liboctomap-dev, or set -DVOXROAD_WITH_OCTOMAP=OFF)")
  endif()
else()
  message(STATUS "voxroad: VOXROAD_WITH_OCTOMAP is OFF, skipping voxroad::io_octomap")
endif()

# ---- voxroad::io_pcl ----
# PCL's config looks up many optional libraries; voxroad_find_pcl() keeps its variables out of
# this scope and disables its VTK lookup (only PCL's viewers use VTK; the reader needs just
# libpcl_io, and Debian 12's VTK config fails in projects without MPI::MPI_C).
function(voxroad_find_pcl)
  set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
  find_package(PCL 1.13 QUIET COMPONENTS common io)
  if(PCL_FOUND AND TARGET pcl_common AND TARGET pcl_io)
    set(VOXROAD_PCL_FOUND TRUE PARENT_SCOPE)
    set(VOXROAD_PCL_VERSION ${PCL_VERSION} PARENT_SCOPE)
  else()
    set(VOXROAD_PCL_FOUND FALSE PARENT_SCOPE)
  endif()
endfunction()

if(VOXROAD_WITH_PCL)
  voxroad_find_pcl()
  if(VOXROAD_PCL_FOUND)
    add_library(voxroad_io_pcl src/io/pointcloud_reader.cpp src/io/point_cloud_files.cpp)
    add_library(voxroad::io_pcl ALIAS voxroad_io_pcl)
    set_target_properties(voxroad_io_pcl PROPERTIES EXPORT_NAME io_pcl
      OUTPUT_NAME voxroad_io_pcl POSITION_INDEPENDENT_CODE ON)
    # The target reads PCD and PLY with its own parsers (src/io/point_cloud_files.hpp: PCL
    # 1.13's corrupt their heap on malformed files); PCL is what its tests compare them with.
    target_link_libraries(voxroad_io_pcl PUBLIC voxroad_io
      PRIVATE $<BUILD_INTERFACE:voxroad_internal>)
    install(TARGETS voxroad_io_pcl EXPORT voxroadTargets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
      RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    set(VOXROAD_HAVE_PCL ON)
    message(STATUS "voxroad: building voxroad::io_pcl (PCL ${VOXROAD_PCL_VERSION})")
  else()
    message(STATUS "voxroad: PCL >= 1.13 (common, io) not found, skipping voxroad::io_pcl "
                   "(install libpcl-dev, or set -DVOXROAD_WITH_PCL=OFF)")
  endif()
else()
  message(STATUS "voxroad: VOXROAD_WITH_PCL is OFF, skipping voxroad::io_pcl")
endif()

# ---- voxroad::io_mesh ----
if(VOXROAD_WITH_ASSIMP)
  find_package(assimp QUIET)
  # assimp >= 5 exports the imported target assimp::assimp.
  if(assimp_FOUND AND TARGET assimp::assimp)
    add_library(voxroad_io_mesh src/io/mesh_reader.cpp)
    add_library(voxroad::io_mesh ALIAS voxroad_io_mesh)
    set_target_properties(voxroad_io_mesh PROPERTIES EXPORT_NAME io_mesh
      OUTPUT_NAME voxroad_io_mesh POSITION_INDEPENDENT_CODE ON)
    target_link_libraries(voxroad_io_mesh PUBLIC voxroad_io
      PRIVATE assimp::assimp $<BUILD_INTERFACE:voxroad_internal>)
    install(TARGETS voxroad_io_mesh EXPORT voxroadTargets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
      RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    set(VOXROAD_HAVE_ASSIMP ON)
    message(STATUS "voxroad: building voxroad::io_mesh (assimp ${assimp_VERSION})")
  else()
    message(STATUS "voxroad: assimp (with its CMake target 'assimp::assimp') not found, skipping "
                   "voxroad::io_mesh (install libassimp-dev, or set -DVOXROAD_WITH_ASSIMP=OFF)")
  endif()
else()
  message(STATUS "voxroad: VOXROAD_WITH_ASSIMP is OFF, skipping voxroad::io_mesh")
endif()

# ---- Tests: the backend test programs write their inputs with OctoMap's / PCL's own API ----
# tests/CMakeLists.txt links them to voxroad::io_octomap / voxroad::io_pcl only, which carry the
# dependency as link-only (PRIVATE); give the test programs the dependency's headers too, once
# they exist (deferred to the end of the top-level CMakeLists.txt). CMake < 3.19 has no deferred
# calls: the readers then pass the dependency to in-tree users (build tree only).
function(voxroad_link_backend_tests)
  if(TARGET voxroad_io_octomap_tests)
    target_link_libraries(voxroad_io_octomap_tests PRIVATE octomap)
  endif()
  if(TARGET voxroad_io_pcl_tests)
    target_link_libraries(voxroad_io_pcl_tests PRIVATE pcl_common pcl_io)
  endif()
endfunction()

if(BUILD_TESTING AND (VOXROAD_HAVE_OCTOMAP OR VOXROAD_HAVE_PCL))
  if(CMAKE_VERSION VERSION_GREATER_EQUAL 3.19)
    cmake_language(DEFER CALL voxroad_link_backend_tests)
  else()
    if(VOXROAD_HAVE_OCTOMAP)
      target_link_libraries(voxroad_io_octomap INTERFACE $<BUILD_INTERFACE:octomap>)
    endif()
    if(VOXROAD_HAVE_PCL)
      target_link_libraries(voxroad_io_pcl INTERFACE $<BUILD_INTERFACE:pcl_common>
                                                     $<BUILD_INTERFACE:pcl_io>)
    endif()
  endif()
endif()
