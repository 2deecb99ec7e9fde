find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(voxroad
  voxroad/main.cpp
  voxroad/corridor_commands.cpp
  voxroad/progress.cpp
  voxroad/stats_table.cpp
  voxroad/map_input.cpp
  voxroad/roadmap_commands.cpp
)
target_link_libraries(voxroad PRIVATE voxroad::io voxroad::roadmap CLI11::CLI11 nlohmann_json::nlohmann_json
                                      voxroad_warnings)
install(TARGETS voxroad RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
