find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The tool's map input and the helpers around it, linked into the tool and the bench-plan
# module (position independent, so that a module can hold them).
add_library(voxroad_tool_helpers STATIC
  voxroad/heap_pages.cpp
  voxroad/progress.cpp
  voxroad/stats_table.cpp
  voxroad/map_input.cpp
  voxroad/guarded_read.cpp
  voxroad/tool_modules.cpp
)
set_target_properties(voxroad_tool_helpers PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(voxroad_tool_helpers PUBLIC voxroad::io CLI11::CLI11 ${CMAKE_DL_LIBS}
                                           PRIVATE voxroad_internal)
# `build` and `update` (their options, figures and run), for the tool and the distributed build.
add_library(voxroad_build_command STATIC voxroad/build_command.cpp)
target_link_libraries(voxroad_build_command PUBLIC voxroad_tool_helpers voxroad::roadmap
                                            nlohmann_json::nlohmann_json
                                            PRIVATE voxroad_internal)
add_executable(voxroad
  voxroad/main.cpp
  voxroad/corridor_commands.cpp
  voxroad/roadmap_commands.cpp
  voxroad/scale_bench.cpp
  voxroad/export_commands.cpp
  voxroad/plan_commands.cpp
)
target_link_libraries(voxroad PRIVATE voxroad_build_command voxroad_tool_helpers voxroad::io voxroad::roadmap
                                      voxroad::plan voxroad::export CLI11::CLI11
                                      nlohmann_json::nlohmann_json voxroad_internal)

# Parts with heavy libraries are modules the tool loads only when a command needs one
# (voxroad/tool_modules.hpp): linked in, the optional readers' libraries took about 46 of the
# 62 ms of every command's start, OMPL about 11 ms of the rest. In the build tree a module lies
# next to the tool; installed, in <libdir>/voxroad. `tool_definitions` are the compile
# definitions of the tool's sources (the module list and where to find them).
file(RELATIVE_PATH module_dir_from_bin ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/voxroad)
set(tool_definitions VOXROAD_MODULE_DIR_FROM_BIN="${module_dir_from_bin}")
function(voxroad_add_tool_module module)
  add_library(${module} MODULE ${ARGN})
  # Only the entry point is exported: the module's own code is hidden, and so are the static
  # voxroad libraries inside.
  target_link_options(${module} PRIVATE -Wl,--exclude-libs,ALL)
  set_target_properties(${module} PROPERTIES PREFIX "" SUFFIX ".so"
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                        LIBRARY_OUTPUT_DIRECTORY $<TARGET_FILE_DIR:voxroad>)
  add_dependencies(voxroad ${module})
  install(TARGETS ${module} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/voxroad)
endfunction()

foreach(backend io_octomap io_pcl io_mesh)
  if(TARGET voxroad_${backend})
    string(TOUPPER ${backend} upper)
    set(module voxroad_${backend}_module)
    voxroad_add_tool_module(${module} voxroad/reader_module.cpp)
    target_compile_definitions(${module} PRIVATE VOXROAD_MODULE_${upper}=1)
    target_link_libraries(${module} PRIVATE voxroad::${backend} voxroad_internal)
    list(APPEND tool_definitions VOXROAD_HAVE_${upper}=1
         VOXROAD_MODULE_FILE_${upper}="$<TARGET_FILE_NAME:${module}>")
  endif()
endforeach()

if(TARGET voxroad_ompl)
  # `voxroad plan` runs on voxroad::plan (no OMPL): only the bench-plan module needs libompl.
  # The test tool_needs_no_ompl checks that the tool does not load it.
  voxroad_add_tool_module(voxroad_plan_bench_module voxroad/plan_bench.cpp)
  target_link_libraries(voxroad_plan_bench_module PRIVATE voxroad_tool_helpers voxroad::ompl
                        voxroad::roadmap nlohmann_json::nlohmann_json voxroad_internal)
  list(APPEND tool_definitions VOXROAD_HAVE_OMPL=1
       VOXROAD_MODULE_FILE_PLAN_BENCH="$<TARGET_FILE_NAME:voxroad_plan_bench_module>")
endif()
target_compile_definitions(voxroad_tool_helpers PUBLIC ${tool_definitions})
install(TARGETS voxroad RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The distributed build (apps/voxroad_mpi, docs/distributed.md): an executable of its own, so that
# the tool neither links MPI nor needs it installed. It lies next to the tool and loads the same
# reader modules.
option(VOXROAD_BUILD_MPI "Build voxroad-mpi, the build on MPI ranks, when MPI is found" ON)
if(VOXROAD_BUILD_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    add_executable(voxroad-mpi voxroad_mpi/main.cpp)
    target_include_directories(voxroad-mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/voxroad)
    target_link_libraries(voxroad-mpi PRIVATE voxroad_build_command MPI::MPI_CXX voxroad_internal)
    install(TARGETS voxroad-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  else()
    message(STATUS "voxroad-mpi not built: no MPI found (Debian: libopenmpi-dev, openmpi-bin)")
  endif()
endif()
