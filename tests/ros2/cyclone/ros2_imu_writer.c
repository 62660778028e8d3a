// SPDX-License-Identifier: MIT
// A ROS 2 IMU driver as Cyclone DDS sees one: sensor_msgs/msg/Imu on rt/IMU_TOPIC and
// sensor_msgs/msg/MagneticField (tesla) on rt/MAG_TOPIC, C types made by idlc from the same idl/ros2 files.
// Used by ros2_test.cpp against mocapd over UDP on 127.0.0.1 (CYCLONEDDS_URI from the test).
//
//   ros2_imu_writer DOMAIN IMU_TOPIC MAG_TOPIC SAMPLES
//
// SAMPLES: one sample a line, "SEC NANOSEC GX GY GZ AX AY AZ MX MY MZ" (rad/s, m/s², tesla; NaN for no
// field). Each sample's field is written (same stamp) before its Imu message, in batches of BATCH whose
// fields are acknowledged before their Imu messages go out, so mocapd pairs every sample with its own
// field. Reliable keep_all, so nothing is lost. Exits 0 once every message is acknowledged, 4 when no
// reader matched within 20 s, 3 on a DDS error, 2 on a bad SAMPLES file, 1 on usage.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "Imu_.h"
#include "MagneticField_.h"
#include "dds/dds.h"

// Fields wait for their Imu samples in mocapd's field reader: two batches of them must fit its history
// (the test's keep_all depth, 1200), or the acknowledgements below would wait for Imu messages not yet sent.
#define BATCH 500

static int check(dds_return_t rc, const char* what) {
  if (rc >= 0) return 0;
  fprintf(stderr, "ros2_imu_writer: %s: %s\n", what, dds_strretcode(rc));
  return 3;
}

static dds_entity_t make_writer(dds_entity_t participant, const dds_topic_descriptor_t* type,
                                const char* ros_topic) {
  char name[512];
  snprintf(name, sizeof name, "rt/%s", ros_topic[0] == '/' ? ros_topic + 1 : ros_topic);
  const dds_entity_t topic = dds_create_topic(participant, type, name, NULL, NULL);
  if (topic < 0) return topic;
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  return writer;
}

static int wait_matched(dds_entity_t writer) {
  for (int i = 0; i < 2000; ++i) {
    dds_publication_matched_status_t status;
    if (dds_get_publication_matched_status(writer, &status) < 0) return 3;
    if (status.current_count >= 1) return 0;
    dds_sleepfor(DDS_MSECS(10));
  }
  fprintf(stderr, "ros2_imu_writer: no reader matched within 20 s\n");
  return 4;
}

struct Row {
  int sec;
  unsigned nanosec;
  double v[9];
};

/// The stamp of `row` into `header`, and the three values from `xyz` into `v`.
static void set_stamp(std_msgs_msg_dds__Header_* header, const struct Row* row) {
  header->stamp_.sec_ = row->sec;
  header->stamp_.nanosec_ = row->nanosec;
}
static void set_vector(geometry_msgs_msg_dds__Vector3_* v, const double* xyz) {
  v->x_ = xyz[0];
  v->y_ = xyz[1];
  v->z_ = xyz[2];
}

int main(int argc, char** argv) {
  if (argc != 5) {
    fprintf(stderr, "usage: ros2_imu_writer DOMAIN IMU_TOPIC MAG_TOPIC SAMPLES\n");
    return 1;
  }
  FILE* in = fopen(argv[4], "r");
  if (in == NULL) {
    fprintf(stderr, "ros2_imu_writer: %s: cannot open\n", argv[4]);
    return 2;
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)atoi(argv[1]), NULL, NULL);
  if (check(participant, "participant") != 0) return 3;
  const dds_entity_t imu_writer = make_writer(participant, &sensor_msgs_msg_dds__Imu__desc, argv[2]);
  const dds_entity_t mag_writer =
      make_writer(participant, &sensor_msgs_msg_dds__MagneticField__desc, argv[3]);
  if (check(imu_writer, "Imu writer") != 0 || check(mag_writer, "MagneticField writer") != 0) return 3;
  int rc = wait_matched(imu_writer);
  if (rc == 0) rc = wait_matched(mag_writer);
  sensor_msgs_msg_dds__Imu_ imu;
  memset(&imu, 0, sizeof imu);
  imu.header_.frame_id_ = "imu_link";
  imu.orientation_covariance_[0] = -1.0;  // a driver without an orientation estimate
  sensor_msgs_msg_dds__MagneticField_ field;
  memset(&field, 0, sizeof field);
  field.header_.frame_id_ = "imu_link";
  static struct Row rows[BATCH];
  unsigned long written = 0;
  int eof = 0;
  while (rc == 0 && !eof) {
    int n = 0;
    while (n < BATCH) {
      struct Row* r = &rows[n];
      const int got = fscanf(in, "%d %u %lf %lf %lf %lf %lf %lf %lf %lf %lf", &r->sec, &r->nanosec, &r->v[0],
                             &r->v[1], &r->v[2], &r->v[3], &r->v[4], &r->v[5], &r->v[6], &r->v[7], &r->v[8]);
      if (got == EOF) {
        eof = 1;
        break;
      }
      if (got != 11) {
        fprintf(stderr, "ros2_imu_writer: %s: sample %lu: expected 11 numbers\n", argv[4],
                written + (unsigned long)n + 1);
        return 2;
      }
      ++n;
    }
    for (int i = 0; i < n && rc == 0; ++i) {
      set_stamp(&field.header_, &rows[i]);
      set_vector(&field.magnetic_field_, &rows[i].v[6]);
      rc = check(dds_write(mag_writer, &field), "write MagneticField");
    }
    if (rc == 0) rc = check(dds_wait_for_acks(mag_writer, DDS_SECS(10)), "MagneticField acknowledgements");
    for (int i = 0; i < n && rc == 0; ++i) {
      set_stamp(&imu.header_, &rows[i]);
      set_vector(&imu.angular_velocity_, &rows[i].v[0]);
      set_vector(&imu.linear_acceleration_, &rows[i].v[3]);
      rc = check(dds_write(imu_writer, &imu), "write Imu");
    }
    written += (unsigned long)n;
  }
  fclose(in);
  if (rc == 0) rc = check(dds_wait_for_acks(imu_writer, DDS_SECS(20)), "Imu acknowledgements");
  if (rc == 0) printf("ros2_imu_writer: %lu samples written and acknowledged\n", written);
  dds_delete(participant);
  return rc;
}
