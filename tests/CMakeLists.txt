find_package(GTest REQUIRED)
include(GoogleTest)

set(VOXROAD_SHARED_MAPS_DIR "${PROJECT_SOURCE_DIR}/../shared/maps" CACHE PATH
    "Folder of the shared real and benchmark maps (tests that need it skip when absent)")

# One test executable per source folder: tests/<folder>/*_test.cpp.
function(voxroad_add_test_folder folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  set(target voxroad_${folder}_tests)
  add_executable(${target} ${sources})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARGN} GTest::gtest_main voxroad_warnings)
  target_compile_definitions(${target} PRIVATE
    VOXROAD_SHARED_MAPS_DIR="${VOXROAD_SHARED_MAPS_DIR}"
    VOXROAD_PROJECT_MAPS_DIR="${PROJECT_SOURCE_DIR}/maps")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60)
endfunction()

voxroad_add_test_folder(grid voxroad::core)
voxroad_add_test_folder(geometry voxroad::core)
voxroad_add_test_folder(io voxroad::io)
voxroad_add_test_folder(decomp voxroad::io)
voxroad_add_test_folder(cover voxroad::roadmap voxroad::io)
voxroad_add_test_folder(graph voxroad::roadmap voxroad::io)
voxroad_add_test_folder(roadmap voxroad::roadmap voxroad::io)
if(TARGET voxroad_io_octomap)
  voxroad_add_test_folder(io_octomap voxroad::io_octomap)
endif()
if(TARGET voxroad_io_pcl)
  voxroad_add_test_folder(io_pcl voxroad::io_pcl)
endif()
if(TARGET voxroad_export)
  voxroad_add_test_folder(export voxroad::export voxroad::roadmap voxroad::io)
endif()

# consumer_find_package: install voxroad into a private prefix in the build tree, then
# configure, build and run tests/consumer against it with find_package(voxroad).
add_test(NAME consumer_find_package
  COMMAND "${CMAKE_COMMAND}"
    "-DVOXROAD_BINARY_DIR=${PROJECT_BINARY_DIR}"
    "-DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer"
    "-DCONSUMER_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer"
    "-DCONSUMER_PREFIX=${CMAKE_CURRENT_BINARY_DIR}/consumer-prefix"
    "-DCONSUMER_CONFIG=$<CONFIG>"
    "-DCONSUMER_GENERATOR=${CMAKE_GENERATOR}"
    "-DCONSUMER_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake")
set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600 LABELS consumer)
