// SPDX-License-Identifier: MIT
// mocap-ros2: mocapd's skeleton frames as ROS 2 topics, without a ROS installation (docs/ros2.md):
// rt/tf, rt/tf_static, rt/<actor>/joint_states and rt/<actor>/<segment>/imu in ROS 2's DDS types and QoS,
// stamped with the host's realtime clock.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ImuSamplePubSubTypes.h"
#include "Imu_PubSubTypes.h"
#include "JointState_PubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "TFMessage_PubSubTypes.h"
#include "mocap/clients/dds_client.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/dds/write.hpp"
#include "mocap/program/exit_codes.hpp"
#include "mocap/program/stop_signals.hpp"
#include "mocap/ros2/actor_messages.hpp"
#include "mocap/ros2/realtime_stamps.hpp"
#include "mocap/text/names.hpp"
#include "mocap/wire/ros2_wire.hpp"
#include "mocap/wire/wire.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace program = mocap::program;
using mocap::server::view;
using mocap::text::escaped;

struct Options {
  double timeout_s = 0.0;
  std::uint64_t count = 0;
  std::string ready_file;
  std::string actor;  ///< empty: the configuration's only one
};

/// ROS 2's default QoS (rclcpp::QoS(10)): reliable, volatile, keep_last 10.
constexpr mocap::dds::QosSpec kRos2Default{.reliability = mocap::dds::Reliability::kReliable, .depth = 10};
/// /tf_static as tf2_ros's StaticTransformBroadcaster: reliable, transient_local, keep_last 1 (every
/// transform in that one message).
constexpr mocap::dds::QosSpec kRos2Latched{.reliability = mocap::dds::Reliability::kReliable,
                                           .durability = mocap::dds::Durability::kTransientLocal};

std::int64_t realtime_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

int publish(const mocap::server::ServerConfig& config, const mocap::server::ActorConfig& actor,
            const Options& options) {
  const mocap::ros2::ActorMessages messages(config, actor);
  mocap::dds::Participant participant(config.domain, config.transport, "mocap-ros2");
  auto skeleton_qos = config.topics.skeleton;
  skeleton_qos.depth = std::max(skeleton_qos.depth, 64);  // a short stall of this client loses no frame
  auto* frames =
      participant.make_reader<mocap::SkeletonFramePubSubType>(mocap::dds::kSkeletonTopic, skeleton_qos);
  auto* tf = participant.make_writer<tf2_msgs::msg::dds_::TFMessage_PubSubType>("rt/tf", kRos2Default);
  auto* tf_static =
      participant.make_writer<tf2_msgs::msg::dds_::TFMessage_PubSubType>("rt/tf_static", kRos2Latched);
  auto* joints = participant.make_writer<sensor_msgs::msg::dds_::JointState_PubSubType>(
      messages.joint_states_topic(), kRos2Default);
  std::vector<fdds::DataWriter*> imus;
  for (std::size_t i = 0; i < messages.size(); ++i) {
    imus.push_back(
        participant.make_writer<sensor_msgs::msg::dds_::Imu_PubSubType>(messages.imu_topic(i), kRos2Default));
  }
  auto bones = messages.tf_static(mocap::server::to_ros2_time(realtime_ns()));
  if (!tf_static->write(&bones)) throw std::runtime_error("rt/tf_static: write failed");
  spdlog::info("actor '{}': {} segments; rt/tf_static holds {} bone ends", escaped(actor.skeleton.name),
               messages.size(), bones.transforms_().size());

  fdds::WaitSet waitset;
  frames->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  waitset.attach_condition(frames->get_statuscondition());
  const auto started = std::chrono::steady_clock::now();
  mocap::ros2::RealtimeStamps stamps;
  mocap::ros2::TFMessage transforms;
  mocap::ros2::JointState joint_state;
  mocap::ros2::Imu imu;
  std::uint64_t published = 0;
  std::uint64_t mismatched = 0;
  std::uint64_t write_failures = 0;
  bool ready = options.ready_file.empty();
  int exit_code = program::kExitOk;
  while (!program::stop_requested()) {
    if (!ready && mocap::dds::wait_for_writers(*frames, 1, std::chrono::milliseconds(0))) {
      std::ofstream(options.ready_file).flush();
      ready = true;
    }
    fdds::ConditionSeq active;
    waitset.wait(active, eprosima::fastrtps::Duration_t(0, 100'000'000));
    mocap::dds::take_available<mocap::SkeletonFrame>(
        *frames, [&](const mocap::SkeletonFrame& f, const auto&) {
          if (view(f.actor()) != actor.skeleton.name) return;
          if (!messages.matches(f)) {
            if (mismatched++ == 0) {
              spdlog::warn("frames of actor '{}' have other segments than {} describes: ignored",
                           escaped(view(f.actor())), config.source);
            }
            return;
          }
          bool resynced = false;
          const auto stamp = mocap::server::to_ros2_time(stamps.map(f.stamp_ns(), realtime_ns(), resynced));
          if (resynced) spdlog::warn("the sensor clock jumped back: ROS 2 stamps follow it again");
          messages.tf(f, stamp, transforms);
          if (!transforms.transforms_().empty() && !tf->write(&transforms)) ++write_failures;
          messages.joint_state(f, stamp, joint_state);
          if (!joints->write(&joint_state)) ++write_failures;
          for (std::size_t i = 0; i < messages.size(); ++i) {
            if (!mocap::ros2::ActorMessages::published(f.segments()[i])) continue;
            messages.imu(f.segments()[i], i, stamp, imu);
            if (!imus[i]->write(&imu)) ++write_failures;
          }
          ++published;
        });
    if (options.count > 0 && published >= options.count) break;
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (published == 0 && options.timeout_s > 0.0 && waited > options.timeout_s) {
      spdlog::error("no skeleton frame of actor '{}' within {} s", escaped(actor.skeleton.name),
                    options.timeout_s);
      exit_code = program::kExitTimeout;
      break;
    }
  }
  const auto acknowledged_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  for (auto* writer : {tf, tf_static, joints}) mocap::dds::acknowledged_by(*writer, acknowledged_deadline);
  for (auto* writer : imus) mocap::dds::acknowledged_by(*writer, acknowledged_deadline);
  std::printf("published %llu frames; %llu of other segments ignored; %llu writes failed\n",
              static_cast<unsigned long long>(published), static_cast<unsigned long long>(mismatched),
              static_cast<unsigned long long>(write_failures));
  std::fflush(stdout);
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mocap-ros2: publish mocapd's skeleton frames as ROS 2 topics (no ROS installation needed): rt/tf "
      "(every calibrated segment), rt/tf_static (the bone ends), rt/<actor>/joint_states and "
      "rt/<actor>/<segment>/imu, in ROS 2's DDS types, QoS and REP-103 frames (README.md, \"ROS 2\")."};
  program::add_conventions(
      app, "mocap-ros2",
      "Runs until SIGINT/SIGTERM/SIGHUP or --count. Exits 0 then, 4 when --timeout expired "
      "before the first frame, 2 when the actor or a segment cannot be part of a ROS 2 "
      "topic name.");
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  Options options;
  app.add_option("--timeout", options.timeout_s,
                 "give up when no skeleton frame arrived within this many seconds (0 = never); exit code 4")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--count", options.count, "stop after publishing this many frames (0 = no limit)");
  app.add_option("--ready-file", options.ready_file,
                 "created once mocapd's skeleton writer is matched (for scripts)");
  app.add_option(
      "--actor", options.actor,
      "the configuration's actor to publish (needed when it has several; one mocap-ros2 per actor)");
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;
  spdlog::set_default_logger(spdlog::stderr_color_mt("mocap-ros2"));
  program::install_stop_signals();
  return mocap::clients::run_actor_client(
      "mocap-ros2", dds_options, options.actor,
      [&](const mocap::server::ServerConfig& config, const mocap::server::ActorConfig& actor) {
        return publish(config, actor, options);
      });
}
