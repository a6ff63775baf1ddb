// voxel_filter: /lidar_points -> /downsampled_pointcloud. Crops by range in the sensor frame, moves
// the points into base_link, deskews them to the scan's last firing when wheel odometry is given
// (per-point times from the cloud's time field), and keeps one centroid per voxel of leaf_size.
// Clouds that do not convert, hold no points or (deskewing) have no odometry over their firings
// are counted and skipped.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <mutex>
#include <thread>

#include "ndtloc/core/deskew.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/runtime/qos.hpp"
#include "ndtloc/runtime/node_main.hpp"
#include "ndtloc/runtime/run_config.hpp"
#include "ndtloc/runtime/say_sparingly.hpp"
#include "ndtloc/runtime/scan_queue.hpp"
#include "ndtloc/runtime/sensor_scan.hpp"
#include "ndtloc/runtime/stop_signal.hpp"
#include "ndtloc/runtime/twist_subscription.hpp"
#include "ndtloc/transport/cloud_subscriber.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/point_cloud2.hpp"

namespace {

using namespace ndtloc;

void run(const runtime::RosParameters& p, transport::Participant& participant) {
  std::vector<double> leaf = p.numbers("leaf_size", {1.0, 1.0, 1.0});
  if (leaf.size() == 1) leaf.assign(3, leaf[0]);
  if (leaf.size() != 3) throw std::runtime_error("leaf_size is one number or three");
  VoxelGridOptions vo;
  vo.leaf = Eigen::Vector3d(leaf[0], leaf[1], leaf[2]);
  vo.intensity = false;
  VoxelGrid grid(vo);
  const double min_range = p.number("min_range", 0.0), max_range = p.number("max_range", 200.0);
  const std::string base_frame = p.text("base_frame", "base_link");
  Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
  if (const std::string e = p.path("extrinsics"); !e.empty()) base_from_sensor = runtime::read_extrinsics(e);
  const auto mount = p.numbers("base_to_sensor", {}, 0);
  if (!mount.empty()) {
    if (mount.size() != 6) throw std::runtime_error("base_to_sensor is [x, y, z, roll, pitch, yaw] (m, degrees)");
    base_from_sensor = pose_from_vector(runtime::pose_vector_from_degrees(mount));
  }
  const std::string odometry_topic = p.text("odometry_topic", "");
  const double odometry_wait_ms = p.number("odometry_wait_ms", 50.0);

  std::optional<runtime::TwistSubscription> odometry;
  if (!odometry_topic.empty()) odometry.emplace(participant, odometry_topic);
  // reliable: for replays that must lose nothing (the default is the sensor-data QoS, best effort).
  const transport::Qos qos = runtime::scan_qos(p.flag("reliable", false));
  auto writer = participant.writer<sensor_msgs::msg::PointCloud2>(p.text("output_topic", "/downsampled_pointcloud"), qos);
  // The middleware's thread only queues the clouds; a worker filters them (it may wait for odometry,
  // which that same thread delivers).
  struct Input {
    PointCloud cloud;
    std_msgs::msg::Header header;
  };
  runtime::BoundedQueue<Input> queue(static_cast<std::size_t>(std::max(1, p.integer("queue_size", 2))), true);
  std::atomic<std::uint64_t> dropped{0};
  std::uint64_t skipped = 0, not_deskewed = 0, published = 0;
  transport::CloudSubscriber input(participant, p.text("input_topic", "/lidar_points"), qos,
                                   [&](PointCloud&& cloud, const std_msgs::msg::Header& header) {
                                     dropped += queue.push({std::move(cloud), header});
                                   });
  std::thread worker([&] {
    std::vector<Eigen::Vector3f> points;
    std::vector<float> dt;
    double previous_end = -1;
    while (!runtime::stop_requested()) {
      auto in = queue.pop(std::chrono::milliseconds(100));
      if (!in) continue;
      std::string error;
      const double stamp = runtime::from_ns(transport::to_nanoseconds(in->header.stamp()));
      const auto scan = runtime::scan_of_cloud(in->cloud, stamp, error);
      if (!scan) {
        ++skipped;
        std::fprintf(stderr, "voxel_filter: skipped a cloud: %s\n", error.c_str());
        continue;
      }
      runtime::to_base_frame(*scan, base_from_sensor, min_range, max_range, points, dt);
      const double from = previous_end >= 0 ? std::min(previous_end, scan->start) : scan->start;
      previous_end = scan->end;
      if (odometry && scan->end > scan->start) {
        // Deskew with the wheels' motion since the last scan; wait a little for it to cover this one.
        odometry->wait_past(scan->end, std::chrono::duration<double, std::milli>(odometry_wait_ms));
        const auto twist = odometry->mean_twist(from, scan->end);
        if (!twist) {
          // Published as it is, a moving sensor's cloud would be smeared by its motion (a metre at
          // 10 m/s), and matched as if it were not: not published (a filter started mid-drive
          // has no odometry for its first cloud; odometry that stopped has none for any).
          if (runtime::worth_saying(++not_deskewed))
            std::fprintf(stderr, "voxel_filter: skipped the cloud of %.3f s: no odometry on %s over its firings from %.3f s "
                         "(%llu so far)\n", scan->end, odometry_topic.c_str(), from,
                         static_cast<unsigned long long>(not_deskewed));
          continue;
        }
        deskew(points, dt, *twist, points);
      }
      const std::vector<Eigen::Vector3f> filtered = grid.filter(points);
      std_msgs::msg::Header out;
      out.stamp(in->header.stamp());  // the scan's last firing, as it came
      out.frame_id(base_frame);
      writer.write(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(filtered), out));
      ++published;
    }
  });
  std::fprintf(stderr, "voxel_filter: %s -> %s, leaf %g %g %g m%s\n", p.text("input_topic", "/lidar_points").c_str(),
               p.text("output_topic", "/downsampled_pointcloud").c_str(), leaf[0], leaf[1], leaf[2],
               odometry_topic.empty() ? "" : (", deskewed with " + odometry_topic).c_str());
  runtime::spin();
  queue.close();
  worker.join();
  if (dropped) std::fprintf(stderr, "voxel_filter: %llu clouds dropped (queue full)\n", static_cast<unsigned long long>(dropped.load()));
  std::fprintf(stderr, "voxel_filter: %llu clouds published, %llu skipped: %llu did not convert, %llu without points, "
               "%llu without odometry to deskew them\n", static_cast<unsigned long long>(published),
               static_cast<unsigned long long>(skipped + not_deskewed + input.rejected()),
               static_cast<unsigned long long>(input.rejected()), static_cast<unsigned long long>(skipped),
               static_cast<unsigned long long>(not_deskewed));
}

}  // namespace

int main(int argc, char** argv) {
  return ndtloc::runtime::node_main(argc, argv, "voxel_filter", "/lidar_points -> /downsampled_pointcloud", run);
}
