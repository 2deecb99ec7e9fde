# Export writers: target voxroad_export (alias voxroad::export).
#
# Drake YAML + edges JSON, PLY / OBJ meshes, GraphML / DOT graphs and SVG slices of a roadmap
# (docs/exports.md). Links voxroad::roadmap PUBLIC and Boost.Graph's compiled library PUBLIC:
# the writers only use Boost.Graph headers, but readers of the GraphML / DOT output
# (boost::read_graphml, boost::read_graphviz, used by the tests) need the library, so linking
# voxroad::export is enough for them. A package consumer therefore needs
# find_dependency(Boost 1.74 COMPONENTS graph) in voxroadConfig.cmake.

find_package(Boost 1.74 REQUIRED COMPONENTS graph)

add_library(voxroad_export
  src/export/common.cpp
  src/export/drake.cpp
  src/export/mesh.cpp
  src/export/graph_files.cpp
  src/export/svg.cpp
)
add_library(voxroad::export ALIAS voxroad_export)
set_target_properties(voxroad_export PROPERTIES EXPORT_NAME export OUTPUT_NAME voxroad_export
                                                POSITION_INDEPENDENT_CODE ON)
target_link_libraries(voxroad_export PUBLIC voxroad_roadmap Boost::graph
                                     PRIVATE $<BUILD_INTERFACE:voxroad_warnings>)
install(TARGETS voxroad_export EXPORT voxroadTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
