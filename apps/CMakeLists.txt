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
# Optional readers (built when their packages are found).
foreach(backend io_octomap io_pcl io_mesh)
  if(TARGET voxroad_${backend})
    target_link_libraries(voxroad PRIVATE voxroad::${backend})
    string(TOUPPER ${backend} upper)
    target_compile_definitions(voxroad PRIVATE VOXROAD_HAVE_${upper}=1)
  endif()
endforeach()
if(TARGET voxroad_ompl)
  target_sources(voxroad PRIVATE voxroad/plan_commands.cpp voxroad/plan_bench.cpp)
  target_link_libraries(voxroad PRIVATE voxroad::ompl)
  target_compile_definitions(voxroad PRIVATE VOXROAD_HAVE_OMPL=1)
endif()
install(TARGETS voxroad RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
