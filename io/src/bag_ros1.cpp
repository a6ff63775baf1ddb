// ROS 1 bag v2.0 (wiki.ros.org/Bags/Format/2.0): the index at index_pos (connections, chunk infos)
// for counts and time order; a linear walk of the chunks when the bag was never indexed or was cut.
#include <algorithm>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "bag_readers.hpp"
#include "byte_reader.hpp"
#include "chunk_merge.hpp"
#include "compression.hpp"
#include "ndtloc/io/mapped_file.hpp"

namespace ndtloc::io {
namespace {

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
enum Op : std::uint8_t { kMessageData = 0x02, kBagHeader = 0x03, kIndexData = 0x04, kChunk = 0x05, kChunkInfo = 0x06, kConnection = 0x07 };

// A record's header fields ("name=value", each length-prefixed) and its data.
struct Record {
  std::uint64_t offset = 0;
  std::vector<std::pair<std::string_view, std::span<const std::byte>>> fields;
  std::span<const std::byte> data;
  std::uint64_t data_offset = 0;

  const std::span<const std::byte>* find(std::string_view name) const {
    for (const auto& [n, v] : fields)
      if (n == name) return &v;
    return nullptr;
  }
  std::span<const std::byte> field(std::string_view name, const std::string& file) const {
    const auto* v = find(name);
    if (!v) throw_at(file, offset, "record has no '" + std::string(name) + "' header field");
    return *v;
  }
  template <class T>
  T number(std::string_view name, const std::string& file) const {
    const auto v = field(name, file);
    if (v.size() != sizeof(T)) throw_at(file, offset, "header field '" + std::string(name) + "' has " + std::to_string(v.size()) + " bytes, expected " + std::to_string(sizeof(T)));
    T out;
    std::memcpy(&out, v.data(), sizeof(T));
    return out;
  }
  std::string text(std::string_view name, const std::string& file) const {
    const auto v = field(name, file);
    return {reinterpret_cast<const char*>(v.data()), v.size()};
  }
  std::uint8_t op(const std::string& file) const { return number<std::uint8_t>("op", file); }
};

void parse_fields(std::span<const std::byte> header, std::uint64_t at, const std::string& file, Record& out) {
  out.fields.clear();
  ByteReader h(header, file, at);
  while (!h.empty()) {
    const std::string_view f = h.string32("header field");
    const auto eq = f.find('=');
    if (eq == std::string_view::npos) h.fail("header field without '='");
    out.fields.emplace_back(f.substr(0, eq), std::as_bytes(std::span(f.data() + eq + 1, f.size() - eq - 1)));
  }
}

// The next record; false at the end; `cut` when the bytes end inside one.
bool next_record(ByteReader& r, Record& out, bool& cut) {
  cut = false;
  if (r.empty()) return false;
  out.offset = r.offset();
  if (r.remaining() < 4) return cut = true, false;
  const auto header_len = r.read<std::uint32_t>("record header length");
  if (r.remaining() < std::uint64_t{header_len} + 4) return cut = true, false;
  const std::uint64_t header_at = r.offset();
  const auto header = r.bytes(header_len, "record header");
  const auto data_len = r.read<std::uint32_t>("record data length");
  if (r.remaining() < data_len) return cut = true, false;
  out.data_offset = r.offset();
  out.data = r.bytes(data_len, "record data");
  parse_fields(header, header_at, r.file(), out);
  return true;
}

std::int64_t to_ns(std::uint64_t ros_time) {  // u32 seconds, then u32 nanoseconds
  return static_cast<std::int64_t>(ros_time & 0xFFFFFFFFu) * 1000000000 + static_cast<std::int64_t>(ros_time >> 32);
}

class Ros1BagReader final : public BagReader {
 public:
  explicit Ros1BagReader(const std::string& path) : file_(path), path_(path) {
    summary_.storage = "ros1";
    summary_.files = {path};
    const auto bytes = file_.bytes();
    summary_.bytes = bytes.size();
    if (bytes.size() < kMagic.size() || std::memcmp(bytes.data(), kMagic.data(), kMagic.size()) != 0)
      throw_at(path, 0, "not a ROS 1 bag v2.0 (no '#ROSBAG V2.0' line)");
    ByteReader r(bytes.subspan(kMagic.size()), path_, kMagic.size());
    Record rec;
    bool cut = false;
    if (!next_record(r, rec, cut) || rec.op(path_) != kBagHeader) throw_at(path, kMagic.size(), "no bag header record");
    const auto index_pos = rec.number<std::uint64_t>("index_pos", path_);
    const auto chunk_count = rec.number<std::uint32_t>("chunk_count", path_);
    records_begin_ = r.offset();
    if (index_pos == 0 || index_pos >= bytes.size())
      summary_.warnings.push_back(path + ": no index (index_pos " + std::to_string(index_pos) +
                                  "): the bag was not closed; read by walking the chunks");
    if (index_pos == 0 || index_pos >= bytes.size() || !read_index(index_pos, chunk_count)) linear_scan();
    wanted_.assign(summary_.topics.size(), true);
    std::vector<ChunkMerger::Pending> pending;
    for (const auto& [start, pos] : chunks_) pending.push_back({start, pos});
    merger_ = ChunkMerger(std::move(pending), [this](std::uint64_t pos, OpenChunk& c) { load(pos, c, false); });
  }

  const BagSummary& summary() const override { return summary_; }
  void set_topic_filter(const std::vector<std::string>& topics) override {
    wanted_ = wanted_topics(summary_, topics);
  }
  bool next(BagMessage& out) override { return merger_.next(out); }

 private:
  void add_connection(const Record& rec) {
    const auto conn = rec.number<std::uint32_t>("conn", path_);
    if (connections_.count(conn)) return;
    Record header;
    header.offset = rec.data_offset;
    parse_fields(rec.data, rec.data_offset, path_, header);
    const std::string topic = rec.text("topic", path_);
    const std::string type = header.text("type", path_);
    for (std::size_t i = 0; i < summary_.topics.size(); ++i)
      if (summary_.topics[i].name == topic && summary_.topics[i].type == type) {
        connections_[conn] = static_cast<std::uint32_t>(i);
        return;
      }
    BagTopic t;
    t.name = topic;
    t.type = type;
    t.encoding = MessageEncoding::Ros1;
    t.encoding_name = "ros1";
    t.md5sum = header.find("md5sum") ? header.text("md5sum", path_) : "";
    t.definition = header.find("message_definition") ? header.text("message_definition", path_) : "";
    t.definition_encoding = "ros1msg";
    connections_[conn] = static_cast<std::uint32_t>(summary_.topics.size());
    summary_.topics.push_back(std::move(t));
  }

  std::uint32_t topic_of(std::uint32_t conn, std::uint64_t offset) const {
    const auto it = connections_.find(conn);
    if (it == connections_.end()) throw_at(path_, offset, "a message on connection " + std::to_string(conn) + " that no connection record defines");
    return it->second;
  }

  // Connections and chunk infos after index_pos. False (and nothing kept) when they are not all there.
  bool read_index(std::uint64_t index_pos, std::uint32_t chunk_count) {
    const auto bytes = file_.bytes();
    ByteReader r(bytes.subspan(index_pos), path_, index_pos);
    Record rec;
    bool cut = false;
    std::vector<std::pair<std::int64_t, std::uint64_t>> chunks;
    std::map<std::uint32_t, std::uint64_t> counts;
    std::int64_t start = 0, end = 0;
    while (next_record(r, rec, cut)) {
      const auto op = rec.op(path_);
      if (op == kConnection) add_connection(rec);
      else if (op == kChunkInfo) {
        const auto pos = rec.number<std::uint64_t>("chunk_pos", path_);
        const auto t0 = to_ns(rec.number<std::uint64_t>("start_time", path_)), t1 = to_ns(rec.number<std::uint64_t>("end_time", path_));
        if (pos < records_begin_ || pos >= index_pos) throw_at(path_, rec.offset, "chunk info points outside the chunks (chunk_pos " + std::to_string(pos) + ")");
        start = chunks.empty() ? t0 : std::min(start, t0);
        end = chunks.empty() ? t1 : std::max(end, t1);
        chunks.emplace_back(t0, pos);
        ByteReader d(rec.data, path_, rec.data_offset);
        while (!d.empty()) {
          const auto conn = d.read<std::uint32_t>("chunk info connection");
          counts[conn] += d.read<std::uint32_t>("chunk info count");
        }
      }
    }
    if (cut || chunks.size() != chunk_count) {
      summary_.warnings.push_back(path_ + ": the index at byte " + std::to_string(index_pos) + " is incomplete; read by walking the chunks");
      summary_.topics.clear();
      connections_.clear();
      return false;
    }
    for (const auto& [conn, n] : counts) {
      summary_.topics[topic_of(conn, index_pos)].count += n;
      summary_.messages += n;
    }
    summary_.start_ns = start;
    summary_.end_ns = end;
    std::stable_sort(chunks.begin(), chunks.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    chunks_ = std::move(chunks);
    return true;
  }

  void linear_scan() {
    const auto bytes = file_.bytes();
    ByteReader r(bytes.subspan(records_begin_), path_, records_begin_);
    Record rec;
    bool cut = false, first = true;
    OpenChunk c;
    while (next_record(r, rec, cut)) {
      const auto op = rec.op(path_);
      if (op == kConnection) add_connection(rec);
      if (op != kChunk) continue;
      c.messages.clear();
      load(rec.offset, c, true);
      std::int64_t start = std::numeric_limits<std::int64_t>::max();
      for (const ChunkMessage& m : c.messages) {
        ++summary_.topics[m.topic].count;
        ++summary_.messages;
        summary_.start_ns = first ? m.log_time : std::min(summary_.start_ns, m.log_time);
        summary_.end_ns = first ? m.log_time : std::max(summary_.end_ns, m.log_time);
        start = std::min(start, m.log_time);
        first = false;
      }
      if (!c.messages.empty()) chunks_.emplace_back(start, rec.offset);
    }
    if (cut)
      summary_.warnings.push_back(path_ + ": cut off at byte " + std::to_string(r.offset()) +
                                  " inside a record; read up to the last complete chunk (" + std::to_string(summary_.messages) + " messages)");
    std::stable_sort(chunks_.begin(), chunks_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  }

  // The chunk record at `pos`: decompressed, its messages listed (and its connections registered
  // during a linear walk).
  void load(std::uint64_t pos, OpenChunk& out, bool register_connections) {
    const auto bytes = file_.bytes();
    ByteReader r(bytes.subspan(pos), path_, pos);
    Record rec;
    bool cut = false;
    if (!next_record(r, rec, cut) || rec.op(path_) != kChunk) throw_at(path_, pos, "no chunk record here");
    const std::string compression = rec.text("compression", path_);
    const auto size = rec.number<std::uint32_t>("size", path_);
    std::span<const std::byte> records;
    try {
      if (compression == "none") {
        records = rec.data;
        if (size != rec.data.size()) throw std::runtime_error("size " + std::to_string(size) + " is not the data's length " + std::to_string(rec.data.size()));
      } else {
        if (size > kMaxChunkBytes) throw std::runtime_error("size " + std::to_string(size) + " is implausible (over 1 GiB)");
        if (compression == "bz2") decompress_bz2(rec.data, size, out.storage);
        else if (compression == "lz4") decompress_lz4_frame(rec.data, size, out.storage);
        else throw std::runtime_error("unknown compression '" + compression + "'");
        records = out.storage;
      }
    } catch (const std::runtime_error& e) {
      throw_at(path_, rec.data_offset, std::string("chunk: ") + e.what());
    }
    const std::string where = path_ + " (chunk at byte " + std::to_string(pos) + ", uncompressed offset)";
    ByteReader c(records, where, compression == "none" ? rec.data_offset : 0);
    Record inner;
    while (next_record(c, inner, cut)) {
      const auto op = inner.op(where);
      if (op == kConnection && register_connections) add_connection(inner);
      else if (op == kMessageData) {
        ChunkMessage m;
        m.log_time = m.publish_time = to_ns(inner.number<std::uint64_t>("time", where));
        m.topic = topic_of(inner.number<std::uint32_t>("conn", where), inner.offset);
        m.data = inner.data;
        if (register_connections || wanted_[m.topic]) out.messages.push_back(m);
      }
    }
    if (cut) c.fail("a record runs past the end of the chunk");
  }

  MappedFile file_;
  std::string path_;
  std::uint64_t records_begin_ = 0;
  BagSummary summary_;
  std::map<std::uint32_t, std::uint32_t> connections_;
  std::vector<std::pair<std::int64_t, std::uint64_t>> chunks_;  // (start time, chunk_pos)
  std::vector<bool> wanted_;
  ChunkMerger merger_;
};

}  // namespace

std::unique_ptr<BagReader> open_ros1_bag(const std::string& path) { return std::make_unique<Ros1BagReader>(path); }

}  // namespace ndtloc::io
