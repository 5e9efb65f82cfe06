# The ROS 1 bag reader (filled in by the bag-input work).
