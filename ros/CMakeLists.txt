# The ROS 1 node (filled in by the node work).
