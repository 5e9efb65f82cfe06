#pragma once
// A check of a ROS 1 bag's structure before rosbag_storage reads it. rosbag_storage 1.15 trusts
// the lengths inside a chunk: a corrupt chunk makes it read past its buffer (a segmentation
// fault in Bag::readHeaderFromBuffer) or allocate whatever a garbled length says. This walks
// what it will read (version 2.0: the file header, the index, every chunk's index records, every
// indexed record inside the decompressed chunks, and the lengths inside the LaserScan, TFMessage
// and Odometry messages) and says what is wrong. Plain C++17, no ROS types.

#include <string>

namespace nlocsm::bag {

/// Empty when rosbag_storage can read the bag safely (or will refuse it by itself: not a bag, no
/// index); otherwise what is corrupt, e.g. "chunk at byte 4242: record at offset 17 runs past the
/// chunk's 2000 bytes".
std::string bag_file_problem(const std::string& path);

}  // namespace nlocsm::bag
