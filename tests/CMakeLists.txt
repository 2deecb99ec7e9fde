find_package(GTest REQUIRED)
include(GoogleTest)

set(VOXROAD_SHARED_MAPS_DIR "${PROJECT_SOURCE_DIR}/../shared/maps" CACHE PATH
    "Folder of the shared real and benchmark maps (tests that need it skip when absent)")

# One test executable per source folder: tests/<folder>/*_test.cpp, except ompl_*_test.cpp, which
# need OMPL and form the executable voxroad_<folder>_ompl_tests (voxroad_add_ompl_tests).
function(voxroad_add_test_folder folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  list(FILTER sources EXCLUDE REGEX "/ompl_[^/]*_test\\.cpp$")
  voxroad_add_tests(voxroad_${folder}_tests "${sources}" ${ARGN})
endfunction()

function(voxroad_add_ompl_tests folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/ompl_*_test.cpp)
  voxroad_add_tests(voxroad_${folder}_ompl_tests "${sources}" ${ARGN})
endfunction()

function(voxroad_add_tests target sources)
  if(NOT sources)
    return()
  endif()
  add_executable(${target} ${sources})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARGN} GTest::gtest_main voxroad_internal)
  target_compile_definitions(${target} PRIVATE
    VOXROAD_SHARED_MAPS_DIR="${VOXROAD_SHARED_MAPS_DIR}"
    VOXROAD_PROJECT_MAPS_DIR="${PROJECT_SOURCE_DIR}/maps"
    VOXROAD_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60)
endfunction()

voxroad_add_test_folder(internal voxroad::core)
voxroad_add_test_folder(grid voxroad::core)
voxroad_add_test_folder(geometry voxroad::core)
voxroad_add_test_folder(io voxroad::io)
voxroad_add_test_folder(decomp voxroad::io)
voxroad_add_test_folder(cover voxroad::roadmap voxroad::io)
voxroad_add_test_folder(graph voxroad::roadmap voxroad::io)
voxroad_add_test_folder(roadmap voxroad::roadmap voxroad::io)
# The exact clearance check of the robot-body contract (CGAL, exact arithmetic; test only).
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_library(voxroad_clearance_check STATIC clearance/clearance_check.cpp)
  target_include_directories(voxroad_clearance_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(voxroad_clearance_check PUBLIC voxroad::core CGAL::CGAL
                                                PRIVATE voxroad_internal)
  voxroad_add_test_folder(clearance voxroad_clearance_check voxroad::roadmap voxroad::io)
  add_executable(voxroad_clearance_report clearance/clearance_report.cpp)
  target_link_libraries(voxroad_clearance_report PRIVATE voxroad_clearance_check voxroad::roadmap
                                                 voxroad::io voxroad_internal)
else()
  message(WARNING "CGAL not found (Debian: libcgal-dev): the exact clearance tests are not built")
endif()
if(TARGET voxroad_io_octomap)
  voxroad_add_test_folder(io_octomap voxroad::io_octomap)
endif()
if(TARGET voxroad_io_pcl)
  voxroad_add_test_folder(io_pcl voxroad::io_pcl pcl_common pcl_io)
endif()
if(TARGET voxroad_io_mesh)
  voxroad_add_test_folder(io_mesh voxroad::io_mesh)
endif()
voxroad_add_test_folder(plan voxroad::plan voxroad::roadmap voxroad::io)
if(TARGET voxroad_ompl)
  voxroad_add_ompl_tests(plan voxroad::ompl voxroad::roadmap voxroad::io)
endif()
if(TARGET voxroad_export)
  voxroad_add_test_folder(export voxroad::export voxroad::roadmap voxroad::io)
endif()

# Fuzz targets (tests/fuzz/<name>_fuzz.cpp): each is replayed in every build on its seed corpus
# and on every input that ever crashed or hung it (tests/fuzz/regressions/<name>/), as the ctest
# fuzz_replay_<name>; with VOXROAD_BUILD_FUZZERS (clang) each is also a libFuzzer program
# voxroad_fuzz_<name> (scripts/fuzz.sh runs them).
# The optional readers' targets exist only when their libraries were found.
foreach(entry nrrd=voxroad::io floorplan=voxroad::io movingai=voxroad::io csv=voxroad::io
              roadmap_file=voxroad::roadmap tile_bytes=voxroad::roadmap octomap=voxroad::io_octomap
              pointcloud=voxroad::io_pcl mesh=voxroad::io_mesh)
  string(REPLACE "=" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 library)
  if(NOT TARGET ${library})
    continue()
  endif()
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${name})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${name})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${name})
  endif()
  add_executable(voxroad_fuzz_${name}_replay fuzz/${name}_fuzz.cpp fuzz/replay_main.cpp)
  target_include_directories(voxroad_fuzz_${name}_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(voxroad_fuzz_${name}_replay PRIVATE ${library} voxroad_internal)
  add_test(NAME fuzz_replay_${name} COMMAND voxroad_fuzz_${name}_replay ${inputs})
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz)
  if(VOXROAD_BUILD_FUZZERS)
    add_executable(voxroad_fuzz_${name} fuzz/${name}_fuzz.cpp)
    target_include_directories(voxroad_fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_options(voxroad_fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(voxroad_fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(voxroad_fuzz_${name} PRIVATE ${library} voxroad_internal)
  endif()
endforeach()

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
    "-DEXPECT_PCL_MODULE=$<TARGET_EXISTS:voxroad_io_pcl_module>"
    "-DEXPECT_PLAN_MODULE=$<TARGET_EXISTS:voxroad_plan_bench_module>"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake")
set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600 LABELS consumer)

# The distributed build against the single-process one (tests/apps/mpi_build_test.sh).
if(TARGET voxroad-mpi AND TARGET voxroad)
  add_test(NAME cli_mpi_build_same_bytes
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/mpi_build_test.sh $<TARGET_FILE:voxroad>
                   $<TARGET_FILE:voxroad-mpi> ${VOXROAD_SHARED_MAPS_DIR} ${PROJECT_SOURCE_DIR}/maps
                   ${CMAKE_CURRENT_BINARY_DIR}/mpi)
  set_tests_properties(cli_mpi_build_same_bytes PROPERTIES LABELS "cli;mpi" TIMEOUT 600
                       PASS_REGULAR_EXPRESSION "ok: [0-9]+ maps, same bytes")
endif()

# The Python module's tests (pytest, tests/python), against the tool's answers on the same maps.
# No bytecode is written: the tests stay out of the source tree.
if(TARGET voxroad_python AND TARGET voxroad)
  add_test(NAME python_module
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES
    LABELS python
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;VOXROAD_CLI=$<TARGET_FILE:voxroad>")
endif()

# Command-line cases: exit codes and messages of the voxroad tool. Cases run in one folder; the
# build case is a fixture the query cases need.
if(TARGET voxroad)
  set(cli_dir ${CMAKE_CURRENT_BINARY_DIR}/cli)
  function(voxroad_cli_case name expect_exit expect_output)
    add_test(NAME cli_${name}
             COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:voxroad>;${ARGN}"
                     -DEXPECT_EXIT=${expect_exit} "-DEXPECT_OUTPUT=${expect_output}"
                     -DWORK_DIR=${cli_dir} -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/run_cli_case.cmake)
    set_tests_properties(cli_${name} PROPERTIES LABELS cli)
  endfunction()
  voxroad_cli_case(build_missing_map nonzero "missing.nrrd" build missing.nrrd -o out.vrm -q)
  voxroad_cli_case(build_bad_extension nonzero "unsupported format '.xyz'"
                   build map.xyz -o out.vrm -q)
  voxroad_cli_case(info_missing_roadmap nonzero "roadmap file 'none.vrm'" info none.vrm)
  voxroad_cli_case(corridor_bad_mode nonzero "expected 'legacy' or 'shape_aware', got 'fancy'"
                   corridor --mode fancy -q)
  voxroad_cli_case(build_bad_centre_goal nonzero
                   "CoverOptions.centre_coverage_goal: must be in \\(0, 1\\], got 1.5"
                   build -o goal.vrm --centre-goal 1.5 -q)
  voxroad_cli_case(build_bad_repair_expansions nonzero
                   "CoverOptions.centre_repair_expansions: must be >= 0, got -1"
                   build -o repair.vrm --centre-repair-expansions -1 -q)
  # The optional readers run in modules the tool loads when a map needs one.
  if(TARGET voxroad_io_pcl_module)
    voxroad_cli_case(build_point_cloud 0 "components: graph [0-9]+, free space [0-9]+ \\(ok\\)"
                     build ${CMAKE_CURRENT_SOURCE_DIR}/apps/post_in_box.pcd --resolution 0.5
                     -o cloud.vrm -q)
    voxroad_cli_case(build_point_cloud_missing nonzero "point cloud 'missing.pcd': file not found"
                     build missing.pcd --resolution 0.5 -o cloud.vrm -q)
  endif()
  if(TARGET voxroad_io_mesh_module)
    voxroad_cli_case(build_mesh 0 "components: graph [0-9]+, free space [0-9]+ \\(ok\\)"
                     build ${CMAKE_CURRENT_SOURCE_DIR}/apps/tetrahedron.obj --resolution 0.25
                     -o mesh.vrm -q)
  endif()
  if(TARGET voxroad_io_octomap_module)
    # OctoMap's own "Reading binary octree type OcTree" does not reach the tool's output.
    add_test(NAME cli_build_octomap_quiet
             COMMAND ${CMAKE_COMMAND}
                     "-DCOMMAND=$<TARGET_FILE:voxroad>;build;${CMAKE_CURRENT_SOURCE_DIR}/apps/small_room.bt;-o;room.vrm;-q"
                     -DEXPECT_EXIT=0 "-DEXPECT_OUTPUT=components: graph 2, free space 2 \\(ok\\)"
                     "-DFORBID_OUTPUT=Reading binary octree" -DWORK_DIR=${cli_dir}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/run_cli_case.cmake)
    set_tests_properties(cli_build_octomap_quiet PROPERTIES LABELS cli)
    voxroad_cli_case(build_octomap_missing nonzero "OctoMap 'missing.bt': file not found"
                     build missing.bt -o octomap.vrm -q)
  endif()
  voxroad_cli_case(build_forest 0 "components: graph [0-9]+, free space [0-9]+ \\(ok\\)"
                   build -o forest.vrm -q)
  set_tests_properties(cli_build_forest PROPERTIES FIXTURES_SETUP forest_roadmap)
  # The built-in map's free component of (3, 6, 6) holds 254,203 voxels of 0.3 m.
  voxroad_cli_case(reachable_yes 0 "reachable free volume 6863.481 m3.*reachable: yes"
                   reachable forest.vrm --from 3 6 6 --to 47 6 6)
  # (27.45, 3.75, 0.15) is a free voxel centre that no polytope holds, only a grid (the locate
  # case checks it): reachable then loads the grids too, for --from or for --to.
  voxroad_cli_case(locate_grid_only_point 0 "no polytope contains the point"
                   locate forest.vrm 27.45 3.75 0.15)
  voxroad_cli_case(reachable_grid_only_from 0
                   "component 0: [0-9]+ regions, reachable free volume 6863.481 m3.*reachable: yes"
                   reachable forest.vrm --from 27.45 3.75 0.15 --to 3 6 6)
  voxroad_cli_case(reachable_grid_only_to 0
                   "component 0: [0-9]+ regions, reachable free volume 6863.481 m3.*reachable: yes"
                   reachable forest.vrm --from 3 6 6 --to 27.45 3.75 0.15)
  voxroad_cli_case(reachable_outside nonzero "--from \\(3, 6, 66\\) is outside the map"
                   reachable forest.vrm --from 3 6 66)
  voxroad_cli_case(locate_finds_region 0 "region [0-9]+: component 0" locate forest.vrm 3 6 6)
  voxroad_cli_case(info_describes 0
                   "format version 8, written by voxroad [0-9]+\\.[0-9]+\\.[0-9]+\\).*robot: point.*cover: seeding max_clearance, selection, centre repair n = 8, centre goal 0.997.*regions: [0-9]+ .*edges: [0-9]+ \\([0-9]+ contacts\\), graph components: [0-9]+.*build record: [0-9]+ bridge regions, edges need an overlap radius > 1e-09 m"
                   info forest.vrm)
  # update: the same map reuses every region and writes the bytes of the build; other options
  # build everything again and say why; the map is required.
  set(tb3 ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml)
  voxroad_cli_case(build_tb3_tiles 0 "components: graph [0-9]+, free space [0-9]+ \\(ok\\)"
                   build ${tb3} --tile-voxels 64 -o tb3.vrm -q)
  set_tests_properties(cli_build_tb3_tiles PROPERTIES FIXTURES_SETUP tb3_roadmap)
  voxroad_cli_case(update_same_map 0
                   "update: rebuilt 0 of 36 tiles; reused [0-9]+ regions and [0-9]+ edges"
                   update tb3.vrm ${tb3} --tile-voxels 64 -o tb3_same.vrm)
  set_tests_properties(cli_update_same_map PROPERTIES FIXTURES_REQUIRED tb3_roadmap
                                                      FIXTURES_SETUP tb3_updated)
  add_test(NAME cli_update_writes_the_build
           COMMAND ${CMAKE_COMMAND} -E compare_files tb3.vrm tb3_same.vrm
           WORKING_DIRECTORY ${cli_dir})
  set_tests_properties(cli_update_writes_the_build PROPERTIES LABELS cli
                                                              FIXTURES_REQUIRED tb3_updated)
  voxroad_cli_case(update_other_options 0
                   "built everything again: the old roadmap cannot be reused \\(it was covered in tiles of 64 voxels, this build uses 384"
                   update tb3.vrm ${tb3} -o tb3_untiled.vrm)
  voxroad_cli_case(update_without_map nonzero "map is required" update tb3.vrm -o x.vrm -q)
  voxroad_cli_case(info_tiles 0 "centre goal 0.997, 6 x 6 x 1 tiles of at most 64 voxels"
                   info tb3.vrm)
  set_tests_properties(cli_update_other_options cli_update_without_map cli_info_tiles
                       PROPERTIES FIXTURES_REQUIRED tb3_roadmap)
  voxroad_cli_case(update_missing_old nonzero "roadmap file 'none.vrm'"
                   update none.vrm ${tb3} -o none_updated.vrm -q)
  # bench scale on the shipped floor plan in tiles of 64, the edited copy with a 1 m square
  # painted in: the builds, the update and the cold queries run as child processes; the update
  # rebuilds some tiles and writes the bytes of the build.
  voxroad_cli_case(bench_scale_small 0
                   "same file for 1 and 2 threads +yes.*update: tiles rebuilt +[1-9][0-9]*.*update = build, byte for byte +yes.*cold plan: wall s +[0-9.]+"
                   bench scale ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml
                   --edited ${CMAKE_CURRENT_SOURCE_DIR}/apps/tb3_sandbox_edited.yaml --work scale
                   "--build-options=--tile-voxels 64" -q)
  voxroad_cli_case(export_png 0 "wrote forest.png \\([0-9]+ regions"
                   export forest.vrm --format png --slice-z 6 -o forest.png)
  voxroad_cli_case(bench_cover_manifest 0 "tb3_low +384 x 384 x 6 +0.05 +[0-9]+ "
                   bench cover --manifest ${CMAKE_CURRENT_SOURCE_DIR}/apps/cover_manifest_good.manifest
                   --threads 1 -q)
  voxroad_cli_case(bench_cover_bound 0 "regions >= +max centre %.*tb3_low .* [0-9]+ +[0-9]+ +[0-9.]+"
                   bench cover --manifest ${CMAKE_CURRENT_SOURCE_DIR}/apps/cover_manifest_good.manifest
                   --threads 1 --bound -q)
  voxroad_cli_case(bench_cover_manifest_bad_line nonzero
                   "cover_manifest_bad.manifest' line 4: unknown option or unexpected token '--hieght'"
                   bench cover --manifest ${CMAKE_CURRENT_SOURCE_DIR}/apps/cover_manifest_bad.manifest
                   -q)
  set_tests_properties(cli_reachable_yes cli_locate_grid_only_point cli_reachable_grid_only_from
                       cli_reachable_grid_only_to cli_reachable_outside cli_locate_finds_region
                       cli_info_describes cli_export_png
                       PROPERTIES FIXTURES_REQUIRED forest_roadmap)
  # A robot body: recorded in the roadmap, and a start within its reach of the map's face is
  # refused.
  voxroad_cli_case(build_robot_sphere 0 "components: graph [0-9]+, free space [0-9]+ \\(ok\\)"
                   build -o robot.vrm --robot-radius 0.2 -q)
  set_tests_properties(cli_build_robot_sphere PROPERTIES FIXTURES_SETUP robot_roadmap)
  voxroad_cli_case(info_robot 0 "robot: sphere, radius 0.2 m" info robot.vrm)
  voxroad_cli_case(reachable_within_robot_reach nonzero
                   "--from \\(0.001, 6, 6\\) is in an occupied voxel or within reach of the robot body \\(sphere, radius 0.2 m\\) of one"
                   reachable robot.vrm --from 0.001 6 6)
  set_tests_properties(cli_info_robot cli_reachable_within_robot_reach
                       PROPERTIES FIXTURES_REQUIRED robot_roadmap)
  # Without a terminal, a build prints a line per stage.
  voxroad_cli_case(build_stage_lines 0
                   "voxroad build: load done in [0-9.]+ s\nvoxroad build: inflate done in [0-9.]+ s\nvoxroad build: cover done in [0-9.]+ s\nvoxroad build: graph done in [0-9.]+ s\nvoxroad build: bridges done in [0-9.]+ s\nvoxroad build: write done in [0-9.]+ s"
                   build ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml --2d -o stages.vrm)
  # A 2D roadmap of a floor plan: cells, X Y points, 2D waypoints.
  voxroad_cli_case(build_2d 0
                   "384 x 384 cells of 0.05 m \\(2D\\).*components: graph 1, free space 1 \\(ok\\)"
                   build ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml --2d --robot-radius 0.1
                   -o plan2d.vrm -q)
  set_tests_properties(cli_build_2d PROPERTIES FIXTURES_SETUP plan2d_roadmap)
  voxroad_cli_case(info_2d 0
                   "map: 384 x 384 cells of 0.05 m \\(2D\\), box \\(-10, -10\\) - \\(9.2, 9.2\\), layer z 0 - 0.05.*robot: sphere, radius 0.1 m \\(2D map: its footprint\\)"
                   info plan2d.vrm)
  voxroad_cli_case(plan_2d 0 "length: [0-9.]+ m.*\n  -1.500000 -0.500000  region [0-9]+\n.*\n  1.500000 0.500000\n"
                   plan plan2d.vrm --from -1.5 -0.5 --to 1.5 0.5)
  voxroad_cli_case(locate_2d 0 "region [0-9]+: component 0, interior point \\([-0-9.]+, [-0-9.]+\\), radius"
                   locate plan2d.vrm -1.5 -0.5)
  voxroad_cli_case(reachable_2d 0 "reachable free area [0-9.]+ m2.*reachable: yes"
                   reachable plan2d.vrm --from -1.5 -0.5 --to 1.5 0.5)
  voxroad_cli_case(reachable_2d_outside 2 "--from \\(-1.5, 30\\) is outside the map \\(-10, -10\\) - \\(9.2, 9.2\\)"
                   reachable plan2d.vrm --from -1.5 30)
  set_tests_properties(cli_info_2d cli_plan_2d cli_locate_2d cli_reachable_2d
                       cli_reachable_2d_outside PROPERTIES FIXTURES_REQUIRED plan2d_roadmap)
  voxroad_cli_case(plan_xy_on_3d 2 "--from: the roadmap is 3D \\(40 layers\\): give X Y Z, not X Y"
                   plan forest.vrm --from 3 6 --to 3 6 6)
  set_tests_properties(cli_plan_xy_on_3d PROPERTIES FIXTURES_REQUIRED forest_roadmap)
  voxroad_cli_case(build_2d_min_free_area 0 "dropped [0-9]+ free components below 0.05 m\\^2 \\([0-9]+ cells made occupied\\)"
                   build ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml --2d --min-free-area 0.05
                   -o area.vrm -q)
  voxroad_cli_case(build_2d_min_free_volume 2 "--min-free-volume: a 2D map's free components are measured by area; use --min-free-area M2"
                   build ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml --2d --min-free-volume 0.05
                   -o area.vrm -q)
  voxroad_cli_case(build_2d_with_height nonzero "--extrusion-height excludes --2d"
                   build ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml --2d --extrusion-height 1
                   -o c.vrm -q)
  voxroad_cli_case(build_2d_not_a_plan 2 "--2d: only floor plans are read as 2D maps; '.*' is a nrrd map"
                   build ${CMAKE_CURRENT_SOURCE_DIR}/decomp/extent_regression.nrrd --2d -o c.vrm -q)
  # --unknown is recorded as given (it used to be recorded as "occupied" whatever it was).
  voxroad_cli_case(build_unknown_free 0 "wrote unknown.vrm"
                   build ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml --unknown free -o unknown.vrm -q)
  set_tests_properties(cli_build_unknown_free PROPERTIES FIXTURES_SETUP unknown_roadmap)
  voxroad_cli_case(info_unknown_free 0 "unknown cells: free" info unknown.vrm)
  set_tests_properties(cli_info_unknown_free PROPERTIES FIXTURES_REQUIRED unknown_roadmap)
  voxroad_cli_case(version 0 "^voxroad ${PROJECT_VERSION}" --version)
  voxroad_cli_case(build_negative_threads 2 "--threads: must be a finite number >= 0, got -1"
                   build -o t.vrm --threads -1 -q)
  voxroad_cli_case(build_negative_expansions 2 "max-expansions: must be a finite number >= 0, got -1"
                   build -o t.vrm -n -1 -q)
  voxroad_cli_case(help_lists_exit_codes 0 "Exit codes: 0 done; 1 internal error; 2 bad input"
                   --help)
  # Outputs never replace their input, and write errors are reported.
  voxroad_cli_case(build_refuses_its_input 2 "-o '.*tb3_sandbox.yaml' is the input file"
                   build ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml -o ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml -q)
  voxroad_cli_case(info_of_a_folder 2 "roadmap file '.': is a folder, not a roadmap file" info .)
  voxroad_cli_case(build_crop_margin_unused 2 "--crop-margin: only MovingAI maps use it"
                   build ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml --crop-margin 3 -o c.vrm -q)
  voxroad_cli_case(build_crop_unused 2 "--crop: only OctoMap, point-cloud and mesh maps use it"
                   build ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml --crop 0 0 0 1 1 1 -o c.vrm -q)
  # A yaml saved elsewhere: its absolute image path does not exist here, the image beside it does.
  configure_file(${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.pgm
                 ${CMAKE_CURRENT_BINARY_DIR}/moved_plan/tb3_sandbox.pgm COPYONLY)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/moved_plan/plan.yaml
       "image: /home/someone/maps/tb3_sandbox.pgm\nresolution: 0.05\norigin: [-2.0, -2.0, 0.0]\n"
       "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
  voxroad_cli_case(build_plan_image_beside_the_yaml 0
                   "warning: .*'/home/someone/maps/tb3_sandbox.pgm' does not exist; read .*tb3_sandbox.pgm"
                   build ${CMAKE_CURRENT_BINARY_DIR}/moved_plan/plan.yaml -o moved.vrm -q)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/huge.3dmap "voxel 2000 1000 1000\n5 6 7\n")
  if(TARGET voxroad_io_mesh)
    # assimp loops without end on this file; the reader refuses it first.
    voxroad_cli_case(build_mesh_bad_index 2 "line 13: <p> holds 'x', not an index"
                     build ${CMAKE_CURRENT_SOURCE_DIR}/apps/index_token.dae --resolution 0.1
                     -o c.vrm -q)
    voxroad_cli_case(build_mesh_time_limit 2 "did not finish within 0.001 s .--reader-time-limit."
                     build ${CMAKE_CURRENT_SOURCE_DIR}/apps/tetrahedron.obj --resolution 0.01
                     --reader-time-limit 0.001 -o c.vrm -q)
    # Lines and points are counted and reported, also through the reader's child process.
    voxroad_cli_case(build_mesh_skipped_primitives 0
                     "warning: mesh '.*lines_and_points.obj': 4 triangles read; skipped 1 lines, 1 points and 0 triangles with a non-finite corner"
                     build ${CMAKE_CURRENT_SOURCE_DIR}/apps/lines_and_points.obj --resolution 0.1
                     -o lines.vrm --json lines.json -q)
    voxroad_cli_case(build_reader_limits_unused 2 "--reader-time-limit and --reader-memory-limit: only meshes use them"
                     build ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml --reader-time-limit 5 -o c.vrm -q)
  endif()
  if(TARGET voxroad_io_pcl)
    # Points dropped for a NaN are reported (the module silences output while it reads).
    voxroad_cli_case(build_point_cloud_nan_warning 0
                     "warning: point cloud '.*nan_point.pcd': 4 points read; dropped 1 with a NaN or infinite coordinate"
                     build ${CMAKE_CURRENT_SOURCE_DIR}/apps/nan_point.pcd --resolution 0.25
                     -o nan.vrm -q)
    voxroad_cli_case(build_pointcloud_max_voxels 2 "more than the limit of 10 .*--max-voxels"
                     build ${CMAKE_CURRENT_SOURCE_DIR}/apps/post_in_box.pcd --resolution 0.5
                     --max-voxels 10 -o c.vrm -q)
  endif()
  voxroad_cli_case(build_movingai_max_voxels 2 "more than the limit of 1000000.*--crop-margin 5"
                   build ${CMAKE_CURRENT_BINARY_DIR}/huge.3dmap --max-voxels 1000000 -o h.vrm -q)
  # Renamed options keep their old spelling, with a note.
  voxroad_cli_case(export_old_height_spelling 0 "note: export --height is now spelled --slice-z"
                   export forest.vrm --format svg --height 6 -o old_height.svg)
  set_tests_properties(cli_export_old_height_spelling PROPERTIES FIXTURES_REQUIRED forest_roadmap)
  voxroad_cli_case(export_slice_outside 2 "--slice-z 99 is outside the map's z range"
                   export forest.vrm --format svg --slice-z 99 -o outside.svg)
  set_tests_properties(cli_export_slice_outside PROPERTIES FIXTURES_REQUIRED forest_roadmap)
  voxroad_cli_case(corridor_old_start_spelling 0 "note: corridor --start is now spelled --from"
                   corridor --start 3 6 6 --to 47 6 6 -q)
  voxroad_cli_case(build_old_height_spelling 0 "note: build --height is now spelled --extrusion-height"
                   build ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml --height 1.0 -o old.vrm -q)
  voxroad_cli_case(build_min_free_volume_negative 2 "--min-free-volume: must be a finite number >= 0"
                   build -o specks.vrm --min-free-volume -1 -q)
  voxroad_cli_case(build_robot_two_shapes nonzero "--robot-radius excludes --robot-box"
                   build -o two.vrm --robot-radius 0.2 --robot-box 1 1 1 -q)
  voxroad_cli_case(build_robot_negative_radius nonzero
                   "--robot-radius: must be a finite number >= 0, got -1"
                   build -o neg.vrm --robot-radius -1 -q)
  voxroad_cli_case(build_robot_zero_box nonzero "--robot-box: must be a finite number > 0, got 0"
                   build -o box.vrm --robot-box 0.2 0 0.2 -q)
  # The straight 44 m segment runs along voxel faces outside the regions' chamfers: the path
  # in the regions is longer, the straightened one is the segment.
  voxroad_cli_case(plan_path 0 "length: 44.0000 m \\(in the regions: 44\\.[0-9]*[1-9][0-9]* m.*, 2 waypoints\n.*exact check: passed"
                   plan forest.vrm --from 3 6 6 --to 47 6 6)
  voxroad_cli_case(plan_in_regions 0 "length: 44\\.[0-9]*[1-9][0-9]* m .*\n  3.000000 6.000000 6.000000  region [0-9]+\n"
                   plan forest.vrm --from 3 6 6 --to 47 6 6 --in-regions)
  # A batch: a line per query (an end outside the map is that query's status), a summary, and
  # exit 3 when a query has no path.
  file(WRITE ${cli_dir}/queries.csv
       "start_x,start_y,start_z,goal_x,goal_y,goal_z\n3,6,6,47,6,6\n# outside\n3,6,66,47,6,6\n")
  voxroad_cli_case(plan_batch 3 "query 0 \\(line 2\\): solved, 44.0000 m, 2 waypoints.*\nquery 1 \\(line 4\\): no path: start outside the map \\(start \\(3, 6, 66\\) is outside the map.*queries: 2, solved 1; query ms: median"
                   plan forest.vrm --queries queries.csv --json batch.json)
  file(WRITE ${cli_dir}/queries_bad.csv "start_x,start_y,start_z,goal_x,goal_y,goal_z\n3,6,6,47,6\n")
  voxroad_cli_case(plan_batch_bad_line 2 "query CSV 'queries_bad.csv' line 2: expected 6 comma-separated numbers, got '3,6,6,47,6'"
                   plan forest.vrm --queries queries_bad.csv)
  voxroad_cli_case(plan_no_ends 2 "give --from and --to, or --queries FILE" plan forest.vrm)
  voxroad_cli_case(plan_height_band 0 "length: 44\\.[0-9]+ m.*exact check: passed"
                   plan forest.vrm --from 3 6 6 --to 47 6 6.2 --height-band 5.5 6.5)
  voxroad_cli_case(plan_bad_band 2 "query option height_band_m: expected finite z_lo < z_hi, got \\[7, 5\\]"
                   plan forest.vrm --from 3 6 6 --to 47 6 6 --height-band 7 5)
  voxroad_cli_case(plan_goal_outside_band 2 "--to \\(47, 9, 2\\) is outside the height band z in \\[5, 7\\] m"
                   plan forest.vrm --from 3 6 6 --to 47 9 2 --height-band 5 7)
  voxroad_cli_case(plan_bad_weight nonzero
                   "heuristic_weight: expected a finite value >= 1, got 0.5"
                   plan forest.vrm --from 3 6 6 --to 47 6 6 --heuristic-weight 0.5)
  set_tests_properties(cli_plan_path cli_plan_in_regions cli_plan_batch cli_plan_batch_bad_line
                       cli_plan_no_ends cli_plan_height_band cli_plan_goal_outside_band
                       cli_plan_bad_band
                       cli_plan_bad_weight
                       PROPERTIES FIXTURES_REQUIRED forest_roadmap)
  voxroad_cli_case(plan_within_robot_reach nonzero
                   "--to \\(47, 6, 11.9\\) is in an occupied voxel or within reach of the robot body"
                   plan robot.vrm --from 3 6 6 --to 47 6 11.9)
  set_tests_properties(cli_plan_within_robot_reach PROPERTIES FIXTURES_REQUIRED robot_roadmap)
  # (27.15, 3.45, 0.15) lies in a sealed pocket of the built-in map: no path, exit code 3.
  voxroad_cli_case(plan_no_path 3 "no path: goal unreachable"
                   plan forest.vrm --from 3 6 6 --to 27.15 3.45 0.15)
  set_tests_properties(cli_plan_no_path PROPERTIES FIXTURES_REQUIRED forest_roadmap)
  voxroad_cli_case(export_ply_counts_no_edges 0 "wrote forest.ply \\([0-9]+ regions\\)\n"
                   export forest.vrm -f ply -o forest.ply)
  voxroad_cli_case(export_svg_opacity 0 "wrote forest_faint.svg" export forest.vrm -f svg
                   --opacity 0.1 -o forest_faint.svg)
  set_tests_properties(cli_export_ply_counts_no_edges cli_export_svg_opacity
                       PROPERTIES FIXTURES_REQUIRED forest_roadmap)
  # plan --csv writes the path that export --path draws; export --corridor writes the path's
  # regions (and their neighbours) only, and needs both ends.
  voxroad_cli_case(plan_csv 0 "length: [0-9.]+ m"
                   plan forest.vrm --from 3 6 6 --to 47 6 6 --csv forest_path.csv)
  set_tests_properties(cli_plan_csv PROPERTIES FIXTURES_REQUIRED forest_roadmap
                                               FIXTURES_SETUP forest_path)
  voxroad_cli_case(export_png_draws_planned_path 0 "wrote forest_path.png"
                   export forest.vrm -f png --path forest_path.csv -o forest_path.png)
  set_tests_properties(cli_export_png_draws_planned_path PROPERTIES FIXTURES_REQUIRED
                                                                    "forest_roadmap;forest_path")
  voxroad_cli_case(export_corridor 0
                   "corridor: [0-9]+ of [0-9]+ regions, [0-9]+ on the path and the others within 0 hops of it\nwrote corridor.yaml and corridor.edges.json \\([0-9]+ regions, [0-9]+ edges\\)"
                   export forest.vrm -f drake -o corridor.yaml --corridor --from 3 6 6 --to 47 6 6
                   --hops 0)
  voxroad_cli_case(export_corridor_needs_ends nonzero "--corridor requires --from"
                   export forest.vrm -f drake -o corridor.yaml --corridor)
  voxroad_cli_case(export_corridor_drake_only 2 "--corridor applies to --format drake only"
                   export forest.vrm -f svg -o corridor.svg --corridor --from 3 6 6 --to 47 6 6)
  voxroad_cli_case(export_corridor_no_path 3 "no path: goal unreachable"
                   export forest.vrm -f drake -o corridor.yaml --corridor --from 3 6 6
                   --to 27.15 3.45 0.15)
  set_tests_properties(cli_export_corridor cli_export_corridor_needs_ends
                       cli_export_corridor_drake_only cli_export_corridor_no_path
                       PROPERTIES FIXTURES_REQUIRED forest_roadmap)
  voxroad_cli_case(plan_json_full_disk 2 "--json '/dev/full': write failed"
                   plan forest.vrm --from 3 6 6 --to 47 6 6 --json /dev/full)
  voxroad_cli_case(export_refuses_its_input 2 "-o 'forest.vrm' is the input file"
                   export forest.vrm -f ply -o forest.vrm)
  set_tests_properties(cli_plan_json_full_disk cli_export_refuses_its_input
                       PROPERTIES FIXTURES_REQUIRED forest_roadmap)
  if(TARGET voxroad_ompl)
    # `bench plan` runs in its module (the only part of the tool that needs OMPL).
    voxroad_cli_case(bench_plan_module 0 "voxroad +2/2 .*RRTConnect\\+simplify 0.02s +[0-2]/2"
                     bench plan --maps ${PROJECT_SOURCE_DIR}/maps/tb3_sandbox.yaml --queries 2
                     --budget-s 0.02 --planners voxroad,rrt_connect -q)
    voxroad_cli_case(bench_plan_missing_map 2 "'missing.nrrd' is neither a file nor a folder"
                     bench plan --maps missing.nrrd -q)
    # Only the bench-plan module needs OMPL: the tool itself must not load it.
    add_test(NAME tool_needs_no_ompl
             COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${CMAKE_OBJDUMP} -DBINARY=$<TARGET_FILE:voxroad>
                     -DFORBIDDEN=libompl -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/check_not_needed.cmake)
  endif()
endif()

# HTML export: the page's content (in voxroad_export_tests, which then needs nlohmann_json) and
# its rendering in headless Chromium (voxroad_html_browser_test, label 'browser'; skipped when
# chromium is not installed). The PNG export tests decode the images with libpng.
if(TARGET voxroad_export)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(PNG REQUIRED)
  target_link_libraries(voxroad_export_tests PRIVATE nlohmann_json::nlohmann_json PNG::PNG)
  add_executable(voxroad_html_browser_test export/html_browser_check.cpp)
  target_include_directories(voxroad_html_browser_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(voxroad_html_browser_test PRIVATE voxroad::export voxroad::roadmap
                        PNG::PNG GTest::gtest_main voxroad_internal)
  target_compile_definitions(voxroad_html_browser_test PRIVATE
    VOXROAD_SHARED_MAPS_DIR="${VOXROAD_SHARED_MAPS_DIR}"
    VOXROAD_PROJECT_MAPS_DIR="${PROJECT_SOURCE_DIR}/maps")
  add_test(NAME html_browser COMMAND voxroad_html_browser_test)
  set_tests_properties(html_browser PROPERTIES LABELS "browser;export" TIMEOUT 600
                       SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()
