find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(voxroad
  voxroad/main.cpp
  voxroad/heap_pages.cpp
  voxroad/corridor_commands.cpp
  voxroad/progress.cpp
  voxroad/stats_table.cpp
  voxroad/map_input.cpp
  voxroad/roadmap_commands.cpp
  voxroad/export_commands.cpp
)
target_link_libraries(voxroad PRIVATE voxroad::io voxroad::roadmap voxroad::export CLI11::CLI11 nlohmann_json::nlohmann_json
                                      voxroad_warnings)
# Optional readers (built when their packages are found), as modules the tool loads only for a
# map that needs one (voxroad/reader_modules.hpp): linked in, their libraries took about 46 of
# the 62 ms of every command's start. In the build tree a module lies next to the tool; installed,
# in <libdir>/voxroad.
target_sources(voxroad PRIVATE voxroad/reader_modules.cpp)
target_link_libraries(voxroad PRIVATE ${CMAKE_DL_LIBS})
file(RELATIVE_PATH module_dir_from_bin ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/voxroad)
target_compile_definitions(voxroad PRIVATE VOXROAD_MODULE_DIR_FROM_BIN="${module_dir_from_bin}")
foreach(backend io_octomap io_pcl io_mesh)
  if(TARGET voxroad_${backend})
    string(TOUPPER ${backend} upper)
    set(module voxroad_${backend}_module)
    add_library(${module} MODULE voxroad/reader_module.cpp)
    target_compile_definitions(${module} PRIVATE VOXROAD_MODULE_${upper}=1)
    # The static voxroad libraries inside stay private to the module.
    target_link_libraries(${module} PRIVATE voxroad::${backend} voxroad_warnings)
    target_link_options(${module} PRIVATE -Wl,--exclude-libs,ALL)
    set_target_properties(${module} PROPERTIES PREFIX "" SUFFIX ".so"
                          LIBRARY_OUTPUT_DIRECTORY $<TARGET_FILE_DIR:voxroad>)
    add_dependencies(voxroad ${module})
    target_compile_definitions(voxroad PRIVATE VOXROAD_HAVE_${upper}=1
      VOXROAD_MODULE_FILE_${upper}="$<TARGET_FILE_NAME:${module}>")
    install(TARGETS ${module} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/voxroad)
  endif()
endforeach()
if(TARGET voxroad_ompl)
  target_sources(voxroad PRIVATE voxroad/plan_commands.cpp voxroad/plan_bench.cpp)
  target_link_libraries(voxroad PRIVATE voxroad::ompl)
  target_compile_definitions(voxroad PRIVATE VOXROAD_HAVE_OMPL=1)
endif()
install(TARGETS voxroad RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
