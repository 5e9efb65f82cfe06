# The node's tests. Unit tests of the node core (C++17 against its headers, no ROS), and the node
# on the real middleware (nlocsm_node_test: a rosmaster of its own, the node, roslaunch and
# rosbag play as processes) on the first minutes of ../shared's intel bag, which the fixture
# ros_node_data prepares (skipped without ../shared).

find_package(GTest REQUIRED)
include(GoogleTest)

foreach(unit transform_wait_queue_test range_scan_test)
  add_executable(${unit} ${unit}.cpp)
  target_link_libraries(${unit} PRIVATE nlocsm_ros_core nlocsm_warnings GTest::gtest_main)
  set_target_properties(${unit} PROPERTIES CXX_STANDARD 17)
  gtest_discover_tests(${unit} DISCOVERY_TIMEOUT 60)
endforeach()

add_executable(nlocsm_node_test
  node_test.cpp
  child_process.cpp
  ros_master.cpp
  node_observer.cpp
  stamped_trajectory.cpp)
target_link_libraries(nlocsm_node_test PRIVATE nlocsm_ros1_node nlocsm_ros1_bag
                      ${NLOCSM_ROS1_NODE_TF2} nlocsm_warnings GTest::gtest)
set_target_properties(nlocsm_node_test PROPERTIES CXX_STANDARD 17)
set(NLOCSM_NODE_TEST_DATA ${CMAKE_CURRENT_BINARY_DIR}/data)
target_compile_definitions(nlocsm_node_test PRIVATE
  NLOCSM_NODE_TEST_DATA="${NLOCSM_NODE_TEST_DATA}"
  NLOCSM_NODE_EXECUTABLE="$<TARGET_FILE:nlocsm_node>"
  NLOCSM_ROS_PACKAGE_PARENT="${CMAKE_CURRENT_BINARY_DIR}/.."
  NLOCSM_CLI="$<TARGET_FILE:nlocsm>")
add_dependencies(nlocsm_node_test nlocsm_node nlocsm nlocsm_bag_excerpt)

# The first 3 minutes: 913 scans, a few rooms and a loop of the corridor.
add_test(NAME ros_node_data
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/prepare_node_data.sh ${NLOCSM_SHARED_DIR}
                 ${NLOCSM_NODE_TEST_DATA} 180 $<TARGET_FILE:nlocsm> $<TARGET_FILE:nlocsm_bag_excerpt>)
set_tests_properties(ros_node_data PROPERTIES FIXTURES_SETUP ros_node_data SKIP_RETURN_CODE 77
                     TIMEOUT 300)
foreach(suite slam launch localization)
  string(SUBSTRING ${suite} 0 1 first)
  string(TOUPPER ${first} first)
  string(SUBSTRING ${suite} 1 -1 rest)
  add_test(NAME ros_node_${suite}
           COMMAND nlocsm_node_test --gtest_filter=Node${first}${rest}.*
                   --out=${CMAKE_CURRENT_BINARY_DIR}/ros_node_${suite})
  set_tests_properties(ros_node_${suite} PROPERTIES FIXTURES_REQUIRED ros_node_data TIMEOUT 900)
endforeach()
