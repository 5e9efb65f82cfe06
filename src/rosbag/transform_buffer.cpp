// Compiled as C++17: ROS 1's headers do not compile as C++20.
#include "nlocsm/rosbag/transform_buffer.hpp"
#include "nlocsm/rosbag/ros_conversions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <unordered_map>
#include <unordered_set>

#include <geometry_msgs/TransformStamped.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2/utils.h>

namespace nlocsm::bag {

namespace {

bool finite(const TransformMessage& t) {
  for (const double v : {t.x, t.y, t.z, t.qx, t.qy, t.qz, t.qw}) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

std::uint64_t nanoseconds(const Stamp& s) {
  return static_cast<std::uint64_t>(s.sec) * 1000000000u + s.nsec;
}

}  // namespace

const char* to_string(TransformRefusal r) {
  switch (r) {
    case TransformRefusal::kNone:
      return "none";
    case TransformRefusal::kNoFrame:
      return "without_frame";
    case TransformRefusal::kSelf:
      return "to_itself";
    case TransformRefusal::kNotFinite:
      return "not_finite";
    case TransformRefusal::kBadQuaternion:
      return "bad_quaternion";
    case TransformRefusal::kRepeatedStamp:
      return "repeated_stamp";
    case TransformRefusal::kBadStamp:
      return "bad_stamp";
  }
  return "unknown";
}

std::string tf2_frame_name(const std::string& frame) {
  return !frame.empty() && frame[0] == '/' ? frame.substr(1) : frame;
}

struct TransformBuffer::Impl {
  explicit Impl(double cache_seconds) : core(ros::Duration(cache_seconds)) {}
  tf2::BufferCore core;
  // The stamps each child frame has: tf2 ignores a second transform at one of them.
  std::unordered_map<std::string, std::unordered_set<std::uint64_t>> stamps;
};

TransformBuffer::TransformBuffer(double cache_seconds)
    : impl_(std::make_unique<Impl>(cache_seconds)) {}

TransformBuffer::~TransformBuffer() = default;

TransformRefusal TransformBuffer::add(const TransformMessage& t, bool is_static) {
  const std::string parent = tf2_frame_name(t.parent), child = tf2_frame_name(t.child);
  if (parent.empty() || child.empty()) return TransformRefusal::kNoFrame;
  if (parent == child) return TransformRefusal::kSelf;
  if (t.stamp.nsec >= 1000000000u) return TransformRefusal::kBadStamp;
  if (!finite(t)) return TransformRefusal::kNotFinite;
  const double norm2 = t.qx * t.qx + t.qy * t.qy + t.qz * t.qz + t.qw * t.qw;
  if (!(std::abs(norm2 - 1.0) < 0.01)) return TransformRefusal::kBadQuaternion;
  if (!is_static && !impl_->stamps[child].insert(nanoseconds(t.stamp)).second) {
    return TransformRefusal::kRepeatedStamp;
  }
  geometry_msgs::TransformStamped m = to_ros(t);
  m.header.frame_id = parent;
  m.child_frame_id = child;
  impl_->core.setTransform(m, "bag", is_static);
  return TransformRefusal::kNone;
}

namespace {

Lookup lookup_in(const tf2::BufferCore& core, const std::string& target, const std::string& source,
                 const ros::Time& time) {
  Lookup out;
  try {
    const geometry_msgs::TransformStamped t =
        core.lookupTransform(tf2_frame_name(target), tf2_frame_name(source), time);
    const auto& r = t.transform.rotation;
    const tf2::Quaternion q(r.x, r.y, r.z, r.w);
    out.pose = {t.transform.translation.x, t.transform.translation.y, tf2::getYaw(q)};
    // The source's z axis in the target frame: its z component is cos(tilt).
    const double n2 = r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w;
    const double cos_tilt = 1.0 - 2.0 * (r.x * r.x + r.y * r.y) / n2;
    out.tilt = std::acos(std::clamp(cos_tilt, -1.0, 1.0));
    out.stamp = from_ros(t.header.stamp);
    out.ok = true;
  } catch (const tf2::LookupException& e) {
    out.failure = LookupFailure::kUnknownFrame;
    out.error = e.what();
  } catch (const tf2::ConnectivityException& e) {
    out.failure = LookupFailure::kNotConnected;
    out.error = e.what();
  } catch (const tf2::ExtrapolationException& e) {
    out.failure = LookupFailure::kExtrapolation;
    out.error = e.what();
  } catch (const std::exception& e) {
    out.failure = LookupFailure::kOther;
    out.error = e.what();
  }
  return out;
}

}  // namespace

Lookup TransformBuffer::lookup(const std::string& target, const std::string& source,
                               const Stamp& stamp) const {
  try {
    return lookup_in(impl_->core, target, source, ros::Time(stamp.sec, stamp.nsec));
  } catch (const std::exception& e) {  // a stamp ros::Time refuses (nsec past a second)
    Lookup out;
    out.failure = LookupFailure::kOther;
    out.error = e.what();
    return out;
  }
}

Lookup TransformBuffer::latest(const std::string& target, const std::string& source) const {
  return lookup_in(impl_->core, target, source, ros::Time(0));
}

}  // namespace nlocsm::bag
