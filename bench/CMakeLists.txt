add_executable(nlocsm_bench bench_matchers.cpp)
target_link_libraries(nlocsm_bench PRIVATE nlocsm_core nlocsm_accel nlocsm_sim nlocsm_warnings
                      benchmark::benchmark)
# The streaming SLAM over a long synthetic run (memory and time per scan, by tenths).
add_executable(nlocsm_slam_long_run slam_long_run.cpp)
target_link_libraries(nlocsm_slam_long_run PRIVATE nlocsm_slam nlocsm_sim nlocsm_warnings)
