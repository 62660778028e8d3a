// SPDX-License-Identifier: MIT
// A ROS 2 subscriber as Cyclone DDS sees one (what rmw_cyclonedds does without ROS): C types made by idlc
// from the same idl/ros2 files, topics rt/..., keyless, XCDR1. Used by ros2_test.cpp against mocap-ros2
// over UDP on 127.0.0.1 (CYCLONEDDS_URI from the test); prints what it decoded, one line per value, for the
// test to judge:
//
//   ros2_reader live DOMAIN ACTOR COUNT SEGMENT...
//       COUNT messages of rt/tf, of rt/ACTOR/joint_states and of each rt/ACTOR/SEGMENT/imu, QoS reliable
//       volatile keep_last 10 (ROS 2's default). Lines:
//         tf MSG SEC NANOSEC FRAME_ID CHILD_FRAME_ID TX TY TZ QX QY QZ QW
//         joint MSG SEC NANOSEC NAME POSITION
//         imu SEGMENT SEC NANOSEC FRAME_ID QX QY QZ QW ANGULAR_VELOCITY_COV0 LINEAR_ACCELERATION_COV0
//   ros2_reader static DOMAIN
//       the one message of rt/tf_static as a late joiner (reliable, transient_local):
//         static SEC NANOSEC FRAME_ID CHILD_FRAME_ID TX TY TZ QX QY QZ QW
//
// Exits 0 with everything received, 4 when it did not arrive within 30 s, 3 on a DDS error, 1 on usage.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "Imu_.h"
#include "JointState_.h"
#include "TFMessage_.h"
#include "dds/dds.h"

#define MAX_READERS 130
#define WAIT_S 30

static int check(dds_return_t rc, const char* what) {
  if (rc >= 0) return 0;
  fprintf(stderr, "ros2_reader: %s: %s\n", what, dds_strretcode(rc));
  return 3;
}

static void print_transforms(const char* tag, int msg, const tf2_msgs_msg_dds__TFMessage_* m) {
  for (uint32_t i = 0; i < m->transforms_._length; ++i) {
    const geometry_msgs_msg_dds__TransformStamped_* t = &m->transforms_._buffer[i];
    const geometry_msgs_msg_dds__Transform_* x = &t->transform_;
    if (msg >= 0)
      printf("%s %d ", tag, msg);
    else
      printf("%s ", tag);
    printf("%d %u %s %s %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", t->header_.stamp_.sec_,
           t->header_.stamp_.nanosec_, t->header_.frame_id_, t->child_frame_id_, x->translation_.x_,
           x->translation_.y_, x->translation_.z_, x->rotation_.x_, x->rotation_.y_, x->rotation_.z_,
           x->rotation_.w_);
  }
}

static void print_joints(int msg, const sensor_msgs_msg_dds__JointState_* m) {
  if (m->name_._length != m->position_._length) {
    printf("joint %d lengths %u %u\n", msg, m->name_._length, m->position_._length);
    return;
  }
  for (uint32_t i = 0; i < m->name_._length; ++i) {
    printf("joint %d %d %u %s %.17g\n", msg, m->header_.stamp_.sec_, m->header_.stamp_.nanosec_,
           m->name_._buffer[i], m->position_._buffer[i]);
  }
}

static void print_imu(const char* segment, const sensor_msgs_msg_dds__Imu_* m) {
  printf("imu %s %d %u %s %.17g %.17g %.17g %.17g %.17g %.17g\n", segment, m->header_.stamp_.sec_,
         m->header_.stamp_.nanosec_, m->header_.frame_id_, m->orientation_.x_, m->orientation_.y_,
         m->orientation_.z_, m->orientation_.w_, m->angular_velocity_covariance_[0],
         m->linear_acceleration_covariance_[0]);
}

enum Kind { KIND_TF, KIND_JOINTS, KIND_IMU, KIND_STATIC };

struct Subscription {
  enum Kind kind;
  const char* segment;  // KIND_IMU
  dds_entity_t reader;
  int received;
};

static dds_entity_t make_reader(dds_entity_t participant, const dds_topic_descriptor_t* type,
                                const char* name, int transient_local) {
  const dds_entity_t topic = dds_create_topic(participant, type, name, NULL, NULL);
  if (topic < 0) return topic;
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, transient_local ? 1 : 10);
  dds_qset_durability(qos, transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  return reader;
}

/// Takes and prints what `s` holds; returns how many messages were taken.
static int take(struct Subscription* s, int count) {
  void* samples[1] = {NULL};
  dds_sample_info_t info[1];
  int taken = 0;
  while (s->received < count && dds_take(s->reader, samples, info, 1, 1) > 0) {
    if (info[0].valid_data) {
      if (s->kind == KIND_TF) print_transforms("tf", s->received, samples[0]);
      if (s->kind == KIND_STATIC) print_transforms("static", -1, samples[0]);
      if (s->kind == KIND_JOINTS) print_joints(s->received, samples[0]);
      if (s->kind == KIND_IMU) print_imu(s->segment, samples[0]);
      ++s->received;
      ++taken;
    }
    dds_return_loan(s->reader, samples, 1);
    samples[0] = NULL;
  }
  return taken;
}

int main(int argc, char** argv) {
  const int live = argc >= 5 && strcmp(argv[1], "live") == 0;
  if (!live && !(argc == 3 && strcmp(argv[1], "static") == 0)) {
    fprintf(stderr, "usage: ros2_reader live DOMAIN ACTOR COUNT SEGMENT... | static DOMAIN\n");
    return 1;
  }
  if (live && argc - 5 > MAX_READERS - 2) {
    fprintf(stderr, "ros2_reader: at most %d segments\n", MAX_READERS - 2);
    return 1;
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)atoi(argv[2]), NULL, NULL);
  if (check(participant, "participant") != 0) return 3;
  struct Subscription subs[MAX_READERS];
  int n = 0;
  const int count = live ? atoi(argv[4]) : 1;
  char name[512];
  if (live) {
    subs[n++] = (struct Subscription){
        KIND_TF, NULL, make_reader(participant, &tf2_msgs_msg_dds__TFMessage__desc, "rt/tf", 0), 0};
    snprintf(name, sizeof name, "rt/%s/joint_states", argv[3]);
    subs[n++] = (struct Subscription){
        KIND_JOINTS, NULL, make_reader(participant, &sensor_msgs_msg_dds__JointState__desc, name, 0), 0};
    for (int i = 5; i < argc; ++i) {
      snprintf(name, sizeof name, "rt/%s/%s/imu", argv[3], argv[i]);
      subs[n++] = (struct Subscription){
          KIND_IMU, argv[i], make_reader(participant, &sensor_msgs_msg_dds__Imu__desc, name, 0), 0};
    }
  } else {
    subs[n++] = (struct Subscription){
        KIND_STATIC, NULL, make_reader(participant, &tf2_msgs_msg_dds__TFMessage__desc, "rt/tf_static", 1),
        0};
  }
  const dds_entity_t waitset = dds_create_waitset(participant);
  for (int i = 0; i < n; ++i) {
    if (check(subs[i].reader, "reader") != 0) return 3;
    const dds_entity_t condition = dds_create_readcondition(subs[i].reader, DDS_ANY_STATE);
    if (check(dds_waitset_attach(waitset, condition, i), "waitset") != 0) return 3;
  }
  const dds_time_t deadline = dds_time() + DDS_SECS(WAIT_S);
  int missing = n;
  while (missing > 0 && dds_time() < deadline) {
    dds_waitset_wait_until(waitset, NULL, 0, deadline);
    missing = 0;
    for (int i = 0; i < n; ++i) {
      take(&subs[i], count);
      if (subs[i].received < count) ++missing;
    }
  }
  fflush(stdout);
  for (int i = 0; i < n; ++i) {
    if (subs[i].received < count) {
      fprintf(stderr, "ros2_reader: reader %d (kind %d %s) received %d of %d within %d s\n", i,
              (int)subs[i].kind, subs[i].segment ? subs[i].segment : "", subs[i].received, count, WAIT_S);
    }
  }
  dds_delete(participant);
  return missing == 0 ? 0 : 4;
}
