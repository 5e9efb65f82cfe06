cmake_minimum_required(VERSION 3.25)
project(nlocsm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)
# The static libraries also go into the Python module (a shared object). Without semantic
# interposition GCC inlines position-independent code as it does the executable's (-fPIC alone
# cost the demo's match 4 %).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-fno-semantic-interposition)
endif()

option(NLOCSM_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)
option(NLOCSM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NLOCSM_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(NLOCSM_BUILD_RTL "Simulate rtl/ with Verilator (nlocsm match --engine rtl, RTL tests)" ON)
set(NLOCSM_RTL_CONFIGURATIONS "" CACHE STRING
    "Configurations of rtl/configurations.txt marked sim that are verilated; empty: all of them")
set(NLOCSM_GATE_LEVEL_CONFIGURATIONS paper CACHE STRING
    "Configurations of rtl/configurations.txt also simulated as Yosys gate-level netlists (with NLOCSM_BUILD_RTL and yosys); empty: none")
option(NLOCSM_MATCH_UNIT_MODELS
       "Verilate the whole-match unit's RTL units and build their tests (with NLOCSM_BUILD_RTL)" ON)
option(NLOCSM_MATCH_UNIT_SWEEPS
       "Also verilate the whole-match unit's units at the lane, bank and width counts the top does not use, and test them there (long: not in CI)" OFF)
option(NLOCSM_BUILD_PYTHON "Build the Python module (pybind11, numpy)" ON)
option(NLOCSM_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang; the fuzz preset)" OFF)
option(NLOCSM_BUILD_ROS "ROS 1 bags (nlocsm slam / localize BAG.bag) and the node (ros/), when Debian's ROS 1 packages are found" ON)
option(NLOCSM_BUILD_ROS_NODE "The ROS 1 node and its tests on the middleware (with NLOCSM_BUILD_ROS)" ON)
set(NLOCSM_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH
    "The shared/ folder with the benchmark cases (optional; tests that need it skip without it)")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O3 turns on the loop vectoriser for the correlative search kernels.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_path(STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)
find_package(Ceres 2.1 REQUIRED)

add_library(nlocsm_warnings INTERFACE)
target_compile_options(nlocsm_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                 -Wno-sign-conversion)
if(NLOCSM_NATIVE)
  # GCC 12 reports maybe-uninitialized inside its own AVX-512 intrinsic headers when Eigen's
  # 3x3 code is vectorised for them (not in this project's code).
  target_compile_options(nlocsm_warnings INTERFACE -march=native -Wno-maybe-uninitialized)
endif()

# Core: the algorithm, no I/O.
add_library(nlocsm_core
  src/core/pose2d.cpp
  src/core/point_scan.cpp
  src/core/probability_grid.cpp
  src/core/grid_pyramid.cpp
  src/core/correlative_search.cpp
  src/core/branch_and_bound_search.cpp
  src/core/gauss_newton_refiner.cpp
  src/core/match_config.cpp
  src/core/match_status.cpp
  src/core/matching_engine.cpp
  src/core/scan_matcher.cpp)
target_include_directories(nlocsm_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(nlocsm_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:nlocsm_warnings>)
# The headers use C++20 (std::span, defaulted comparisons): so must every user of the package.
target_compile_features(nlocsm_core PUBLIC cxx_std_20)

# Synthetic scenes (polygon worlds, ray casting): used by the demo, tests and benchmarks.
add_library(nlocsm_sim
  src/sim/polygon_world.cpp
  src/sim/scenes.cpp
  src/sim/robot_run.cpp)
target_link_libraries(nlocsm_sim PUBLIC nlocsm_core PRIVATE $<BUILD_INTERFACE:nlocsm_warnings>)

# Accelerator model: bit-accurate fixed-point datapath, CORDIC, cycle-accurate pipeline,
# register-level interface and its driver (a MatchingEngine).
add_library(nlocsm_accel
  src/accel/fixed_point.cpp
  src/accel/cordic.cpp
  src/accel/fixed_point_datapath.cpp
  src/accel/fixed_point_solver.cpp
  src/accel/match_unit.cpp
  src/accel/pipeline_timing.cpp
  src/accel/accelerator_model.cpp
  src/accel/fixed_point_engine.cpp)
target_link_libraries(nlocsm_accel PUBLIC nlocsm_core PRIVATE $<BUILD_INTERFACE:nlocsm_warnings>)
# The read master's system memory, fetch rules and build-information registers.
target_sources(nlocsm_accel PRIVATE src/accel/read_master.cpp)

# The paper's accelerator experiments on the model (NRMSE, corner match, bit sweep, timing).
add_library(nlocsm_accel_experiments src/accel/experiments.cpp)
target_link_libraries(nlocsm_accel_experiments PUBLIC nlocsm_accel nlocsm_sim PRIVATE $<BUILD_INTERFACE:nlocsm_warnings>)

# SLAM front end: submaps, log-odds insertion, motion model (no I/O).
add_library(nlocsm_slam
  src/slam/slam_config.cpp
  src/slam/occupancy_update_table.cpp
  src/slam/submap.cpp
  src/slam/motion_model.cpp
  src/slam/match_covariance.cpp
  src/slam/scan_geometry.cpp
  src/slam/slam_front_end.cpp
  src/slam/pose_graph.cpp
  src/slam/loop_closure_search.cpp
  src/slam/submap_trimmer.cpp
  src/slam/slam_state.cpp
  src/slam/slam_back_end.cpp
  src/slam/trajectory_store.cpp
  src/slam/slam.cpp)
find_package(Threads REQUIRED)
target_link_libraries(nlocsm_slam PUBLIC nlocsm_core Threads::Threads PRIVATE $<BUILD_INTERFACE:nlocsm_warnings> Ceres::ceres)

# Localization on a fixed map: tracking, global search, hypotheses (no I/O).
add_library(nlocsm_localization
  src/localization/localization_state.cpp
  src/localization/localizer_config.cpp
  src/localization/see_through.cpp
  src/localization/localizer.cpp)
target_link_libraries(nlocsm_localization PUBLIC nlocsm_core nlocsm_slam PRIVATE $<BUILD_INTERFACE:nlocsm_warnings>)

# I/O: map_server maps, match-batch JSONL, PNG pictures.
find_package(ZLIB REQUIRED)
add_library(nlocsm_io
  src/io/carmen_log.cpp
  src/io/carmen_slam.cpp
  src/io/slam_config_io.cpp
  src/io/localizer_config_io.cpp
  src/io/slam_state_io.cpp
  src/io/map_io.cpp
  src/io/match_batch_io.cpp
  src/io/png_writer.cpp
  src/io/plot.cpp)
target_link_libraries(nlocsm_io PUBLIC nlocsm_core nlocsm_slam nlocsm_localization PRIVATE $<BUILD_INTERFACE:nlocsm_warnings> yaml-cpp
                      $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> ZLIB::ZLIB)
target_include_directories(nlocsm_io PRIVATE ${STB_INCLUDE_DIR})

# RTL simulation: Verilator models of rtl/ and the bus that drives them.
if(NLOCSM_BUILD_RTL)
  find_package(verilator 5.006 QUIET HINTS $ENV{VERILATOR_ROOT})
  if(verilator_FOUND)
    add_subdirectory(src/rtlsim)
  else()
    message(STATUS "nlocsm: verilator not found: the RTL simulation, nlocsm match --engine rtl "
                   "and the RTL tests are left out (scripts/install-deps.sh installs verilator)")
  endif()
endif()

# ROS 1 (Debian's packages, no catkin): the bag reader and the node, each built when its
# packages are found (cmake/ros1.cmake; scripts/install-deps.sh installs them).
if(NLOCSM_BUILD_ROS)
  include(cmake/ros1.cmake)
  if(TARGET nlocsm_ros1_bag)
    add_subdirectory(src/rosbag)
  else()
    message(STATUS "nlocsm: ROS 1 bag input left out (nlocsm slam / localize read Carmen logs "
                   "only): not found: ${NLOCSM_ROS1_BAG_MISSING} (scripts/install-deps.sh)")
  endif()
  if(NOT NLOCSM_BUILD_ROS_NODE)
    message(STATUS "nlocsm: the ROS 1 node (ros/) left out: NLOCSM_BUILD_ROS_NODE is OFF")
  elseif(NOT TARGET nlocsm_ros1_node)
    message(STATUS "nlocsm: the ROS 1 node (ros/) left out: not found: "
                   "${NLOCSM_ROS1_NODE_MISSING} (scripts/install-deps.sh)")
  endif()
endif()

add_executable(nlocsm
  apps/nlocsm_main.cpp
  apps/match_command.cpp
  apps/demo_command.cpp
  apps/accel_command.cpp
  apps/accelerator_engine.cpp
  apps/slam_command.cpp
  apps/localize_command.cpp
  apps/map_preview.cpp)
target_link_libraries(nlocsm PRIVATE nlocsm_core nlocsm_slam nlocsm_localization nlocsm_accel nlocsm_accel_experiments nlocsm_io
                      nlocsm_sim nlocsm_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
if(TARGET nlocsm_rtlsim)
  target_link_libraries(nlocsm PRIVATE nlocsm_rtlsim)
endif()
# The input of nlocsm slam / localize: Carmen logs, and ROS 1 bags when nlocsm_rosbag is built.
target_sources(nlocsm PRIVATE apps/scan_source.cpp apps/carmen_scan_source.cpp apps/pose_argument.cpp)
if(TARGET nlocsm_rosbag)
  target_sources(nlocsm PRIVATE apps/bag_scan_source.cpp)
  target_link_libraries(nlocsm PRIVATE nlocsm_rosbag)
  target_compile_definitions(nlocsm PRIVATE NLOCSM_HAVE_ROSBAG)
endif()

# The installed package: nlocsm::core (Eigen only), nlocsm::accel, nlocsm::slam, nlocsm::io,
# the headers, the nlocsm executable and lib/cmake/nlocsm/ (find_package(nlocsm)).
foreach(part core accel slam localization io)
  add_library(nlocsm::${part} ALIAS nlocsm_${part})
  set_target_properties(nlocsm_${part} PROPERTIES EXPORT_NAME ${part})
endforeach()
set(NLOCSM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/nlocsm)
# One export per library, so that find_package(nlocsm COMPONENTS core) needs Eigen alone.
foreach(part core accel slam localization io)
  install(TARGETS nlocsm_${part} EXPORT nlocsm-${part}-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT nlocsm-${part}-targets NAMESPACE nlocsm:: DESTINATION ${NLOCSM_CMAKE_DIR})
endforeach()
install(TARGETS nlocsm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The simulation and the Verilator bus stay inside the build: no installed target carries them.
install(DIRECTORY include/nlocsm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        PATTERN sim EXCLUDE PATTERN rtlsim EXCLUDE
        PATTERN experiments.hpp EXCLUDE)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/nlocsmConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/nlocsmConfig.cmake
                              INSTALL_DESTINATION ${NLOCSM_CMAKE_DIR})
# 0.x: a minor release may change the API.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/nlocsmConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/nlocsmConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/nlocsmConfigVersion.cmake
        DESTINATION ${NLOCSM_CMAKE_DIR})

if(NLOCSM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The node shares the bag reader's scan rules and its tests play bags: it needs both.
if(TARGET nlocsm_ros1_node AND TARGET nlocsm_rosbag AND NLOCSM_BUILD_ROS_NODE)
  add_subdirectory(ros)
endif()
if(NLOCSM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(NLOCSM_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(NLOCSM_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
