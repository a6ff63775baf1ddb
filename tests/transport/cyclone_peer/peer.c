/* An independent DDS peer, written against Cyclone DDS (what a ROS 2 node on rmw_cyclonedds runs).
 *   ndtloc_cyclone_peer listen DOMAIN SECONDS   prints one line per first sample on rt/localized_pose,
 *                                                 rt/tf and rt/lidar_points, exits 0 once all three came
 *   ndtloc_cyclone_peer localizer DOMAIN SECONDS  what RViz and a planner take of a localizer: prints
 *                                                 every sample of rt/localized_pose, rt/tf and
 *                                                 rt/tf_static (transient local, as tf2_ros listens),
 *                                                 one line each, and of rt/diagnostics (what a
 *                                                 diagnostic_aggregator reads) each status's level,
 *                                                 name and keys; exits 0 once 30 poses, 30 transforms
 *                                                 out of map, a static frame and 3 diagnostics came,
 *                                                 1 at SECONDS
 *   ndtloc_cyclone_peer publish DOMAIN SECONDS  publishes a 1000-point xyz PointCloud2 on
 *                                                 rt/cyclone_points ten times a second, for 2 s
 *                                                 after a reader matched (exit 0) or SECONDS (exit 1)
 *   ndtloc_cyclone_peer count DOMAIN SECONDS     a best-effort reader of rt/lidar_points (the sensor-data
 *                                                 QoS, depth 5, as rclcpp's SensorDataQoS): prints "clouds N
 *                                                 bytes B" after SECONDS (how many a stream delivered whole)
 *   ndtloc_cyclone_peer graph DOMAIN SECONDS     what a Jazzy graph cache reads: prints "writer TOPIC TYPE
 *                                                 USER_DATA" for every writer discovery reports and "node
 *                                                 NS NAME gid=HEX readers=N writers=M" for every
 *                                                 ros_discovery_info sample (Jazzy's 16-byte gids);
 *                                                 exits 0 after SECONDS
 * QoS as ROS 2's defaults (reliable, volatile, keep last 10). */
#include <dds/dds.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ros_types.h"

static dds_qos_t* ros_default_qos(void) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  return q;
}

static int listen(dds_entity_t participant, int seconds) {
  dds_qos_t* qos = ros_default_qos();
  dds_entity_t pose_topic = dds_create_topic(participant, &geometry_msgs_msg_dds__PoseWithCovarianceStamped__desc,
                                             "rt/localized_pose", NULL, NULL);
  dds_entity_t tf_topic = dds_create_topic(participant, &tf2_msgs_msg_dds__TFMessage__desc, "rt/tf", NULL, NULL);
  dds_entity_t cloud_topic =
      dds_create_topic(participant, &sensor_msgs_msg_dds__PointCloud2__desc, "rt/lidar_points", NULL, NULL);
  dds_entity_t readers[3] = {dds_create_reader(participant, pose_topic, qos, NULL),
                             dds_create_reader(participant, tf_topic, qos, NULL),
                             dds_create_reader(participant, cloud_topic, qos, NULL)};
  dds_delete_qos(qos);
  int got[3] = {0, 0, 0};
  for (int t = 0; t < seconds * 100 && !(got[0] && got[1] && got[2]); ++t) {
    for (int k = 0; k < 3; ++k) {
      void* samples[1] = {NULL};
      dds_sample_info_t info[1];
      const int n = dds_take(readers[k], samples, info, 1, 1);
      if (n > 0 && info[0].valid_data && !got[k]) {
        got[k] = 1;
        if (k == 0) {
          const geometry_msgs_msg_dds__PoseWithCovarianceStamped_* m = samples[0];
          printf("pose frame=%s sec=%d nanosec=%u x=%.3f y=%.3f z=%.3f qw=%.6f cov0=%.4f cov35=%.4f\n",
                 m->header.frame_id, m->header.stamp.sec, m->header.stamp.nanosec, m->pose.pose.position.x,
                 m->pose.pose.position.y, m->pose.pose.position.z, m->pose.pose.orientation.w, m->pose.covariance[0],
                 m->pose.covariance[35]);
        } else if (k == 1) {
          const tf2_msgs_msg_dds__TFMessage_* m = samples[0];
          printf("tf transforms=%u", m->transforms._length);
          for (uint32_t i = 0; i < m->transforms._length; ++i)
            printf(" %s->%s", m->transforms._buffer[i].header.frame_id, m->transforms._buffer[i].child_frame_id);
          printf("\n");
        } else {
          const sensor_msgs_msg_dds__PointCloud2_* m = samples[0];
          uint64_t sum = 0;
          for (uint32_t i = 0; i < m->data._length; ++i) sum = sum * 31 + m->data._buffer[i];
          printf("cloud frame=%s width=%u height=%u fields=%u point_step=%u bytes=%u checksum=%llu\n",
                 m->header.frame_id, m->width, m->height, m->fields._length, m->point_step, m->data._length,
                 (unsigned long long)sum);
        }
        fflush(stdout);
      }
      if (n > 0) dds_return_loan(readers[k], samples, n);
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  return got[0] && got[1] && got[2] ? 0 : 1;
}

static void print_transforms(const char* topic, const tf2_msgs_msg_dds__TFMessage_* m, int* from_map) {
  for (uint32_t i = 0; i < m->transforms._length; ++i) {
    const geometry_msgs_msg_dds__TransformStamped_* t = &m->transforms._buffer[i];
    printf("%s %s->%s sec=%d nanosec=%u x=%.6f y=%.6f z=%.6f\n", topic, t->header.frame_id, t->child_frame_id,
           t->header.stamp.sec, t->header.stamp.nanosec, t->transform.translation.x, t->transform.translation.y,
           t->transform.translation.z);
    if (strcmp(t->header.frame_id, "map") == 0) ++*from_map;
  }
}

static int localizer(dds_entity_t participant, int seconds) {
  dds_qos_t* qos = ros_default_qos();
  dds_qos_t* tf_qos = ros_default_qos();
  dds_qset_history(tf_qos, DDS_HISTORY_KEEP_LAST, 100);
  dds_qos_t* static_qos = ros_default_qos();
  dds_qset_durability(static_qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(static_qos, DDS_HISTORY_KEEP_LAST, 100);
  dds_entity_t readers[4] = {
      dds_create_reader(participant,
                        dds_create_topic(participant, &geometry_msgs_msg_dds__PoseWithCovarianceStamped__desc,
                                         "rt/localized_pose", NULL, NULL),
                        qos, NULL),
      dds_create_reader(participant, dds_create_topic(participant, &tf2_msgs_msg_dds__TFMessage__desc, "rt/tf", NULL, NULL),
                        tf_qos, NULL),
      dds_create_reader(participant,
                        dds_create_topic(participant, &tf2_msgs_msg_dds__TFMessage__desc, "rt/tf_static", NULL, NULL),
                        static_qos, NULL),
      dds_create_reader(participant,
                        dds_create_topic(participant, &diagnostic_msgs_msg_dds__DiagnosticArray__desc, "rt/diagnostics",
                                         NULL, NULL),
                        qos, NULL)};
  dds_delete_qos(qos);
  dds_delete_qos(tf_qos);
  dds_delete_qos(static_qos);
  int poses = 0, from_map = 0, statics = 0, diagnostics = 0;
  for (int t = 0; t < seconds * 100 && !(poses >= 30 && from_map >= 30 && statics > 0 && diagnostics >= 3); ++t) {
    for (int k = 0; k < 4; ++k) {
      void* samples[16] = {NULL};
      dds_sample_info_t info[16];
      const int n = dds_take(readers[k], samples, info, 16, 16);
      for (int i = 0; i < n; ++i) {
        if (!info[i].valid_data) continue;
        if (k == 0) {
          const geometry_msgs_msg_dds__PoseWithCovarianceStamped_* m = samples[i];
          printf("pose frame=%s sec=%d nanosec=%u x=%.6f y=%.6f z=%.6f\n", m->header.frame_id, m->header.stamp.sec,
                 m->header.stamp.nanosec, m->pose.pose.position.x, m->pose.pose.position.y, m->pose.pose.position.z);
          ++poses;
        } else if (k == 1) {
          print_transforms("tf", samples[i], &from_map);
        } else if (k == 2) {
          int ignored = 0;
          print_transforms("tf_static", samples[i], &ignored);
          ++statics;
        } else {
          const diagnostic_msgs_msg_dds__DiagnosticArray_* m = samples[i];
          for (uint32_t j = 0; j < m->status._length; ++j) {
            const diagnostic_msgs_msg_dds__DiagnosticStatus_* d = &m->status._buffer[j];
            printf("diagnostics level=%u name=%s message=%s keys=", (unsigned)d->level, d->name, d->message);
            for (uint32_t v = 0; v < d->values._length; ++v) printf("%s%s", v ? "," : "", d->values._buffer[v].key);
            printf("\n");
          }
          ++diagnostics;
        }
      }
      if (n > 0) dds_return_loan(readers[k], samples, n);
    }
    fflush(stdout);
    dds_sleepfor(DDS_MSECS(10));
  }
  return poses >= 30 && from_map >= 30 && statics > 0 && diagnostics >= 3 ? 0 : 1;
}

static int publish(dds_entity_t participant, int seconds) {
  dds_qos_t* qos = ros_default_qos();
  dds_entity_t topic =
      dds_create_topic(participant, &sensor_msgs_msg_dds__PointCloud2__desc, "rt/cyclone_points", NULL, NULL);
  dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  enum { kPoints = 1000 };
  static const char* names[3] = {"x", "y", "z"};
  sensor_msgs_msg_dds__PointField_ fields[3];
  for (int i = 0; i < 3; ++i) {
    fields[i].name = (char*)names[i];
    fields[i].offset = 4u * (uint32_t)i;
    fields[i].datatype = 7; /* FLOAT32 */
    fields[i].count = 1;
  }
  static uint8_t data[kPoints * 12];
  for (int p = 0; p < kPoints; ++p) {
    const float xyz[3] = {(float)p, (float)p * 0.5f, -1.0f};
    memcpy(data + 12 * p, xyz, 12);
  }
  sensor_msgs_msg_dds__PointCloud2_ m;
  memset(&m, 0, sizeof m);
  m.header.frame_id = "cyclone";
  m.header.stamp.sec = 42;
  m.height = 1;
  m.width = kPoints;
  m.fields._buffer = fields;
  m.fields._length = m.fields._maximum = 3;
  m.point_step = 12;
  m.row_step = 12 * kPoints;
  m.data._buffer = data;
  m.data._length = m.data._maximum = sizeof data;
  m.is_dense = true;
  /* Until `seconds` pass, or 2 s after a reader matched (enough for it to take one). */
  int after_match = 0;
  for (int t = 0; t < seconds * 10 && after_match < 20; ++t) {
    dds_publication_matched_status_t status;
    dds_get_publication_matched_status(writer, &status);
    if (status.current_count > 0) ++after_match;
    dds_write(writer, &m);
    dds_sleepfor(DDS_MSECS(100));
  }
  return after_match > 0 ? 0 : 1;
}

static int count(dds_entity_t participant, int seconds) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 5);
  const dds_entity_t topic =
      dds_create_topic(participant, &sensor_msgs_msg_dds__PointCloud2__desc, "rt/lidar_points", NULL, NULL);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  unsigned long clouds = 0, bytes = 0;
  for (int t = 0; t < seconds * 1000; ++t) {
    void* samples[1] = {NULL};
    dds_sample_info_t info[1];
    while (dds_take(reader, samples, info, 1, 1) > 0) {
      if (info[0].valid_data) {
        ++clouds;
        bytes += ((const sensor_msgs_msg_dds__PointCloud2_*)samples[0])->data._length;
      }
      dds_return_loan(reader, samples, 1);
      samples[0] = NULL;
    }
    dds_sleepfor(DDS_MSECS(1));
  }
  printf("clouds %lu bytes %lu\n", clouds, bytes);
  return 0;
}

static int graph(dds_entity_t participant, int seconds) {
  const dds_entity_t writers = dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, NULL, NULL);
  dds_qos_t* qos = ros_default_qos();
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t info_topic = dds_create_topic(
      participant, &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc, "ros_discovery_info", NULL, NULL);
  const dds_entity_t infos = dds_create_reader(participant, info_topic, qos, NULL);
  dds_delete_qos(qos);
  for (int t = 0; t < seconds * 100; ++t) {
    void* samples[1] = {NULL};
    dds_sample_info_t info[1];
    if (dds_take(writers, samples, info, 1, 1) > 0) {
      const dds_builtintopic_endpoint_t* e = samples[0];
      void* data = NULL;
      size_t size = 0;
      if (info[0].valid_data && e->qos && dds_qget_userdata(e->qos, &data, &size))
        printf("writer %s %s %.*s\n", e->topic_name, e->type_name, (int)size, size ? (const char*)data : "");
      dds_free(data);
      dds_return_loan(writers, samples, 1);
    }
    samples[0] = NULL;
    if (dds_take(infos, samples, info, 1, 1) > 0) {
      const rmw_dds_common_msg_dds__ParticipantEntitiesInfo_* m = samples[0];
      for (uint32_t i = 0; info[0].valid_data && i < m->node_entities_info_seq._length; ++i) {
        const rmw_dds_common_msg_dds__NodeEntitiesInfo_* n = &m->node_entities_info_seq._buffer[i];
        printf("node %s %s gid=", n->node_namespace, n->node_name);
        for (int b = 0; b < 16; ++b) printf("%02x", m->gid.data[b]);
        printf(" readers=%u writers=%u\n", n->reader_gid_seq._length, n->writer_gid_seq._length);
      }
      dds_return_loan(infos, samples, 1);
    }
    fflush(stdout);
    dds_sleepfor(DDS_MSECS(10));
  }
  return 0;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s listen|localizer|publish|graph|count DOMAIN SECONDS\n", argv[0]);
    return 2;
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)atoi(argv[2]), NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "cyclone peer: cannot create a participant: %s\n", dds_strretcode(-participant));
    return 3;
  }
  const int seconds = atoi(argv[3]);
  const int rc = strcmp(argv[1], "listen") == 0      ? listen(participant, seconds)
                 : strcmp(argv[1], "localizer") == 0 ? localizer(participant, seconds)
                 : strcmp(argv[1], "graph") == 0     ? graph(participant, seconds)
                 : strcmp(argv[1], "count") == 0     ? count(participant, seconds)
                                                     : publish(participant, seconds);
  dds_delete(participant);
  return rc;
}
