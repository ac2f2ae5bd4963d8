// WorkStats, FrameRing and MpcMailbox: the pieces the firmware's contexts share.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "softjoint_fw/app/frame_ring.hpp"
#include "softjoint_fw/app/mpc_mailbox.hpp"
#include "softjoint_fw/app/work_stats.hpp"

namespace softjoint::fw::app {
namespace {

TEST(WorkStats, BinsCoverEveryValueAndAreNarrow) {
  for (uint32_t v : {0u, 1u, 15u, 16u, 17u, 31u, 32u, 1000u, 123456u, 5898240u, 0x7FFFFFFFu, 0xFFFFFFFFu}) {
    const int b = WorkStats::bin_of(v);
    ASSERT_GE(b, 0);
    ASSERT_LT(b, WorkStats::kBins);
    const uint64_t lo = WorkStats::bin_lower(b), w = WorkStats::bin_width(b);
    EXPECT_LE(lo, v) << v;
    EXPECT_LT(v, lo + w) << v;
    EXPECT_LE(w * 16, lo < 16 ? 16 : lo) << v;  // at most 1/16 of the lower bound (exact below 16)
  }
}

TEST(WorkStats, MedianIsWithinAThirtySecondAndMinMaxAreExact) {
  WorkStats s;
  EXPECT_EQ(s.median(), 0u);
  EXPECT_EQ(s.min(), 0u);
  // 1001 values 1000, 1003, ... : the median is the 501st, 2500.
  for (uint32_t i = 0; i <= 1000; ++i) s.add(1000u + 3u * i);
  EXPECT_EQ(s.count(), 1001u);
  EXPECT_EQ(s.min(), 1000u);
  EXPECT_EQ(s.max(), 4000u);
  EXPECT_NEAR(static_cast<double>(s.median()), 2500.0, 2500.0 / 32.0);
  WorkStats small;
  small.add(7);
  small.add(3);
  small.add(9);
  EXPECT_EQ(small.median(), 7u);  // exact below 16
}

TEST(FrameRing, KeepsOrderAndCountsDropsWhenFull) {
  FrameRing<4> ring;
  protocol::CanFrame f;
  for (uint32_t i = 0; i < 6; ++i) {
    f.id = i;
    EXPECT_EQ(ring.push(f), i < 4);
  }
  EXPECT_EQ(ring.size(), 4u);
  EXPECT_EQ(ring.dropped(), 2u);
  for (uint32_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.pop(&f));
    EXPECT_EQ(f.id, i);
  }
  EXPECT_FALSE(ring.pop(&f));
}

TEST(FrameRing, AProducerAndAConsumerThreadNeverSeeATornFrame) {
  FrameRing<16> ring;
  constexpr uint32_t kFrames = 200000;
  std::thread producer([&] {
    protocol::CanFrame f;
    for (uint32_t i = 0; i < kFrames;) {
      f.id = i & 0x7FFu;
      f.dlc = 8;
      for (int b = 0; b < 8; ++b) f.data[b] = static_cast<uint8_t>(i >> (b % 4 * 8));
      if (ring.push(f)) ++i;
    }
  });
  uint32_t next = 0;
  bool ok = true;
  protocol::CanFrame f;
  while (next < kFrames) {
    if (!ring.pop(&f)) continue;
    for (int b = 0; b < 8; ++b) ok = ok && f.data[b] == static_cast<uint8_t>(next >> (b % 4 * 8));
    ok = ok && f.id == (next & 0x7FFu);
    ++next;
  }
  producer.join();
  EXPECT_TRUE(ok);
}

TEST(MpcMailbox, GoesIdleRequestedSolvingDoneIdle) {
  MpcMailbox box;
  joint::MpcRequest q;
  joint::MpcResult r;
  uint32_t work = 0;
  EXPECT_FALSE(box.take(&r, &work));
  EXPECT_FALSE(box.begin(&q));
  q.sequence = 7;
  ASSERT_TRUE(box.post(q));
  EXPECT_EQ(box.state(), MpcMailbox::State::kRequested);
  EXPECT_FALSE(box.post(q));  // busy: an overrun
  joint::MpcRequest taken;
  ASSERT_TRUE(box.begin(&taken));
  EXPECT_EQ(taken.sequence, 7u);
  EXPECT_EQ(box.state(), MpcMailbox::State::kSolving);
  EXPECT_FALSE(box.take(&r, &work));
  EXPECT_FALSE(box.post(q));
  r.sequence = 7;
  box.finish(r, 1234);
  joint::MpcResult got;
  ASSERT_TRUE(box.take(&got, &work));
  EXPECT_EQ(got.sequence, 7u);
  EXPECT_EQ(work, 1234u);
  EXPECT_FALSE(box.busy());
}

TEST(MpcMailbox, ARequestFilledInItsIdleSlotIsHandedOverByPublish) {
  MpcMailbox box;
  joint::MpcRequest* slot = box.idle_slot();
  ASSERT_NE(slot, nullptr);
  slot->sequence = 9;
  slot->theta_rad = 0.25f;
  joint::MpcRequest taken;
  EXPECT_FALSE(box.begin(&taken));  // not handed over yet
  box.publish();
  EXPECT_EQ(box.state(), MpcMailbox::State::kRequested);
  EXPECT_EQ(box.idle_slot(), nullptr);  // busy: the inner tick must not write it
  ASSERT_TRUE(box.begin(&taken));
  EXPECT_EQ(taken.sequence, 9u);
  EXPECT_EQ(taken.theta_rad, 0.25f);
  EXPECT_EQ(box.idle_slot(), nullptr);  // solving
  box.finish(joint::MpcResult{}, 1);
  EXPECT_EQ(box.idle_slot(), nullptr);  // done, not yet taken
  joint::MpcResult r;
  uint32_t work = 0;
  ASSERT_TRUE(box.take(&r, &work));
  EXPECT_NE(box.idle_slot(), nullptr);
}

TEST(MpcMailbox, ResultsCrossThreadsWhole) {
  MpcMailbox box;
  std::atomic<bool> stop{false};
  std::thread solver([&] {
    joint::MpcRequest q;
    while (!stop.load()) {
      if (!box.begin(&q)) continue;
      joint::MpcResult r;
      r.sequence = q.sequence;
      r.desired_kPa[0] = q.theta_rad * 2.0f;
      r.desired_kPa[1] = q.theta_rad * 3.0f;
      box.finish(r, q.sequence);
    }
  });
  uint32_t posted = 0, taken = 0;
  bool ok = true;
  while (taken < 20000) {
    joint::MpcResult r;
    uint32_t work = 0;
    if (box.take(&r, &work)) {
      const float t = static_cast<float>(r.sequence);
      ok = ok && work == r.sequence && r.desired_kPa[0] == t * 2.0f && r.desired_kPa[1] == t * 3.0f;
      ++taken;
    }
    joint::MpcRequest q;
    q.sequence = posted + 1;
    q.theta_rad = static_cast<float>(q.sequence);
    if (box.post(q)) ++posted;
  }
  stop = true;
  solver.join();
  EXPECT_TRUE(ok);
}

}  // namespace
}  // namespace softjoint::fw::app
