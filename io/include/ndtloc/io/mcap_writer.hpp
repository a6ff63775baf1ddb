// MCAP files with the ROS 2 profile (mcap.dev/spec): CDR messages on channels with ros2msg schemas
// and offered_qos_profiles metadata, in zstd (or lz4, or uncompressed) chunks followed by their
// message indexes, then the summary (schemas, channels, statistics, chunk indexes), its offsets and
// CRCs - what Foxglove, Lichtblick and `ros2 bag info` read. Records stream to the file as chunks fill;
// what is kept grows only with the number of chunks.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace ndtloc::io {

struct McapChannel {
  std::string topic;
  std::string type;                          // "sensor_msgs/msg/PointCloud2"
  std::string schema;                        // the definition text
  std::string schema_encoding = "ros2msg";
  std::string message_encoding = "cdr";
  std::string offered_qos{};                 // rosbag2's offered_qos_profiles YAML ("" leaves it out)
};

struct McapWriterOptions {
  std::string compression = "zstd";  // "zstd", "lz4" or "" (none)
  std::size_t chunk_size = 4u << 20;  // uncompressed bytes a chunk collects before it is written
  int zstd_level = 3;
  std::string profile = "ros2";
  std::string library = "ndtloc";
};

class McapWriter {
 public:
  // Throws std::runtime_error naming the file when it cannot be created or written.
  McapWriter(const std::string& path, McapWriterOptions options = {});
  ~McapWriter();  // closes, if close() was not called (errors then are lost: call close())
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // A channel id for messages on the topic; a schema of the same type and text is written once.
  std::uint16_t add_channel(const McapChannel& channel);
  void write(std::uint16_t channel, std::int64_t log_time_ns, std::int64_t publish_time_ns, std::span<const std::byte> data);
  // Writes the last chunk, the data end, the summary and the footer.
  void close();

  std::uint64_t messages() const { return message_count_; }
  const std::string& path() const { return path_; }

 private:
  struct ChunkIndex {
    std::uint64_t start = 0, end = 0, offset = 0, length = 0, index_length = 0, compressed = 0, uncompressed = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  void put(std::span<const std::byte> bytes);  // to the file, counted in the data CRC
  void flush_chunk();

  std::string path_;
  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  std::vector<std::byte> schemas_, channels_;  // their records, for the summary
  std::map<std::string, std::uint16_t> schema_ids_;
  std::uint16_t next_schema_ = 1, next_channel_ = 0;
  std::vector<std::byte> chunk_, compressed_;  // the open chunk's records
  std::vector<std::byte> pending_definitions_;  // schema and channel records the next chunk must start with
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // (time, offset)
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::vector<ChunkIndex> chunks_;
  std::map<std::uint16_t, std::uint64_t> counts_;
  std::map<std::uint16_t, std::uint32_t> sequence_;
  std::uint64_t message_count_ = 0, first_ = 0, last_ = 0;
  bool closed_ = false;
};

}  // namespace ndtloc::io
