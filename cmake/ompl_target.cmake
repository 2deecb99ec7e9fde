# OMPL planner: target voxroad_ompl (alias voxroad::ompl).
#
# The OMPL classes (plan/ompl_planner.hpp: RoadmapPlanner, VoxelValidityChecker,
# VoxelMotionValidator) over the OMPL-free queries of voxroad::plan. Links voxroad::plan PUBLIC
# and OMPL PUBLIC (the header includes OMPL). Only plan/ompl_planner.hpp includes OMPL.
# Debian 12's omplConfig.cmake (OMPL 1.5.2) defines variables, not a target; newer OMPL
# releases export ompl::ompl, which is preferred when present. When OMPL is missing (or the
# option is OFF) the target is skipped with a status message. VOXROAD_HAVE_OMPL (ON/OFF) says
# whether it was built.

option(VOXROAD_WITH_OMPL "Build voxroad::ompl (roadmap planner, OMPL integration) if OMPL is found"
       ON)
set(VOXROAD_HAVE_OMPL OFF)

if(VOXROAD_WITH_OMPL)
  find_package(ompl QUIET)
  if(ompl_FOUND OR OMPL_FOUND)
    add_library(voxroad_ompl src/plan/ompl_planner.cpp)
    add_library(voxroad::ompl ALIAS voxroad_ompl)
    set_target_properties(voxroad_ompl PROPERTIES EXPORT_NAME ompl OUTPUT_NAME voxroad_ompl
                                                  POSITION_INDEPENDENT_CODE ON)
    target_link_libraries(voxroad_ompl PUBLIC voxroad_plan
                                       PRIVATE $<BUILD_INTERFACE:voxroad_internal>)
    if(TARGET ompl::ompl)
      target_link_libraries(voxroad_ompl PUBLIC ompl::ompl)
    else()
      target_include_directories(voxroad_ompl SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
      target_link_libraries(voxroad_ompl PUBLIC ${OMPL_LIBRARIES})
    endif()
    install(TARGETS voxroad_ompl EXPORT voxroadTargets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
      RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    set(VOXROAD_HAVE_OMPL ON)
    message(STATUS "voxroad: building voxroad::ompl (OMPL ${OMPL_VERSION})")
  else()
    message(STATUS "voxroad: OMPL not found, skipping voxroad::ompl "
                   "(install libompl-dev, or set -DVOXROAD_WITH_OMPL=OFF)")
  endif()
else()
  message(STATUS "voxroad: VOXROAD_WITH_OMPL is OFF, skipping voxroad::ompl")
endif()
