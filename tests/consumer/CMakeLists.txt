# A tiny downstream project: uses an installed voxroad through find_package(voxroad).
# Built and run by the ctest test `consumer_find_package` (see run_consumer_test.cmake).
cmake_minimum_required(VERSION 3.16)
project(voxroad_consumer LANGUAGES CXX)

find_package(voxroad REQUIRED)
message(STATUS "voxroad_consumer: found voxroad ${voxroad_VERSION} in ${voxroad_DIR}")

add_executable(voxroad_consumer main.cpp)
target_link_libraries(voxroad_consumer PRIVATE voxroad::roadmap voxroad::plan voxroad::maps voxroad::export)
