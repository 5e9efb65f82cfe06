# Debian's ROS 1 packages (bookworm: 1.15/1.16), found without catkin.
#
# Two interface targets, each defined only when all its parts are found:
#   nlocsm_ros1_bag   rosbag_storage + tf2 + the message headers: reading and writing bags
#   nlocsm_ros1_node  roscpp + tf2_ros + the message and service headers: the node
# NLOCSM_ROS1_BAG_MISSING / NLOCSM_ROS1_NODE_MISSING say what was not found.
#
# What the Debian packages need:
# - ROS 1's generated message headers do not compile as C++20 (they use
#   std::allocator<void>::rebind, removed in C++20): every file that includes a ROS header is
#   compiled as C++17, in a target that does not link the C++20 nlocsm libraries.
# - rosbag/bag.h includes pluginlib, which Debian ships in ROS 2's layout
#   (include/<package>/<package>/) with its ROS 2 dependencies (class_loader, rcpputils,
#   rcutils, ament_index_cpp); rosbag_storage.pc names none of them.
# - The reader checks bz2 chunks itself (libbz2, which rosbag_storage decompresses them with).

set(_nlocsm_ros1_bag_headers
  rosbag/bag.h tf2/buffer_core.h sensor_msgs/LaserScan.h nav_msgs/Odometry.h
  tf2_msgs/TFMessage.h geometry_msgs/TransformStamped.h bzlib.h)
set(_nlocsm_ros1_bag_libs rosbag_storage roslz4 bz2 tf2 roscpp_serialization rostime cpp_common
                          console_bridge boost_filesystem boost_system)
set(_nlocsm_ros1_node_headers
  ros/ros.h tf2_ros/transform_listener.h tf2_ros/transform_broadcaster.h
  tf2_ros/message_filter.h message_filters/subscriber.h nav_msgs/OccupancyGrid.h
  nav_msgs/MapMetaData.h nav_msgs/Path.h geometry_msgs/PoseWithCovarianceStamped.h
  std_srvs/Empty.h std_srvs/Trigger.h diagnostic_msgs/DiagnosticArray.h)
set(_nlocsm_ros1_node_libs roscpp tf2_ros tf2 message_filters rosconsole xmlrpcpp
                           roscpp_serialization rostime cpp_common boost_system boost_thread)
# Where Debian puts the ROS 2-layout headers that rosbag/bag.h pulls in.
set(_nlocsm_ros1_layout_dirs pluginlib class_loader rcpputils rcutils ament_index_cpp)

function(_nlocsm_ros1_find kind headers libs out_target out_missing)
  set(missing "")
  set(dirs "")
  foreach(h IN LISTS headers)
    string(MAKE_C_IDENTIFIER "NLOCSM_ROS1_H_${h}" var)
    find_path(${var} ${h})
    if(${var})
      list(APPEND dirs ${${var}})
    else()
      list(APPEND missing ${h})
    endif()
  endforeach()
  set(found_libs "")
  foreach(l IN LISTS libs)
    string(MAKE_C_IDENTIFIER "NLOCSM_ROS1_L_${l}" var)
    find_library(${var} ${l})
    if(${var})
      list(APPEND found_libs ${${var}})
    else()
      list(APPEND missing lib${l})
    endif()
  endforeach()
  if(kind STREQUAL "bag")
    foreach(d IN LISTS _nlocsm_ros1_layout_dirs)
      string(MAKE_C_IDENTIFIER "NLOCSM_ROS1_D_${d}" var)
      find_path(${var} ${d}/${d} PATHS /usr/include NO_DEFAULT_PATH)
      if(${var})
        list(APPEND dirs ${${var}}/${d})
      else()
        list(APPEND missing ${d}/${d})
      endif()
    endforeach()
  endif()
  if(missing)
    set(${out_missing} "${missing}" PARENT_SCOPE)
    return()
  endif()
  list(REMOVE_DUPLICATES dirs)
  add_library(${out_target} INTERFACE)
  target_include_directories(${out_target} SYSTEM INTERFACE ${dirs})
  target_link_libraries(${out_target} INTERFACE ${found_libs})
  set(${out_missing} "" PARENT_SCOPE)
endfunction()

_nlocsm_ros1_find(bag "${_nlocsm_ros1_bag_headers}" "${_nlocsm_ros1_bag_libs}"
                  nlocsm_ros1_bag NLOCSM_ROS1_BAG_MISSING)
_nlocsm_ros1_find(node "${_nlocsm_ros1_node_headers}" "${_nlocsm_ros1_node_libs}"
                  nlocsm_ros1_node NLOCSM_ROS1_NODE_MISSING)
