#include "nlocsm/rosbag/bag_scan_reader.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "nlocsm/rosbag/bag_topics.hpp"
#include "nlocsm/rosbag/laser_scan_rules.hpp"

namespace nlocsm::bag {

namespace {

constexpr const char* kTf = "/tf";
constexpr const char* kTfStatic = "/tf_static";
// Two laser frames whose mounts differ by at most this are one mount.
constexpr double kSameMount = 1e-6;  // m and rad

constexpr TransformRefusal kRefusals[] = {
    TransformRefusal::kNoFrame,       TransformRefusal::kSelf,
    TransformRefusal::kNotFinite,     TransformRefusal::kBadQuaternion,
    TransformRefusal::kRepeatedStamp, TransformRefusal::kBadStamp};

std::string stamp_text(const Stamp& s) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%u.%09u", s.sec, s.nsec);
  return buf;
}

std::string pose_text(const Pose2D& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g, %.9g)", p.x, p.y, p.theta);
  return buf;
}

}  // namespace

struct BagScanReader::FrameTally {
  std::string frame;
  std::size_t good = 0;                   // good scans in it
  std::size_t first_at = 0, last_at = 0;  // their first and last message index
  double first_stamp = 0.0, last_stamp = 0.0;
};

struct BagScanReader::PendingTransform {
  TransformMessage transform;
  std::string topic;
  std::size_t index = 0;  // of its message on the topic
  bool is_static = false;
  bool odometry = false;  // an Odometry message's pose
};

std::size_t BagCounts::bad_total() const {
  std::size_t n = 0;
  for (const auto& [reason, count] : bad) n += count;
  return n;
}

std::size_t BagCounts::without_odometry_total() const {
  std::size_t n = 0;
  for (const auto& [reason, count] : without_odometry) n += count;
  return n;
}

BagScanReader::BagScanReader(const std::filesystem::path& path, const BagInputOptions& options)
    : name_(path.string()), options_(options), file_(path.string()) {
  for (const char* r : {"unreadable_scan", "bad_geometry", "wrong_length", "no_mount",
                        "tilted_mount", "other_mount", "unreadable_tf"}) {
    counts_.bad[r] = 0;
  }
  for (const TransformRefusal r : kRefusals)
    counts_.bad[std::string("transform_") + to_string(r)] = 0;
  if (options_.use_odometry) {
    for (const char* r : {"before_odometry", "after_odometry", "no_odometry_transform",
                          "odometry_lookup_failed", "zero_stamp"}) {
      counts_.without_odometry[r] = 0;
    }
  }
  if (options_.uses_odometry_topic()) {
    counts_.bad["unreadable_odometry"] = counts_.bad["odometry_other_frames"] = 0;
    for (const TransformRefusal r : kRefusals)
      counts_.bad[std::string("odometry_") + to_string(r)] = 0;
  }
  first_pass();
  scans_ = file_.read({{rules_.scan_topic, MessageKind::kLaserScan}});
}

BagScanReader::~BagScanReader() = default;

void BagScanReader::bad(const std::string& reason, const std::string& topic, std::size_t index,
                        const Stamp* stamp, const std::string& what) {
  ++counts_.bad[reason];
  if (problem_count_++ < kProblemsKept) {
    problems_.push_back(name_ + ": " + topic + " message " + std::to_string(index) +
                        (stamp ? " at " + stamp_text(*stamp) : std::string()) + ": " + what);
  }
}

void BagScanReader::first_pass() {
  rules_.topics = file_.topics();
  rules_.scan_topic = choose_scan_topic(rules_.topics, options_.scan_topic, name_);
  rules_.scan_messages = file_.topic(rules_.scan_topic)->messages;
  const bool odometry_topic = options_.uses_odometry_topic();
  if (odometry_topic) check_odometry_topic(rules_.topics, options_.odometry_topic, name_);

  std::vector<std::pair<std::string, MessageKind>> topics = {
      {rules_.scan_topic, MessageKind::kLaserScan},
      {kTf, MessageKind::kTransforms},
      {kTfStatic, MessageKind::kTransforms}};
  if (odometry_topic) topics.emplace_back(options_.odometry_topic, MessageKind::kOdometry);
  // Transforms are kept until the pass ends: the buffer's cache must span all their stamps.
  std::vector<PendingTransform> pending;
  // Scan frames in the order they first appear, with their good scans (the bad ones are
  // counted in the second pass, which skips them).
  std::vector<FrameTally> frames;
  std::map<std::string, std::size_t> index;  // messages so far, by topic
  const std::unique_ptr<MessageReader> reader = file_.read(topics);
  BagMessage m;
  while (reader->next(m)) {
    const std::size_t at = index[m.topic]++;
    switch (m.kind) {
      case MessageKind::kLaserScan: {
        if (!m.error.empty() || check_laser_scan(m.scan) != ScanFault::kNone) break;
        auto f = std::find_if(frames.begin(), frames.end(),
                              [&](const FrameTally& e) { return e.frame == m.scan.frame_id; });
        const double stamp = m.scan.stamp.seconds();
        if (f == frames.end()) {
          f = frames.insert(frames.end(), {m.scan.frame_id, 0, at, at, stamp, stamp});
        }
        ++f->good;
        f->last_at = at;
        f->last_stamp = stamp;
        break;
      }
      case MessageKind::kTransforms:
        if (!m.error.empty()) {
          bad("unreadable_tf", m.topic, at, nullptr, m.error);
          break;
        }
        for (const TransformMessage& t : m.transforms) {
          pending.push_back({t, m.topic, at, m.topic == kTfStatic, false});
        }
        break;
      case MessageKind::kOdometry:
        if (!m.error.empty()) {
          bad("unreadable_odometry", m.topic, at, nullptr, m.error);
          break;
        }
        pending.push_back({m.odometry, m.topic, at, false, true});
        break;
    }
  }
  load_transforms(pending);
  find_mounts(frames);
  find_odometry();
}

void BagScanReader::load_transforms(const std::vector<PendingTransform>& pending) {
  // Every dynamic transform stays in the cache: its time is the span of their stamps.
  double lo = 0.0, hi = 0.0;
  bool any = false;
  for (const PendingTransform& p : pending) {
    if (p.is_static || p.transform.stamp.nsec >= 1000000000u) continue;  // refused below
    const double s = p.transform.stamp.seconds();
    lo = any ? std::min(lo, s) : s;
    hi = any ? std::max(hi, s) : s;
    any = true;
  }
  // ros::Duration holds at most 2^31 s: a stray stamp decades away must not throw.
  const double cache_s = std::min(std::max(10.0, hi - lo + 10.0), 2147483647.0);
  tf_ = std::make_unique<TransformBuffer>(cache_s);
  odometry_ = std::make_unique<TransformBuffer>(cache_s);
  // Static transforms first: a dynamic one of the same frames then takes over, as on a robot.
  for (const bool statics : {true, false}) {
    for (const PendingTransform& p : pending) {
      if (p.is_static != statics) continue;
      const TransformMessage& t = p.transform;
      if (p.odometry) {
        const std::string parent = tf2_frame_name(t.parent), child = tf2_frame_name(t.child);
        if (odometry_parent_.empty() && !parent.empty() && !child.empty() && parent != child) {
          odometry_parent_ = parent;
          odometry_child_ = child;
        }
        if (!parent.empty() && !child.empty() &&
            (parent != odometry_parent_ || child != odometry_child_)) {
          bad("odometry_other_frames", p.topic, p.index, &t.stamp,
              "odometry " + parent + " -> " + child + ", not " + odometry_parent_ + " -> " +
                  odometry_child_ + " as before");
          continue;
        }
        const TransformRefusal r = odometry_->add(t, false);
        if (r == TransformRefusal::kNone) {
          ++rules_.odometry_messages;
        } else {
          bad(std::string("odometry_") + to_string(r), p.topic, p.index, &t.stamp,
              "odometry " + t.parent + " -> " + t.child + ": " + to_string(r));
        }
        continue;
      }
      const TransformRefusal r = tf_->add(t, p.is_static);
      if (r == TransformRefusal::kNone) {
        ++(p.is_static ? rules_.static_transforms : rules_.transforms);
      } else {
        bad(std::string("transform_") + to_string(r), p.topic, p.index, &t.stamp,
            "transform " + t.parent + " -> " + t.child + ": " + to_string(r));
      }
    }
  }
}

void BagScanReader::find_mounts(const std::vector<FrameTally>& frames) {
  const std::string base = tf2_frame_name(options_.base_frame);
  bool have_mount = false;
  std::string refusals;
  std::size_t first_at = 0, last_at = 0;
  for (const FrameTally& tally : frames) {
    const std::string& frame = tally.frame;
    FrameMount mount;
    Pose2D pose;
    std::string source;
    if (options_.laser_pose) {
      pose = *options_.laser_pose;
      source = "--laser-pose";
    } else if (tf2_frame_name(frame) == base) {
      source = "identity";
    } else {
      const Lookup l = tf_->latest(base, frame);
      if (!l.ok) {
        mount.reason = "no_mount";
        mount.what = "no transform " + base + " -> " + frame + " in /tf_static or /tf (" + l.error +
                     "); --laser-pose gives the mount";
      } else if (l.tilt > kMaxMountTilt) {
        mount.reason = "tilted_mount";
        mount.what = "laser frame " + frame + " tilted " + number(l.tilt) + " rad from " + base +
                     "'s z axis (upside down or pitched): a 2D mount cannot hold it; " +
                     "--laser-pose gives one";
      } else {
        pose = {l.pose.x, l.pose.y, l.pose.yaw};
        source = l.stamp == Stamp{} ? kTfStatic : kTf;
      }
    }
    if (mount.reason.empty()) {
      if (!have_mount) {
        have_mount = true;
        rules_.laser_frame = frame;
        rules_.laser_mount = pose;
        rules_.mount_source = source;
      } else if (!near(pose, rules_.laser_mount, kSameMount)) {
        mount.reason = "other_mount";
        mount.what = "laser frame " + frame + " mounted at " + pose_text(pose) + ", not at " +
                     pose_text(rules_.laser_mount) + " as " + rules_.laser_frame +
                     " (one laser a run)";
      }
    }
    if (mount.reason.empty()) {
      if (rules_.scans == 0 || tally.first_at < first_at) {
        first_at = tally.first_at;
        rules_.first_stamp = tally.first_stamp;
      }
      if (rules_.scans == 0 || tally.last_at > last_at) {
        last_at = tally.last_at;
        rules_.last_stamp = tally.last_stamp;
      }
      rules_.scans += tally.good;
    } else {
      refusals += "; " + mount.what;
    }
    frames_[frame] = std::move(mount);
  }
  if (rules_.scans == 0) {
    const std::string what = rules_.scan_messages == 0 ? "the topic has no message"
                             : frames.empty()          ? "every message is bad (unreadable, bad "
                                                         "geometry or wrong length)"
                                                       : "no scan frame has a mount" + refusals;
    throw std::runtime_error(name_ + ": no usable sensor_msgs/LaserScan on " + rules_.scan_topic +
                             " (" + std::to_string(rules_.scan_messages) + " messages): " + what);
  }
}

void BagScanReader::find_odometry() {
  if (!options_.use_odometry) {
    rules_.odometry_source = "not used";
    return;
  }
  const Lookup* chain = nullptr;
  Lookup l;
  if (!options_.uses_odometry_topic()) {
    odometry_parent_ = tf2_frame_name(options_.odom_frame);
    odometry_child_ = tf2_frame_name(options_.base_frame);
    rules_.odometry_source = std::string(kTf) + " " + odometry_parent_ + " -> " + odometry_child_;
    l = tf_->latest(odometry_parent_, odometry_child_);
    chain = &l;
    if (!l.ok) {
      rules_.odometry_note = "/tf has no " + odometry_parent_ + " -> " + odometry_child_ + " (" +
                             l.error +
                             "): no scan has odometry (--odom-topic reads a nav_msgs/Odometry "
                             "topic, --odom-frame and --base-frame name the frames)";
    }
  } else {
    rules_.odometry_source = options_.odometry_topic + " (nav_msgs/Odometry " + odometry_parent_ +
                             " -> " + odometry_child_ + ")";
    if (rules_.odometry_messages == 0) {
      rules_.odometry_note = options_.odometry_topic +
                             " has no usable message: no scan has "
                             "odometry";
    } else {
      l = odometry_->latest(odometry_parent_, odometry_child_);
      chain = &l;
    }
  }
  if (chain && chain->ok) odometry_latest_ = chain->stamp;
}

std::optional<Pose2D> BagScanReader::odometry_at(const Stamp& stamp) {
  if (!options_.use_odometry) return std::nullopt;
  if (stamp == Stamp{}) {  // tf2 would take time 0 for "the latest"
    ++counts_.without_odometry["zero_stamp"];
    return std::nullopt;
  }
  const TransformBuffer& buffer = options_.uses_odometry_topic() ? *odometry_ : *tf_;
  const Lookup l = buffer.lookup(odometry_parent_, odometry_child_, stamp);
  if (l.ok) return Pose2D{l.pose.x, l.pose.y, l.pose.yaw};
  switch (l.failure) {
    case LookupFailure::kExtrapolation:
      ++counts_.without_odometry[odometry_latest_ && *odometry_latest_ < stamp ? "after_odometry"
                                                                               : "before_odometry"];
      break;
    case LookupFailure::kUnknownFrame:
    case LookupFailure::kNotConnected:
      ++counts_.without_odometry["no_odometry_transform"];
      break;
    default:
      ++counts_.without_odometry["odometry_lookup_failed"];
      break;
  }
  return std::nullopt;
}

const LaserScanMessage* BagScanReader::next_good() {
  while (scans_->next(message_)) {
    const std::size_t at = scan_index_++;
    const LaserScanMessage& s = message_.scan;
    if (!message_.error.empty()) {
      bad("unreadable_scan", message_.topic, at, nullptr, message_.error);
      continue;
    }
    if (const ScanFault fault = check_laser_scan(s); fault != ScanFault::kNone) {
      bad(to_string(fault), message_.topic, at, &s.stamp, describe_fault(s, fault));
      continue;
    }
    const auto frame = frames_.find(s.frame_id);
    if (frame == frames_.end()) {  // a frame the first pass did not see: the bag changed
      bad("no_mount", message_.topic, at, &s.stamp, "frame " + s.frame_id + " unseen before");
      continue;
    }
    if (!frame->second.reason.empty()) {
      bad(frame->second.reason, message_.topic, at, &s.stamp, frame->second.what);
      continue;
    }
    return &s;
  }
  return nullptr;
}

void BagScanReader::passed(double stamp) {
  if (have_stamp_ && stamp < last_stamp_) ++counts_.stamps_backwards;
  have_stamp_ = true;
  last_stamp_ = stamp;
}

bool BagScanReader::next(slam::SlamScan& scan, const slam::RangeConfig& range) {
  const LaserScanMessage* s = next_good();
  if (!s) return false;
  scan.stamp = s->stamp.seconds();
  scan.points = laser_scan_points(*s, range);
  scan.odometry = odometry_at(s->stamp);
  passed(scan.stamp);
  return true;
}

bool BagScanReader::skip() {
  const LaserScanMessage* s = next_good();
  if (!s) return false;
  odometry_at(s->stamp);  // counted as next() counts it
  passed(s->stamp.seconds());
  return true;
}

}  // namespace nlocsm::bag
