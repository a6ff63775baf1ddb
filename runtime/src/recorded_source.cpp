#include "ndtloc/runtime/recorded_source.hpp"

#include <cstdio>
#include <stdexcept>

#include "ndtloc/core/packed_cloud.hpp"
#include "ndtloc/drivers/udp.hpp"
#include "ndtloc/io/bag.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/io/scan_folder.hpp"

namespace ndtloc::runtime {
namespace {

void count(std::map<std::string, std::uint64_t>& skipped, const std::string& where, const std::string& why) {
  if (skipped[why]++ == 0) std::fprintf(stderr, "ndtloc: %s: skipped: %s\n", where.c_str(), why.c_str());
}

void read_folder(const RecordedSourceOptions& o, const std::function<bool()>& stop, const std::function<void(SensorScan&&)>& offer,
                 std::map<std::string, std::uint64_t>& skipped) {
  const io::ScanFolder folder = io::read_scan_folder(o.scans, o.times);
  drivers::ReplayClock clock(o.speed);
  for (std::size_t i = 0; i < folder.files.size() && !stop(); ++i) {
    PointCloud cloud;
    try {
      cloud = io::read_scan(folder.files[i]);
    } catch (const std::exception& e) {
      count(skipped, folder.files[i], e.what());
      continue;
    }
    // Stamped as a message would carry the time: a folder and a recording of it give the same poses.
    const std::int64_t ns = to_ns(folder.times[i]);
    clock.wait(ns);
    std::string error;
    auto s = scan_of_cloud(cloud, from_ns(ns), error);
    if (!s) {
      count(skipped, folder.files[i], error);
      continue;
    }
    s->completed = std::chrono::steady_clock::now();
    offer(std::move(*s));
  }
}

void read_bag(const RecordedSourceOptions& o, const std::function<bool()>& stop, ScanDecoder& decoder,
              const std::function<void(SensorScan&&)>& offer, std::map<std::string, std::uint64_t>& skipped) {
  const auto bag = io::open_bag(o.bag);
  for (const auto& w : bag->summary().warnings) std::fprintf(stderr, "ndtloc: warning: %s\n", w.c_str());
  const int topic = bag->summary().topic_index(o.topic);
  if (topic < 0) throw std::runtime_error(o.bag + ": no topic " + o.topic);
  const io::BagTopic& t = bag->summary().topics[static_cast<std::size_t>(topic)];
  const io::msg::Type type = io::msg::type_of(t.type);
  if (type != io::msg::Type::PointCloud2 && type != io::msg::Type::VelodyneScan && type != io::msg::Type::OusterPacket &&
      type != io::msg::Type::LaserScan)
    throw std::runtime_error(o.bag + ": " + o.topic + " is " + t.type +
                             ", not a PointCloud2, VelodyneScan, Ouster PacketMsg or LaserScan");
  bag->set_topic_filter({o.topic});
  drivers::ReplayClock clock(o.speed);
  std::vector<SensorScan> done;
  io::msg::PointCloud2 cloud_message;
  io::msg::VelodyneScan velodyne;
  io::msg::OusterPacket ouster;
  io::msg::LaserScan laser;
  io::BagMessage m;
  const auto deliver = [&] {
    for (auto& s : done) offer(std::move(s));
    done.clear();
  };
  while (!stop() && bag->next(m)) {
    clock.wait(m.log_time_ns);
    try {
      switch (type) {
        case io::msg::Type::PointCloud2: {
          io::msg::decode(m.data, t.encoding, cloud_message);
          std::string error;
          auto cloud = unpack_cloud(cloud_message.layout, error);
          std::optional<SensorScan> s;
          if (cloud) s = scan_of_cloud(*cloud, from_ns(cloud_message.header.stamp_ns), error);
          if (!s) {
            count(skipped, o.topic, error);
            break;
          }
          s->completed = std::chrono::steady_clock::now();
          offer(std::move(*s));
          break;
        }
        case io::msg::Type::LaserScan: {
          io::msg::decode(m.data, t.encoding, laser);
          std::string error;
          std::optional<SensorScan> s = scan_of_laser_scan(laser.scan, error);
          if (!s) {
            count(skipped, o.topic, error);
            break;
          }
          s->completed = std::chrono::steady_clock::now();
          offer(std::move(*s));
          break;
        }
        case io::msg::Type::VelodyneScan:
          io::msg::decode(m.data, t.encoding, velodyne);
          for (const auto& p : velodyne.packets) decoder.add(p.data, p.stamp_ns, done);
          deliver();
          break;
        default:
          io::msg::decode(m.data, t.encoding, ouster);
          decoder.add(ouster.buf, m.log_time_ns, done);
          deliver();
          break;
      }
    } catch (const io::msg::MessageError& e) {
      count(skipped, o.topic, e.what());
    }
  }
  if (auto last = decoder.flush()) offer(std::move(*last));
}

}  // namespace

void read_recorded_scans(const RecordedSourceOptions& options, const std::function<bool()>& stop, ScanDecoder& decoder,
                         const std::function<void(SensorScan&&)>& offer, std::map<std::string, std::uint64_t>& skipped) {
  if (!options.scans.empty()) read_folder(options, stop, offer, skipped);
  else read_bag(options, stop, decoder, offer, skipped);
}

}  // namespace ndtloc::runtime
