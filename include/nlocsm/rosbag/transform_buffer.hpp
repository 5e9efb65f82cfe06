#pragma once
// A tf2::BufferCore holding a whole bag's transforms, and lookups in it: the odometry at a
// scan's stamp (tf2's interpolation: linear in translation, slerp in rotation) and the laser's
// mount. The ROS node looks the same frames up in a tf2_ros::Buffer (a BufferCore), so both get
// the same poses. Plain C++17 with the tf2 objects behind a pointer (see bag_messages.hpp).

#include <memory>
#include <string>

#include "nlocsm/rosbag/bag_messages.hpp"

namespace nlocsm::bag {

/// Why add() refused a transform: what tf2 would refuse with a warning on standard error, or
/// (a repeated stamp) ignore.
enum class TransformRefusal {
  kNone,
  kNoFrame,        ///< frame_id or child_frame_id empty
  kSelf,           ///< frame_id == child_frame_id
  kNotFinite,      ///< a NaN or infinite translation or rotation
  kBadQuaternion,  ///< squared norm off 1 by 0.01 or more (tf2's test)
  kRepeatedStamp,  ///< the child frame already has a transform at this stamp
  kBadStamp,       ///< nanoseconds of 1e9 or more (ros::Time would overflow normalising them)
};
/// "without_frame", "to_itself", "not_finite", "bad_quaternion", "repeated_stamp", "bad_stamp"
/// ("none").
const char* to_string(TransformRefusal r);

/// Why a lookup failed (tf2's exceptions).
enum class LookupFailure {
  kNone,
  kUnknownFrame,   ///< a frame the buffer never heard of
  kNotConnected,   ///< both known, no chain of transforms between them
  kExtrapolation,  ///< the stamp is before the first or after the last transform of the chain
  kOther,          ///< an invalid frame name or stamp
};

struct Lookup {
  bool ok = false;
  Pose2 pose;  ///< the source frame in the target frame; yaw by tf2::getYaw
  /// The angle between the two frames' z axes (0: the source turns about the target's z only).
  double tilt = 0.0;
  /// The transform's stamp: the stamp asked, or for latest() the chain's latest common time
  /// (0 when every link is static).
  Stamp stamp;
  LookupFailure failure = LookupFailure::kNone;
  std::string error;  ///< tf2's message
};

class TransformBuffer {
 public:
  /// `cache_seconds`: how far back from its newest transform a frame keeps them (the span of
  /// the bag's stamps, so that nothing is dropped).
  explicit TransformBuffer(double cache_seconds);
  ~TransformBuffer();
  TransformBuffer(const TransformBuffer&) = delete;
  TransformBuffer& operator=(const TransformBuffer&) = delete;

  /// Adds a transform (a leading '/' of a frame is dropped, as tf2 does), or says why not.
  TransformRefusal add(const TransformMessage& transform, bool is_static);
  /// The pose of `source` in `target` at `stamp`, as tf2::BufferCore::lookupTransform(target,
  /// source, stamp) gives it.
  Lookup lookup(const std::string& target, const std::string& source, const Stamp& stamp) const;
  /// The same at the latest time the chain is known (ros::Time(0)).
  Lookup latest(const std::string& target, const std::string& source) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// `frame` without its leading '/' (tf2 names frames without it; old bags have it).
std::string tf2_frame_name(const std::string& frame);

}  // namespace nlocsm::bag
