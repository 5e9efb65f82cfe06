find_package(GTest REQUIRED)
include(GoogleTest)

add_library(nlocsm_test_support INTERFACE)
target_include_directories(nlocsm_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

function(nlocsm_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE nlocsm_core nlocsm_accel nlocsm_accel_experiments nlocsm_io
                        nlocsm_sim nlocsm_test_support
                        nlocsm_warnings GTest::gtest_main ${ARGN})
  target_compile_definitions(${name} PRIVATE
    NLOCSM_SHARED_DIR="${NLOCSM_SHARED_DIR}"
    NLOCSM_CLI="$<TARGET_FILE:nlocsm>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

nlocsm_test(pose2d_test)
nlocsm_test(point_scan_test)
nlocsm_test(probability_grid_test)
nlocsm_test(grid_pyramid_test)
nlocsm_test(bilinear_interpolator_test)
nlocsm_test(gauss_newton_refiner_test)
nlocsm_test(correlative_search_test)
nlocsm_test(scan_matcher_test)
nlocsm_test(bad_input_test)
nlocsm_test(map_io_test)
nlocsm_test(match_batch_io_test)
nlocsm_test(command_line_test)
nlocsm_test(shared_cases_test)
nlocsm_test(fixed_point_test)
nlocsm_test(cordic_test)
nlocsm_test(pipeline_timing_test)
nlocsm_test(fixed_point_datapath_test)
nlocsm_test(fixed_point_engine_test)
add_dependencies(command_line_test nlocsm)
