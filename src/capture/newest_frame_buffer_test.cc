#include "capture/newest_frame_buffer.h"

#include <gtest/gtest.h>

#include <thread>

namespace bodies {
namespace {

BufferedFrame Frame(int index) {
  BufferedFrame frame;
  frame.index = index;
  frame.depth.Resize(4, 3, static_cast<std::uint16_t>(index));
  return frame;
}

TEST(NewestFrameBuffer, TakesTheNewestAndCountsTheOlderAsDropped) {
  NewestFrameBuffer buffer(2);
  for (int f = 0; f < 5; ++f) {
    BufferedFrame frame = Frame(f);
    buffer.Push(frame);
  }
  // Capacity 2: frames 0-2 were pushed out; taking drops frame 3 too.
  EXPECT_EQ(buffer.counts().dropped, 3);
  BufferedFrame taken;
  ASSERT_TRUE(buffer.Take(taken));
  EXPECT_EQ(taken.index, 4);
  EXPECT_EQ(taken.depth(3, 2), 4);
  const FrameCounts counts = buffer.counts();
  EXPECT_EQ(counts.pushed, 5);
  EXPECT_EQ(counts.taken, 1);
  EXPECT_EQ(counts.dropped, 4);
}

TEST(NewestFrameBuffer, AConsumerThatKeepsUpDropsNothing) {
  NewestFrameBuffer buffer(2);
  BufferedFrame taken;
  for (int f = 0; f < 10; ++f) {
    BufferedFrame frame = Frame(f);
    buffer.Push(frame);
    ASSERT_TRUE(buffer.Take(taken));
    EXPECT_EQ(taken.index, f);
  }
  EXPECT_EQ(buffer.counts().dropped, 0);
  EXPECT_EQ(buffer.counts().taken, 10);
}

TEST(NewestFrameBuffer, TakeReturnsTheLastFramesThenFalseOnceClosed) {
  NewestFrameBuffer buffer(1);
  BufferedFrame frame = Frame(7);
  buffer.Push(frame);
  buffer.Close();
  BufferedFrame taken;
  ASSERT_TRUE(buffer.Take(taken));
  EXPECT_EQ(taken.index, 7);
  EXPECT_FALSE(buffer.Take(taken));
}

TEST(NewestFrameBuffer, TakeWaitsForAFrameFromAnotherThread) {
  NewestFrameBuffer buffer(2);
  std::thread producer([&] {
    for (int f = 0; f < 3; ++f) {
      BufferedFrame frame = Frame(f);
      buffer.Push(frame);
    }
    buffer.Close();
  });
  BufferedFrame taken;
  int last = -1;
  int takes = 0;
  while (buffer.Take(taken)) {
    EXPECT_GT(taken.index, last);  // never an older frame after a newer one
    last = taken.index;
    ++takes;
  }
  producer.join();
  EXPECT_EQ(last, 2);  // the newest is always delivered
  const FrameCounts counts = buffer.counts();
  EXPECT_EQ(counts.taken, takes);
  EXPECT_EQ(counts.taken + counts.dropped, 3);
}

}  // namespace
}  // namespace bodies
