#pragma once
// Scans waiting for the transforms at their stamps (the odometry the robot publishes after the
// scan, a laser mount not yet on tf_static), in arrival order: the SLAM must see the scans in
// the order they came. Bounded in count and in waiting time; every scan leaves either
// processed or dropped with a reason, never in silence. Middleware-free (C++17).

#include <cstddef>
#include <deque>
#include <optional>
#include <utility>

namespace nlocsm_node {

enum class Readiness {
  kReady,  ///< the transforms are there
  kWait,   ///< not yet
  kNever,  ///< they cannot come (older than the transform buffer holds)
};

enum class DropReason {
  kQueueFull,  ///< more scans waiting than the capacity: the oldest goes
  kTimeout,    ///< waited longer than the timeout
  kNever,      ///< Readiness::kNever
};

inline const char* to_string(DropReason reason) {
  switch (reason) {
    case DropReason::kQueueFull:
      return "the queue of scans waiting for transforms was full";
    case DropReason::kTimeout:
      return "no transform within the timeout";
    case DropReason::kNever:
      return "the transform at its stamp is no longer held";
  }
  return "?";
}

template <class Item>
class TransformWaitQueue {
 public:
  /// `capacity` at least 1; `timeout_s` in the clock of `now` (the node's: the wall's).
  TransformWaitQueue(std::size_t capacity, double timeout_s)
      : capacity_(capacity < 1 ? 1 : capacity), timeout_s_(timeout_s) {}

  /// Queues `item`, arrived at `now`; when that makes the queue too long, the oldest is
  /// returned (dropped, kQueueFull).
  std::optional<Item> push(Item item, double now) {
    entries_.push_back({std::move(item), now});
    if (entries_.size() <= capacity_) return std::nullopt;
    Item oldest = std::move(entries_.front().item);
    entries_.pop_front();
    return oldest;
  }

  /// From the oldest on: `process(item)` while `ready(item)` says kReady; an item that can
  /// never be ready or has waited past the timeout goes to `drop(item, reason)`; stops at the
  /// first that must wait (the later ones wait behind it).
  template <class ReadyFn, class ProcessFn, class DropFn>
  void drain(double now, ReadyFn&& ready, ProcessFn&& process, DropFn&& drop) {
    while (!entries_.empty()) {
      Entry& e = entries_.front();
      const Readiness r = ready(static_cast<const Item&>(e.item));
      if (r == Readiness::kWait && now - e.since <= timeout_s_) return;
      Item item = std::move(e.item);
      entries_.pop_front();
      if (r == Readiness::kReady) {
        process(std::move(item));
      } else {
        drop(std::move(item), r == Readiness::kNever ? DropReason::kNever : DropReason::kTimeout);
      }
    }
  }

  std::size_t size() const { return entries_.size(); }
  bool empty() const { return entries_.empty(); }
  std::size_t capacity() const { return capacity_; }
  double timeout_s() const { return timeout_s_; }

 private:
  struct Entry {
    Item item;
    double since;
  };
  std::size_t capacity_;
  double timeout_s_;
  std::deque<Entry> entries_;
};

}  // namespace nlocsm_node
