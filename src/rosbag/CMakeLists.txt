# The ROS 1 bag reader, in two libraries because ROS 1's message headers do not compile as C++20
# (cmake/ros1.cmake):
#   nlocsm_rosbag_messages  C++17, the only code that includes ROS headers: opens the bag,
#                           reads its messages into plain structs, keeps the tf2::BufferCore;
#                           its headers hold no ROS and no nlocsm type.
#   nlocsm_rosbag           C++20, the nlocsm side: the topic rules, which scans are bad, and
#                           the bag as slam::SlamScan in two passes (what nlocsm links).
add_library(nlocsm_rosbag_messages STATIC
  bag_file_check.cpp
  bag_file.cpp
  transform_buffer.cpp)
set_target_properties(nlocsm_rosbag_messages PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                                                        CXX_EXTENSIONS OFF)
target_include_directories(nlocsm_rosbag_messages PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(nlocsm_rosbag_messages PRIVATE nlocsm_ros1_bag nlocsm_warnings)

add_library(nlocsm_rosbag STATIC
  bag_topics.cpp
  laser_scan_rules.cpp
  bag_scan_reader.cpp)
target_link_libraries(nlocsm_rosbag PUBLIC nlocsm_core nlocsm_slam nlocsm_rosbag_messages
                      PRIVATE nlocsm_warnings)
