// The wait queue's rules: arrival order kept, the oldest dropped when full, a scan that waited
// past the timeout or can never be ready dropped with its reason, none lost in silence.

#include "nlocsm_node/transform_wait_queue.hpp"

#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace nlocsm_node {
namespace {

struct Log {
  std::vector<int> processed;
  std::vector<std::pair<int, DropReason>> dropped;
};

// Items are ints; `ready_up_to`: the items up to it are ready, `never`: this one never is.
void drain(TransformWaitQueue<int>& q, double now, int ready_up_to, Log& log, int never = -1) {
  q.drain(
      now,
      [&](const int& v) {
        if (v == never) return Readiness::kNever;
        return v <= ready_up_to ? Readiness::kReady : Readiness::kWait;
      },
      [&](int v) { log.processed.push_back(v); },
      [&](int v, DropReason r) { log.dropped.emplace_back(v, r); });
}

TEST(TransformWaitQueue, ProcessesInArrivalOrderBehindAWaitingHead) {
  TransformWaitQueue<int> q(10, 1.0);
  Log log;
  for (int v : {3, 1, 2}) q.push(v, 0.0);
  // 1 and 2 are ready but 3, ahead of them, is not: they wait behind it.
  drain(q, 0.5, 2, log);
  EXPECT_TRUE(log.processed.empty());
  EXPECT_EQ(q.size(), 3u);
  drain(q, 0.6, 3, log);
  EXPECT_EQ(log.processed, (std::vector<int>{3, 1, 2}));
  EXPECT_TRUE(q.empty());
  EXPECT_TRUE(log.dropped.empty());
}

TEST(TransformWaitQueue, FullQueueGivesBackTheOldest) {
  TransformWaitQueue<int> q(2, 1.0);
  EXPECT_FALSE(q.push(1, 0.0));
  EXPECT_FALSE(q.push(2, 0.0));
  const auto dropped = q.push(3, 0.0);
  ASSERT_TRUE(dropped);
  EXPECT_EQ(*dropped, 1);
  Log log;
  drain(q, 0.0, 3, log);
  EXPECT_EQ(log.processed, (std::vector<int>{2, 3}));
}

TEST(TransformWaitQueue, TimeoutDropsTheHeadAndFreesTheOthers) {
  TransformWaitQueue<int> q(10, 1.0);
  Log log;
  q.push(7, 0.0);  // never ready
  q.push(1, 0.8);
  drain(q, 1.0, 1, log);  // 7 has waited exactly the timeout: still waits
  EXPECT_TRUE(log.dropped.empty());
  drain(q, 1.01, 1, log);
  ASSERT_EQ(log.dropped.size(), 1u);
  EXPECT_EQ(log.dropped[0], std::make_pair(7, DropReason::kTimeout));
  EXPECT_EQ(log.processed, (std::vector<int>{1}));
}

TEST(TransformWaitQueue, NeverReadyIsDroppedAtOnce) {
  TransformWaitQueue<int> q(10, 100.0);
  Log log;
  q.push(5, 0.0);
  q.push(1, 0.0);
  drain(q, 0.0, 1, log, 5);
  ASSERT_EQ(log.dropped.size(), 1u);
  EXPECT_EQ(log.dropped[0], std::make_pair(5, DropReason::kNever));
  EXPECT_EQ(log.processed, (std::vector<int>{1}));
}

TEST(TransformWaitQueue, ClockGoingBackKeepsTheScanWaiting) {
  TransformWaitQueue<int> q(10, 1.0);
  Log log;
  q.push(9, 100.0);
  drain(q, 50.0, 0, log);  // a bag played again: no timeout from a negative wait
  EXPECT_TRUE(log.dropped.empty());
  EXPECT_EQ(q.size(), 1u);
}

TEST(TransformWaitQueue, EveryReasonHasWords) {
  for (DropReason r : {DropReason::kQueueFull, DropReason::kTimeout, DropReason::kNever}) {
    EXPECT_GT(std::string(to_string(r)).size(), 5u);
  }
}

}  // namespace
}  // namespace nlocsm_node
