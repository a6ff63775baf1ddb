// Recordings of pub/sub messages: ROS 1 bags (v2.0), rosbag2 sqlite3 (.db3) and MCAP, read through one
// interface, in time order, without ROS.
//
// open_bag() takes a file (.bag, .db3, .mcap: told apart by their magic bytes) or a rosbag2 directory
// (metadata.yaml beside one or more split files, or just the files). Messages come as their bytes
// (ROS 1 serialization or CDR, as recorded) with the topic they were recorded on; ros_messages.hpp
// decodes the types ndtloc uses. A recording cut off by a crash reads up to its last complete record
// and says so in summary().warnings.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace ndtloc::io {

// Names the file, the byte offset and what is wrong there.
struct BagError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class MessageEncoding : std::uint8_t { Ros1, Cdr, Other };

struct BagTopic {
  std::string name;
  std::string type;                // as recorded: "sensor_msgs/Imu" (ROS 1) or "sensor_msgs/msg/Imu"
  MessageEncoding encoding = MessageEncoding::Other;
  std::string encoding_name{};     // "ros1", "cdr", ...
  std::string definition{};        // message definition text (ros1msg / ros2msg), may be empty
  std::string definition_encoding{}; // "ros1msg", "ros2msg", "" when unknown
  std::string md5sum{};            // ROS 1 only
  std::string offered_qos{};       // rosbag2's offered_qos_profiles (YAML), may be empty
  std::uint64_t count = 0;         // messages on this topic
};

struct BagSummary {
  std::string storage;             // "ros1", "sqlite3", "mcap"
  std::vector<std::string> files;  // the files read, in order
  std::vector<BagTopic> topics;
  std::uint64_t messages = 0;
  std::int64_t start_ns = 0, end_ns = 0;  // first and last message's record time (0 when empty)
  std::uint64_t bytes = 0;                // size of the files
  std::vector<std::string> warnings;      // a cut-off file, an index that did not match, ...
  double duration_s() const { return static_cast<double>(end_ns - start_ns) * 1e-9; }
  // Index into topics, or -1.
  int topic_index(const std::string& name) const;
};

struct BagMessage {
  std::int64_t log_time_ns = 0;      // when it was recorded
  std::int64_t publish_time_ns = 0;  // when it was published (the log time where not recorded)
  std::uint32_t topic = 0;           // index into BagSummary::topics
  std::span<const std::byte> data;   // valid until the next call of next()
};

class BagReader {
 public:
  virtual ~BagReader() = default;
  virtual const BagSummary& summary() const = 0;
  // Only messages on these topics (by name; empty: all). Call before the first next().
  virtual void set_topic_filter(const std::vector<std::string>& topics) = 0;
  // The next message in record-time order (ties in file order); false at the end. Throws BagError
  // when a record is corrupt; a file that just ends early ends the messages and adds a warning.
  virtual bool next(BagMessage& out) = 0;
};

// Throws BagError naming the path when it is not a recording we can read.
std::unique_ptr<BagReader> open_bag(const std::string& path);

// rosbag2's name of a ROS 1 type ("sensor_msgs/Imu" -> "sensor_msgs/msg/Imu"); ROS 2 names unchanged.
std::string ros2_type_name(const std::string& type);

}  // namespace ndtloc::io
