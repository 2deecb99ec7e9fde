cmake_minimum_required(VERSION 3.16)
project(voxroad VERSION 0.2.0 LANGUAGES CXX)

option(VOXROAD_BUILD_APPS "Build the voxroad command-line tool" ON)
option(VOXROAD_BUILD_BENCHMARKS "Build benchmark programs" ON)
option(VOXROAD_BUILD_PYTHON "Build the Python module voxroad when pybind11 and numpy are found (docs/python.md)" ON)
option(VOXROAD_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang; scripts/fuzz.sh)" OFF)
include(CTest)  # provides BUILD_TESTING (ON by default)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(VOXROAD_CCACHE ccache)
if(VOXROAD_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${VOXROAD_CCACHE})
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(Libdeflate REQUIRED)  # reading roadmap sections (docs/roadmap-format.md)
find_package(PNG REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)

# Build settings of voxroad's own targets only (no global flags): warnings (errors in CI) and
# the internal headers under src/ (src/internal/ and each stage's own), which are not installed.
option(VOXROAD_WARNINGS_AS_ERRORS "Treat warnings of voxroad's own targets as errors" OFF)
add_library(voxroad_internal INTERFACE)
target_compile_options(voxroad_internal INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${VOXROAD_WARNINGS_AS_ERRORS}>:-Werror>)
target_include_directories(voxroad_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)

# ---- voxroad::core: grid, geometry, decomposition (Eigen only) ----
add_library(voxroad_core
  src/grid/occupancy_grid.cpp
  src/grid/voxel_frame.cpp
  src/grid/distance_transform.cpp
  src/grid/robot_body.cpp
  src/grid/unknown_policy.cpp
  src/internal/atomic_file.cpp
  src/grid/forest_generator.cpp
  src/grid/voxel_astar.cpp
  src/grid/free_components.cpp
  src/grid/occupancy_bits.cpp
  src/grid/voxel_runs.cpp
  src/geometry/hpolytope.cpp
  src/geometry/lp.cpp
  src/geometry/lattice_volume.cpp
  src/decomp/convex_grid.cpp
  src/decomp/region.cpp
  src/decomp/region_checks.cpp
  src/decomp/safe_corridor.cpp
)
add_library(voxroad::core ALIAS voxroad_core)
set_target_properties(voxroad_core PROPERTIES EXPORT_NAME core OUTPUT_NAME voxroad_core
                                              POSITION_INDEPENDENT_CODE ON)
target_compile_features(voxroad_core PUBLIC cxx_std_17)
configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/voxroad/version.hpp @ONLY)
target_include_directories(voxroad_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(voxroad_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:voxroad_internal>)

# ---- voxroad::roadmap: cover, region graph, roadmap file (adds Boost.Graph, header-only; zlib,
# libdeflate) ----
add_library(voxroad_roadmap
  src/cover/cover.cpp
  src/cover/cover_bound.cpp
  src/cover/tile_bytes.cpp
  src/graph/region_graph.cpp
  src/graph/region_locator.cpp
  src/roadmap/roadmap.cpp
  src/roadmap/file_codec.cpp
  src/roadmap/roadmap_file.cpp
  src/roadmap/roadmap_file_v4.cpp
  src/roadmap/build_roadmap.cpp
)
add_library(voxroad::roadmap ALIAS voxroad_roadmap)
set_target_properties(voxroad_roadmap PROPERTIES EXPORT_NAME roadmap OUTPUT_NAME voxroad_roadmap
                                                 POSITION_INDEPENDENT_CODE ON)
target_link_libraries(voxroad_roadmap PUBLIC voxroad_core Boost::headers
                                      PRIVATE ZLIB::ZLIB Libdeflate::Libdeflate
                                              $<BUILD_INTERFACE:voxroad_internal>)

# ---- voxroad::plan: queries on a roadmap (end points, region search, refinement; no OMPL) ----
add_library(voxroad_plan
  src/plan/segment_check.cpp
  src/plan/query_ends.cpp
  src/plan/region_corridor.cpp
  src/plan/query_run.cpp
  src/plan/refinement.cpp
  src/plan/region_search.cpp
  src/plan/roadmap_query.cpp
  src/plan/straight_paths.cpp
)
add_library(voxroad::plan ALIAS voxroad_plan)
set_target_properties(voxroad_plan PROPERTIES EXPORT_NAME plan OUTPUT_NAME voxroad_plan
                                              POSITION_INDEPENDENT_CODE ON)
target_link_libraries(voxroad_plan PUBLIC voxroad_roadmap PRIVATE $<BUILD_INTERFACE:voxroad_internal>)

# ---- voxroad::io: map and path readers/writers ----
add_library(voxroad_io
  src/io/nrrd.cpp
  src/io/path_csv.cpp
  src/io/query_csv.cpp
  src/io/floorplan.cpp
  src/io/movingai.cpp
  src/io/png_writer.cpp
  src/io/read_map.cpp
)
add_library(voxroad::io ALIAS voxroad_io)
set_target_properties(voxroad_io PROPERTIES EXPORT_NAME io OUTPUT_NAME voxroad_io
                                            POSITION_INDEPENDENT_CODE ON)
target_link_libraries(voxroad_io PUBLIC voxroad_core PRIVATE ZLIB::ZLIB PNG::PNG yaml-cpp
                                        $<BUILD_INTERFACE:voxroad_internal>)

include(cmake/optional_backends.cmake)

# ---- voxroad::maps: readMap over every reader this build has ----
add_library(voxroad_maps src/io/linked_readers.cpp)
add_library(voxroad::maps ALIAS voxroad_maps)
set_target_properties(voxroad_maps PROPERTIES EXPORT_NAME maps OUTPUT_NAME voxroad_maps
                                              POSITION_INDEPENDENT_CODE ON)
target_link_libraries(voxroad_maps PUBLIC voxroad_io PRIVATE $<BUILD_INTERFACE:voxroad_internal>)
foreach(backend io_octomap io_pcl io_mesh)
  if(TARGET voxroad_${backend})
    string(TOUPPER ${backend} upper)
    target_link_libraries(voxroad_maps PUBLIC voxroad_${backend})
    target_compile_definitions(voxroad_maps PRIVATE VOXROAD_HAVE_${upper}=1)
  endif()
endforeach()
include(cmake/export_target.cmake)
include(cmake/ompl_target.cmake)

if(VOXROAD_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(VOXROAD_BUILD_PYTHON)
  include(cmake/python_module.cmake)
endif()

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# ---- install and package config: find_package(voxroad) ----
include(CMakePackageConfigHelpers)
install(TARGETS voxroad_core voxroad_roadmap voxroad_plan voxroad_io voxroad_maps
  EXPORT voxroadTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Headers of optional targets are installed only with their target.
set(skipped_headers)
foreach(pair "OMPL;ompl_planner.hpp" "OCTOMAP;octomap_reader.hpp"
             "PCL;pointcloud_reader.hpp" "ASSIMP;mesh_reader.hpp")
  list(GET pair 0 backend)
  list(GET pair 1 header)
  if(NOT VOXROAD_HAVE_${backend})
    list(APPEND skipped_headers PATTERN ${header} EXCLUDE)
  endif()
endforeach()
if(NOT TARGET voxroad_export)
  list(APPEND skipped_headers PATTERN export EXCLUDE)
endif()
install(DIRECTORY include/voxroad DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} ${skipped_headers})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/voxroad/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/voxroad)
install(EXPORT voxroadTargets NAMESPACE voxroad:: FILE voxroadTargets.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/voxroad)
configure_package_config_file(cmake/voxroadConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/voxroadConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/voxroad)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/voxroadConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/voxroadConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/voxroadConfigVersion.cmake cmake/FindLibdeflate.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/voxroad)
