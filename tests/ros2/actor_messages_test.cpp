// SPDX-License-Identifier: MIT
// mocap-ros2's messages without DDS (mocap/ros2/actor_messages.hpp): names, frames, REP-103, joint order,
// the realtime stamps; and the ROS 2 names and conversions mocapd's ROS 2 inputs use.
#include "mocap/ros2/actor_messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "mocap/filters/euler.hpp"
#include "mocap/filters/quaternion.hpp"
#include "mocap/ros2/realtime_stamps.hpp"
#include "mocap/server/config.hpp"
#include "mocap/server/ros2_names.hpp"
#include "mocap/wire/ros2_wire.hpp"
#include "mocap/wire/wire.hpp"

namespace mocap::test {
namespace {

const std::string kFullBody = std::string(MOCAP_CONFIG_DIR) + "/full_body.yaml";

/// A frame of every segment of `config`, each calibrated and turned by its own rotation.
mocap::SkeletonFrame frame_of(const server::ServerConfig& config) {
  mocap::SkeletonFrame frame;
  frame.actor(config.actors.front().skeleton.name);
  for (std::size_t i = 0; i < config.actors.front().skeleton.segments.size(); ++i) {
    mocap::SegmentState s;
    s.actor(config.actors.front().skeleton.name);
    s.segment(config.actors.front().skeleton.segments[i].name);
    const double a = 0.1 * static_cast<double>(i + 1);
    const filters::Quat q = filters::from_euler({a, -0.5 * a, 0.3 * a});
    s.orientation(server::to_wire(q));
    s.joint(server::to_wire(filters::from_euler({-a, a, 0.2})));
    s.joint_euler().roll(-a);
    s.joint_euler().pitch(a);
    s.joint_euler().yaw(0.2);
    s.position(server::to_wire(Eigen::Vector3d(0.0, 0.0, 0.96)));
    s.calibrated(true);
    s.health(mocap::SEGMENT_OK);
    frame.segments().push_back(s);
  }
  return frame;
}

filters::Quat from_ros2(const geometry_msgs::msg::dds_::Quaternion_& q) {
  return {q.w_(), q.x_(), q.y_(), q.z_()};
}

TEST(ActorMessages, FramesTopicsAndBoneEndsFollowTheConfiguration) {
  const auto config = server::load_config(kFullBody);
  const ros2::ActorMessages m(config, config.actors.front());
  EXPECT_EQ(m.world_frame(), "actor1/world");
  EXPECT_EQ(m.joint_states_topic(), "rt/actor1/joint_states");
  ASSERT_EQ(m.size(), 17U);
  EXPECT_EQ(m.frame(4), "actor1/upper_arm_l");
  EXPECT_EQ(m.imu_topic(4), "rt/actor1/upper_arm_l/imu");
  const auto bones = m.tf_static(server::to_ros2_time(5'000'000'001));
  ASSERT_EQ(bones.transforms_().size(), 17U);
  for (std::size_t i = 0; i < 17; ++i) {
    const auto& t = bones.transforms_()[i];
    const auto& seg = config.actors.front().skeleton.segments[i];
    EXPECT_EQ(t.header_().frame_id_(), "actor1/" + seg.name);
    EXPECT_EQ(t.child_frame_id_(), "actor1/" + seg.name + "/end");
    EXPECT_EQ(t.header_().stamp_().sec_(), 5);
    EXPECT_EQ(t.header_().stamp_().nanosec_(), 1U);
    EXPECT_TRUE(server::from_ros2(t.transform_().translation_()).isApprox(seg.direction * seg.length));
    EXPECT_EQ(from_ros2(t.transform_().rotation_()), filters::Quat(1, 0, 0, 0));
  }
}

TEST(ActorMessages, TfHoldsCalibratedSegmentsWithOffsetsAndJoints) {
  const auto config = server::load_config(kFullBody);
  const ros2::ActorMessages m(config, config.actors.front());
  auto frame = frame_of(config);
  frame.segments()[16].calibrated(false);
  frame.segments()[15].health(mocap::SEGMENT_INITIALISING);
  ros2::TFMessage tf;
  m.tf(frame, server::to_ros2_time(0), tf);
  ASSERT_EQ(tf.transforms_().size(), 15U);
  const auto& root = tf.transforms_()[0];
  EXPECT_EQ(root.header_().frame_id_(), "actor1/world");
  EXPECT_EQ(root.child_frame_id_(), "actor1/pelvis");
  EXPECT_EQ(server::from_ros2(root.transform_().translation_()), Eigen::Vector3d(0, 0, 0.96));
  EXPECT_EQ(from_ros2(root.transform_().rotation_()), server::from_wire(frame.segments()[0].orientation()));
  const auto& shoulder = tf.transforms_()[3];
  EXPECT_EQ(shoulder.header_().frame_id_(), "actor1/sternum");
  EXPECT_EQ(shoulder.child_frame_id_(), "actor1/shoulder_l");
  EXPECT_EQ(server::from_ros2(shoulder.transform_().translation_()), Eigen::Vector3d(0, 0, 0.315));
  EXPECT_EQ(from_ros2(shoulder.transform_().rotation_()), server::from_wire(frame.segments()[3].joint()));
  for (const auto& t : tf.transforms_()) EXPECT_NE(t.child_frame_id_(), "actor1/foot_r");
}

TEST(ActorMessages, JointStateHasThreeNamedAnglesPerSegment) {
  const auto config = server::load_config(kFullBody);
  const ros2::ActorMessages m(config, config.actors.front());
  const auto frame = frame_of(config);
  ros2::JointState js;
  m.joint_state(frame, server::to_ros2_time(0), js);
  ASSERT_EQ(js.name_().size(), 51U);
  ASSERT_EQ(js.position_().size(), 51U);
  EXPECT_EQ(js.name_()[0], "pelvis_flexion");
  EXPECT_EQ(js.name_()[1], "pelvis_abduction");
  EXPECT_EQ(js.name_()[2], "pelvis_rotation");
  EXPECT_EQ(js.name_()[3 * 13 + 0], "foot_l_flexion");
  EXPECT_DOUBLE_EQ(js.position_()[3 * 13 + 0], 1.4);   // pitch
  EXPECT_DOUBLE_EQ(js.position_()[3 * 13 + 1], -1.4);  // roll
  EXPECT_DOUBLE_EQ(js.position_()[3 * 13 + 2], 0.2);   // yaw
  const auto root = filters::to_euler(server::from_wire(frame.segments()[0].orientation()));
  EXPECT_NEAR(js.position_()[0], root.pitch, 1e-12);
  EXPECT_NEAR(js.position_()[1], root.roll, 1e-12);
  EXPECT_NEAR(js.position_()[2], root.yaw, 1e-12);
  m.joint_state(frame, server::to_ros2_time(1), js);  // the names are made once
  EXPECT_EQ(js.name_().size(), 51U);
}

TEST(ActorMessages, ImuIsTheSegmentOrientationWithoutRatesOrAccelerations) {
  const auto config = server::load_config(kFullBody);
  const ros2::ActorMessages m(config, config.actors.front());
  const auto frame = frame_of(config);
  ros2::Imu imu;
  m.imu(frame.segments()[5], 5, server::to_ros2_time(0), imu);
  EXPECT_EQ(imu.header_().frame_id_(), "actor1/forearm_l");
  EXPECT_EQ(from_ros2(imu.orientation_()), server::from_wire(frame.segments()[5].orientation()));
  EXPECT_EQ(imu.angular_velocity_covariance_()[0], -1.0);
  EXPECT_EQ(imu.linear_acceleration_covariance_()[0], -1.0);
}

TEST(ActorMessages, NedSkeletonFrameIsTurnedIntoRep103) {
  auto text = std::string("earth_frame: ned\nskeleton:\n  name: a\n  segments:\n") +
              "    - { name: pelvis, sensor: s1, parent: ~, length: 0.1, offset: [0.1, 0.2, -0.9] }\n";
  const auto config = server::load_config_text(text, "ned.yaml");
  const ros2::ActorMessages m(config, config.actors.front());
  auto frame = frame_of(config);
  // Upright in NED's F: the segment's z (up) is F's -z.
  frame.segments()[0].orientation(server::to_wire(filters::Quat(0, 1, 0, 0)));
  frame.segments()[0].position(server::to_wire(Eigen::Vector3d(0.1, 0.2, -0.9)));
  ros2::TFMessage tf;
  m.tf(frame, server::to_ros2_time(0), tf);
  ASSERT_EQ(tf.transforms_().size(), 1U);
  const filters::Quat q = from_ros2(tf.transforms_()[0].transform_().rotation_());
  EXPECT_NEAR(std::abs(q(0)), 1.0, 1e-12) << q.transpose();
  EXPECT_TRUE(server::from_ros2(tf.transforms_()[0].transform_().translation_())
                  .isApprox(Eigen::Vector3d(0.1, -0.2, 0.9)));
}

TEST(ActorMessages, NamesThatCannotBeRos2TopicsAreRefused) {
  auto config = server::load_config(kFullBody);
  config.actors.front().skeleton.name = "actor-1";
  EXPECT_THROW((ros2::ActorMessages{config, config.actors.front()}), std::invalid_argument);
}

TEST(RealtimeStamps, FollowTheEarliestArrivalAndResyncAfterAJumpBack) {
  ros2::RealtimeStamps stamps;
  bool resynced = true;
  // Clock offset 1000 s, delays 3 ms then 1 ms: the envelope takes the smaller.
  EXPECT_EQ(stamps.map(0, 1'000'003'000'000, resynced), 1'000'003'000'000);
  EXPECT_FALSE(resynced);
  EXPECT_EQ(stamps.map(10'000'000, 1'000'011'000'000, resynced), 1'000'011'000'000);
  EXPECT_EQ(stamps.map(20'000'000, 1'000'025'000'000, resynced), 1'000'021'002'000);  // delayed: +2 µs rise
  // The sensor clock restarts at 0 five seconds later: followed again at once.
  EXPECT_EQ(stamps.map(0, 1'005'000'000'000, resynced), 1'005'000'000'000);
  EXPECT_TRUE(resynced);
}

TEST(Ros2Names, TopicsAndTokens) {
  EXPECT_EQ(server::ros2_topic_problem("/imu/data"), std::nullopt);
  EXPECT_EQ(server::ros2_topic_problem("/a_1/B2"), std::nullopt);
  EXPECT_NE(server::ros2_topic_problem("imu/data"), std::nullopt);
  EXPECT_NE(server::ros2_topic_problem("/imu//data"), std::nullopt);
  EXPECT_NE(server::ros2_topic_problem("/imu/"), std::nullopt);
  EXPECT_NE(server::ros2_topic_problem("/imu/9axis"), std::nullopt);
  EXPECT_NE(server::ros2_topic_problem("/imu-01"), std::nullopt);
  EXPECT_NE(server::ros2_topic_problem("/" + std::string(300, 'a')), std::nullopt);
  EXPECT_EQ(server::ros2_dds_topic("/imu/data"), "rt/imu/data");
}

TEST(Ros2Wire, StampsAndMissingMeasurements) {
  const auto t = server::to_ros2_time(-1);
  EXPECT_EQ(t.sec_(), -1);
  EXPECT_EQ(t.nanosec_(), 999'999'999U);
  EXPECT_EQ(server::from_ros2(t), -1);
  EXPECT_EQ(server::to_ros2_time(std::int64_t{1} << 62).sec_(), std::numeric_limits<std::int32_t>::max());
  server::ros2::Imu imu;
  imu.header_().stamp_(server::to_ros2_time(1'500'000'000));
  imu.angular_velocity_(server::to_ros2(Eigen::Vector3d(1, 2, 3)));
  imu.linear_acceleration_(server::to_ros2(Eigen::Vector3d(0, 0, 9.8)));
  auto sample = server::from_ros2(imu);
  EXPECT_EQ(sample.stamp_ns, 1'500'000'000);
  EXPECT_EQ(sample.gyr_S, Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(sample.has_mag());
  imu.angular_velocity_covariance_()[0] = -1.0;
  EXPECT_FALSE(server::from_ros2(imu).gyr_S.allFinite());
  server::ros2::MagneticField field;
  field.magnetic_field_(server::to_ros2(Eigen::Vector3d(2e-5, 0, -4e-5)));
  EXPECT_TRUE(server::magnetic_field_uT(field).isApprox(Eigen::Vector3d(20, 0, -40)));
}

}  // namespace
}  // namespace mocap::test
