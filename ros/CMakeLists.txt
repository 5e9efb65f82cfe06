# The ROS 1 node (Debian's roscpp, no catkin); add_subdirectory'd when cmake/ros1.cmake found the
# node's packages (nlocsm_ros1_node).
#
#   nlocsm_ros_core     C++20: Slam / Localizer / map and state files behind plain C++17
#                       headers (core/include/nlocsm_node); no ROS. A ROS 2 node would link it.
#   nlocsm_node         C++17: the ROS 1 layer over it (ROS 1's message headers are not C++20)
#   nlocsm_bag_excerpt  C++17: the first seconds of a bag as a bag (the tests' and eval's input)
#   nlocsm_map_png      C++20: a map_server map (~save_map's) as a PNG
#
# The package folder ${CMAKE_CURRENT_BINARY_DIR}/nlocsm holds package.xml, nlocsm_node and the
# launch files: with its parent on ROS_PACKAGE_PATH, rosrun and roslaunch find the node.

set(NLOCSM_ROS_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/nlocsm)

# The core's INTERFACE must not carry cxx_std_20 (the node is C++17): the nlocsm libraries are
# linked PRIVATE, which a static library passes on as link-only.
add_library(nlocsm_ros_core STATIC
  core/src/conversions.cpp
  core/src/range_scan.cpp
  core/src/scan_timing_log.cpp
  core/src/slam_session.cpp
  core/src/localizer_session.cpp)
target_include_directories(nlocsm_ros_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core/include)
# Its scan type is the bag reader's plain struct: nlocsm_rosbag_messages (C++17) comes with it.
target_link_libraries(nlocsm_ros_core PUBLIC nlocsm_rosbag_messages
                      PRIVATE nlocsm_core nlocsm_slam nlocsm_localization nlocsm_io nlocsm_rosbag
                              nlocsm_warnings)
set_target_properties(nlocsm_ros_core PROPERTIES CXX_STANDARD 20)

add_executable(nlocsm_node
  node/main.cpp
  node/node_parameters.cpp
  node/ros_messages.cpp
  node/nlocsm_node.cpp)
target_link_libraries(nlocsm_node PRIVATE nlocsm_ros_core nlocsm_ros1_node nlocsm_warnings)
set_target_properties(nlocsm_node PROPERTIES CXX_STANDARD 17
                      RUNTIME_OUTPUT_DIRECTORY ${NLOCSM_ROS_PACKAGE_DIR})

configure_file(package.xml.in ${NLOCSM_ROS_PACKAGE_DIR}/package.xml @ONLY)
foreach(launch slam_bag.launch localization.launch)
  configure_file(launch/${launch} ${NLOCSM_ROS_PACKAGE_DIR}/launch/${launch} COPYONLY)
endforeach()

add_executable(nlocsm_map_png tools/map_png.cpp)
target_link_libraries(nlocsm_map_png PRIVATE nlocsm_io nlocsm_warnings)

# (The node is built only with the bag reader: nlocsm_ros1_bag is there.)
add_executable(nlocsm_bag_excerpt tools/bag_excerpt.cpp)
target_link_libraries(nlocsm_bag_excerpt PRIVATE nlocsm_ros1_bag nlocsm_warnings)
set_target_properties(nlocsm_bag_excerpt PROPERTIES CXX_STANDARD 17)

if(NLOCSM_BUILD_TESTS)
  add_subdirectory(test)
endif()
