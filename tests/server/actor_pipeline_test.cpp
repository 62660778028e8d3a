// SPDX-License-Identifier: MIT
// ActorPipeline with fake writers, no participant: what a sample, a batch and a frame write.
#include "dds/actor_pipeline.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "still_sample.hpp"

namespace mocap::server {
namespace {

struct FakeWriters : SegmentWriters {
  std::vector<mocap::SegmentState> segments;
  std::vector<mocap::SegmentBatch> batches;
  std::vector<mocap::SkeletonFrame> frames;
  void write_segment(mocap::SegmentState& state) override { segments.push_back(state); }
  void write_batch(mocap::SegmentBatch& batch) override { batches.push_back(batch); }
  void write_skeleton(mocap::SkeletonFrame& frame) override { frames.push_back(frame); }
};

class ActorPipelineTest : public ::testing::Test {
 protected:
  ActorPipelineTest() : config_(load_config(std::string(MOCAP_CONFIG_DIR) + "/broad_replay.yaml")) {}
  ServerConfig config_;  // actor broad: segments imu (sensor broad), imu2 (sensor broad2)
  FakeWriters writers_;
};

TEST_F(ActorPipelineTest, EachAcceptedSampleIsWrittenAndItsSegmentBatchedOnce) {
  ActorPipeline pipeline(config_, 0, writers_);
  EXPECT_EQ(pipeline.name(), "broad");
  pipeline.filter("broad2", 0, test::still_sample(0));
  pipeline.filter("broad", 0, test::still_sample(0));
  pipeline.filter("broad2", 1, test::still_sample(1));
  ASSERT_EQ(writers_.segments.size(), 3U);  // segment_per_sample
  EXPECT_EQ(writers_.segments[0].segment(), "imu2");
  EXPECT_EQ(writers_.segments[2].stamp_ns(), test::still_sample(1).stamp_ns);
  EXPECT_EQ(writers_.segments[2].accepted(), 2U);
  pipeline.publish_segment_batch();
  ASSERT_EQ(writers_.batches.size(), 1U);
  const auto& batch = writers_.batches[0];
  EXPECT_EQ(batch.actor(), "broad");
  EXPECT_EQ(batch.batch(), 1U);
  ASSERT_EQ(batch.segments().size(), 2U);  // in the order they changed, each at its latest
  EXPECT_EQ(batch.segments()[0].segment(), "imu2");
  EXPECT_EQ(batch.segments()[0].stamp_ns(), test::still_sample(1).stamp_ns);
  EXPECT_EQ(batch.segments()[1].segment(), "imu");
  pipeline.publish_segment_batch();
  EXPECT_EQ(writers_.batches.size(), 1U);  // nothing changed since
  pipeline.filter("broad", 1, test::still_sample(1));
  pipeline.publish_segment_batch();
  ASSERT_EQ(writers_.batches.size(), 2U);
  EXPECT_EQ(writers_.batches[1].batch(), 2U);
  EXPECT_EQ(writers_.batches[1].segments().size(), 1U);
}

TEST_F(ActorPipelineTest, WithoutPerSampleOutputOnlyTheBatchIsWritten) {
  config_.actors[0].skeleton.segment_per_sample = false;
  ActorPipeline pipeline(config_, 0, writers_);
  pipeline.filter("broad", 0, test::still_sample(0));
  EXPECT_TRUE(writers_.segments.empty());
  pipeline.publish_segment_batch();
  EXPECT_EQ(writers_.batches.size(), 1U);
}

TEST_F(ActorPipelineTest, ARejectedSampleWritesNothing) {
  ActorPipeline pipeline(config_, 0, writers_);
  filters::ImuSample broken = test::still_sample(0);
  broken.gyr_S.x() = std::numeric_limits<double>::quiet_NaN();
  pipeline.filter("broad", 0, broken);
  pipeline.filter("broad", 1, broken);  // logged at debug level from the second on
  pipeline.publish_segment_batch();
  EXPECT_TRUE(writers_.segments.empty());
  EXPECT_TRUE(writers_.batches.empty());
  EXPECT_EQ(pipeline.bank().ingest(0).counters().accepted, 0U);
}

TEST_F(ActorPipelineTest, AFrameIsWrittenWhenItChangedOrIsForced) {
  ActorPipeline pipeline(config_, 0, writers_);
  pipeline.publish_skeleton(pipeline.bank().frame(0), false);
  ASSERT_EQ(writers_.frames.size(), 1U);  // the first one says every segment is initialising
  EXPECT_EQ(writers_.frames[0].frame(), 1U);
  EXPECT_EQ(writers_.frames[0].actor(), "broad");
  EXPECT_EQ(writers_.frames[0].segments().size(), 2U);
  pipeline.publish_skeleton(pipeline.bank().frame(0), false);
  EXPECT_EQ(writers_.frames.size(), 1U);  // unchanged: a late joiner has the last one
  pipeline.filter("broad", 0, test::still_sample(0));
  pipeline.publish_skeleton(pipeline.bank().frame(0), false);
  ASSERT_EQ(writers_.frames.size(), 2U);
  EXPECT_EQ(writers_.frames[1].frame(), 2U);
  pipeline.publish_skeleton(pipeline.bank().frame(0), true);
  ASSERT_EQ(writers_.frames.size(), 3U);
  EXPECT_EQ(writers_.frames[2].stamp_ns(), pipeline.bank().frame_stamp_ns());
}

}  // namespace
}  // namespace mocap::server
