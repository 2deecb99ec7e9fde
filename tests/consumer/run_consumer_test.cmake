# ctest `consumer_find_package`: installs the built voxroad into a private prefix, then
# configures, builds and runs tests/consumer against it with find_package(voxroad).
# Nothing outside the build tree is used or needed (no install in /usr/local).
#
# Run as: cmake -DVOXROAD_BINARY_DIR=... -DCONSUMER_SOURCE_DIR=... -DCONSUMER_WORK_DIR=...
#               -DCONSUMER_PREFIX=... [-DCONSUMER_CONFIG=Release] [-DCONSUMER_GENERATOR=...]
#               [-DCONSUMER_CXX_COMPILER=...] [-DEXPECT_PCL_MODULE=1]
#               [-DEXPECT_PLAN_MODULE=1] -P run_consumer_test.cmake
cmake_minimum_required(VERSION 3.16)

foreach(var VOXROAD_BINARY_DIR CONSUMER_SOURCE_DIR CONSUMER_WORK_DIR CONSUMER_PREFIX)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer_test.cmake: -D${var}=... is required")
  endif()
endforeach()

set(config_args "")
if(CONSUMER_CONFIG)
  set(config_args --config "${CONSUMER_CONFIG}")
endif()

# Runs one step; stops the test with the step's name, command and output when it fails.
function(run_step name)
  message(STATUS "consumer test: ${name}")
  execute_process(COMMAND ${ARGN}
    RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "consumer test: step '${name}' FAILED (exit ${result})\n"
                        "command: ${cmd}\n--- stdout ---\n${out}\n--- stderr ---\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

# Start from nothing so a stale install or build cannot hide a packaging bug.
file(REMOVE_RECURSE "${CONSUMER_PREFIX}" "${CONSUMER_WORK_DIR}")

# (a) install the built project into the private prefix.
run_step("install voxroad into ${CONSUMER_PREFIX}"
  "${CMAKE_COMMAND}" --install "${VOXROAD_BINARY_DIR}" --prefix "${CONSUMER_PREFIX}"
  ${config_args})

# (b) configure the consumer against that prefix only.
set(configure_args
  -S "${CONSUMER_SOURCE_DIR}" -B "${CONSUMER_WORK_DIR}"
  "-DCMAKE_PREFIX_PATH=${CONSUMER_PREFIX}"
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
if(CONSUMER_GENERATOR)
  list(APPEND configure_args -G "${CONSUMER_GENERATOR}")
endif()
if(CONSUMER_CXX_COMPILER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER=${CONSUMER_CXX_COMPILER}")
endif()
if(CONSUMER_CONFIG)
  list(APPEND configure_args "-DCMAKE_BUILD_TYPE=${CONSUMER_CONFIG}")
endif()
run_step("configure tests/consumer" "${CMAKE_COMMAND}" ${configure_args})

# The package must come from the private prefix, not from an install elsewhere.
file(STRINGS "${CONSUMER_WORK_DIR}/CMakeCache.txt" voxroad_dir_line REGEX "^voxroad_DIR:")
string(REGEX REPLACE "^voxroad_DIR:[^=]*=" "" found_dir "${voxroad_dir_line}")
get_filename_component(found_dir "${found_dir}" REALPATH)
get_filename_component(prefix_real "${CONSUMER_PREFIX}" REALPATH)
string(FIND "${found_dir}/" "${prefix_real}/" at)
if(NOT at EQUAL 0)
  message(FATAL_ERROR "consumer test: find_package(voxroad) used '${found_dir}', "
                      "not the private prefix '${prefix_real}'")
endif()

# (c) build it.
run_step("build tests/consumer" "${CMAKE_COMMAND}" --build "${CONSUMER_WORK_DIR}" ${config_args})

# (d) run it (single-config generators put it in the build dir, multi-config in <config>/).
set(exe "")
foreach(candidate "${CONSUMER_WORK_DIR}/voxroad_consumer"
                  "${CONSUMER_WORK_DIR}/${CONSUMER_CONFIG}/voxroad_consumer"
                  "${CONSUMER_WORK_DIR}/voxroad_consumer.exe"
                  "${CONSUMER_WORK_DIR}/${CONSUMER_CONFIG}/voxroad_consumer.exe")
  if(NOT exe AND EXISTS "${candidate}" AND NOT IS_DIRECTORY "${candidate}")
    set(exe "${candidate}")
  endif()
endforeach()
if(NOT exe)
  message(FATAL_ERROR "consumer test: built voxroad_consumer not found in ${CONSUMER_WORK_DIR}")
endif()
run_step("run voxroad_consumer" "${exe}" "${CONSUMER_WORK_DIR}")
if(NOT step_output MATCHES "voxroad consumer: .*: ok")
  message(FATAL_ERROR "consumer test: unexpected output of ${exe}:\n${step_output}")
endif()
set(consumer_output "${step_output}")

# Runs the installed tool with ARGN if its module `file` was installed, and checks that the
# output matches `regex`; fails if the module was built (`expected`) but not installed.
function(run_installed_tool name file expected regex)
  file(GLOB module "${CONSUMER_PREFIX}/lib*/voxroad/${file}")
  if(expected AND NOT module)
    message(FATAL_ERROR "consumer test: ${file} was built but not installed "
                        "in ${CONSUMER_PREFIX}/lib*/voxroad")
  endif()
  if(module)
    run_step("${name}" "${CONSUMER_PREFIX}/bin/voxroad" ${ARGN})
    if(NOT step_output MATCHES "${regex}")
      message(FATAL_ERROR "consumer test: unexpected output of '${name}':\n${step_output}")
    endif()
  endif()
endfunction()

# (e) the installed tool finds its installed modules: a point cloud, `bench plan`.
run_installed_tool("installed voxroad reads a point cloud through its module"
  voxroad_io_pcl_module.so "${EXPECT_PCL_MODULE}" "components: graph 1, free space 1 \\(ok\\)"
  build "${CONSUMER_SOURCE_DIR}/../apps/post_in_box.pcd" --resolution 0.5
  -o "${CONSUMER_WORK_DIR}/cloud.vrm" -q)
run_installed_tool("installed voxroad runs bench plan through its module"
  voxroad_plan_bench_module.so "${EXPECT_PLAN_MODULE}" "voxroad +1/1"
  bench plan --maps "${CONSUMER_SOURCE_DIR}/../../maps/tb3_sandbox.yaml" --queries 1
  --planners voxroad -q)
message(STATUS "consumer test: passed\n${consumer_output}")
