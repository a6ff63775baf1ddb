// MCAP reading (mcap.dev/spec): the summary section when there is one (chunk indexes for time order,
// statistics for counts), a linear scan of the records when there is none or the file was cut off.
#include <algorithm>
#include <map>
#include <string>
#include <unordered_map>

#include "bag_readers.hpp"
#include "byte_reader.hpp"
#include "chunk_merge.hpp"
#include "compression.hpp"
#include "mcap_format.hpp"
#include "ndtloc/io/mapped_file.hpp"

namespace ndtloc::io {
namespace {

using namespace mcap;

struct Record {
  std::uint8_t op;
  std::uint64_t offset;  // of the opcode, in the bytes being walked
  std::span<const std::byte> content;
};

// The next record; false at the end. A record longer than what is left is a cut: `cut` is set.
bool next_record(ByteReader& r, Record& out, bool& cut) {
  cut = false;
  if (r.empty()) return false;
  if (r.remaining() < kRecordPrefix) {
    cut = true;
    return false;
  }
  out.offset = r.offset();
  out.op = r.read<std::uint8_t>("record opcode");
  const auto length = r.read<std::uint64_t>("record length");
  if (length > r.remaining()) {
    cut = true;
    return false;
  }
  out.content = r.bytes(length, "record");
  return true;
}

MessageEncoding encoding_of(std::string_view name) {
  if (name == "cdr") return MessageEncoding::Cdr;
  if (name == "ros1") return MessageEncoding::Ros1;
  return MessageEncoding::Other;
}

class McapReader final : public BagReader {
 public:
  explicit McapReader(const std::string& path) : file_(path), path_(path) {
    summary_.storage = "mcap";
    summary_.files = {path};
    const auto bytes = file_.bytes();
    summary_.bytes = bytes.size();
    if (bytes.size() < kMagic.size() || std::memcmp(bytes.data(), kMagic.data(), kMagic.size()) != 0)
      throw_at(path, 0, "not an MCAP file (no magic bytes)");
    ByteReader r(bytes.subspan(kMagic.size()), path_, kMagic.size());
    Record header;
    bool cut = false;
    if (!next_record(r, header, cut) || header.op != kHeader) throw_at(path, kMagic.size(), "no Header record after the magic");
    {
      ByteReader h(header.content, path_, header.offset + kRecordPrefix);
      profile_ = std::string(h.string32("Header profile"));
    }
    data_begin_ = r.offset();
    if (!read_summary()) linear_scan();
    std::vector<ChunkMerger::Pending> pending;
    for (std::size_t i = 0; i < chunks_.size(); ++i) pending.push_back({chunks_[i].start_time, i});
    merger_ = ChunkMerger(std::move(pending), [this](std::uint64_t id, OpenChunk& c) { load(chunks_[id], c); });
    wanted_.assign(summary_.topics.size(), true);
  }

  const BagSummary& summary() const override { return summary_; }

  void set_topic_filter(const std::vector<std::string>& topics) override {
    wanted_ = wanted_topics(summary_, topics);
  }

  bool next(BagMessage& out) override { return merger_.next(out); }

 private:
  // Where messages are: a chunk record, or a run of top-level records (an unchunked file).
  struct Span {
    std::uint64_t begin, end;  // the chunk record's content, or the run's records
    bool chunk;
    std::int64_t start_time;
  };

  std::uint32_t topic_of(std::uint16_t channel, std::uint64_t offset) const {
    const auto it = channels_.find(channel);
    if (it == channels_.end()) throw_at(path_, offset, "a Message on channel " + std::to_string(channel) + " that no Channel record defines");
    return it->second;
  }

  void add_schema(const Record& rec) {
    ByteReader r(rec.content, path_, rec.offset + kRecordPrefix);
    const auto id = r.read<std::uint16_t>("Schema id");
    Schema s;
    s.name = std::string(r.string32("Schema name"));
    s.encoding = std::string(r.string32("Schema encoding"));
    s.data = std::string(r.string32("Schema data"));
    if (id != 0) schemas_[id] = std::move(s);
  }

  void add_channel(const Record& rec) {
    ByteReader r(rec.content, path_, rec.offset + kRecordPrefix);
    const auto id = r.read<std::uint16_t>("Channel id");
    const auto schema_id = r.read<std::uint16_t>("Channel schema_id");
    if (channels_.count(id)) return;  // a copy (summary, or a later chunk)
    BagTopic t;
    t.name = std::string(r.string32("Channel topic"));
    t.encoding_name = std::string(r.string32("Channel message_encoding"));
    t.encoding = encoding_of(t.encoding_name);
    ByteReader meta(r.bytes(r.read<std::uint32_t>("Channel metadata length"), "Channel metadata"), path_, r.offset());
    while (!meta.empty()) {
      const std::string_view key = meta.string32("Channel metadata key"), value = meta.string32("Channel metadata value");
      if (key == "offered_qos_profiles") t.offered_qos = std::string(value);
    }
    if (const auto s = schemas_.find(schema_id); s != schemas_.end()) {
      t.type = s->second.name;
      t.definition = s->second.data;
      t.definition_encoding = s->second.encoding;
    } else if (schema_id != 0) {
      throw_at(path_, rec.offset, "Channel " + std::to_string(id) + " refers to schema " + std::to_string(schema_id) + ", not defined before it");
    }
    channels_[id] = static_cast<std::uint32_t>(summary_.topics.size());
    summary_.topics.push_back(std::move(t));
  }

  // The summary section, if the footer points to a sound one with what time-ordered reading needs.
  bool read_summary() {
    const auto bytes = file_.bytes();
    const std::size_t n = bytes.size();
    if (n < kMagic.size() * 2 + kFooterRecord) return false;
    if (std::memcmp(bytes.data() + n - kMagic.size(), kMagic.data(), kMagic.size()) != 0) return false;
    const std::uint64_t footer_at = n - kMagic.size() - kFooterRecord;
    ByteReader f(bytes.subspan(footer_at, kFooterRecord), path_, footer_at);
    if (f.read<std::uint8_t>("Footer opcode") != kFooter || f.read<std::uint64_t>("Footer length") != kFooterContent) return false;
    has_footer_ = true;
    const auto summary_start = f.read<std::uint64_t>("Footer summary_start");
    f.read<std::uint64_t>("Footer summary_offset_start");
    const auto summary_crc = f.read<std::uint32_t>("Footer summary_crc");
    if (summary_start == 0) return false;
    if (summary_start < data_begin_ || summary_start > footer_at)
      throw_at(path_, footer_at, "Footer summary_start " + std::to_string(summary_start) + " is outside the file");
    if (summary_crc != 0) {
      const std::uint32_t crc = crc32(bytes.subspan(summary_start, footer_at + kRecordPrefix + 16 - summary_start));
      if (crc != summary_crc) throw_at(path_, footer_at, "summary CRC mismatch (the file is corrupt)");
    }
    ByteReader r(bytes.subspan(summary_start, footer_at - summary_start), path_, summary_start);
    Record rec;
    bool cut = false, have_stats = false;
    std::map<std::uint16_t, std::uint64_t> counts;
    std::vector<Span> indexed;
    while (next_record(r, rec, cut)) {
      ByteReader c(rec.content, path_, rec.offset + kRecordPrefix);
      switch (rec.op) {
        case kSchema: add_schema(rec); break;
        case kChannel: add_channel(rec); break;
        case kChunkIndex: {
          const auto start = c.read<std::uint64_t>("ChunkIndex message_start_time");
          c.read<std::uint64_t>("ChunkIndex message_end_time");
          const auto offset = c.read<std::uint64_t>("ChunkIndex chunk_start_offset");
          const auto length = c.read<std::uint64_t>("ChunkIndex chunk_length");
          // Written so that no sum can wrap around, whatever a corrupt index holds.
          if (offset < data_begin_ || offset > summary_start || length < kRecordPrefix || length > summary_start - offset)
            throw_at(path_, rec.offset, "ChunkIndex points outside the data section");
          indexed.push_back({offset + kRecordPrefix, offset + length, true, static_cast<std::int64_t>(start)});
          break;
        }
        case kStatistics: {
          have_stats = true;
          summary_.messages = c.read<std::uint64_t>("Statistics message_count");
          c.skip(2 + 4 + 4 + 4 + 4, "Statistics counts");
          summary_.start_ns = static_cast<std::int64_t>(c.read<std::uint64_t>("Statistics message_start_time"));
          summary_.end_ns = static_cast<std::int64_t>(c.read<std::uint64_t>("Statistics message_end_time"));
          ByteReader m(c.bytes(c.read<std::uint32_t>("Statistics channel_message_counts length"), "Statistics channel_message_counts"), path_, c.offset());
          while (!m.empty()) {
            const auto ch = m.read<std::uint16_t>("channel id");
            counts[ch] = m.read<std::uint64_t>("channel message count");
          }
          break;
        }
        default: break;
      }
    }
    if (cut) throw_at(path_, r.offset(), "the summary section ends inside a record");
    std::uint64_t counted = 0;
    for (const auto& [ch, count] : counts) {
      const auto it = channels_.find(ch);
      if (it == channels_.end()) throw_at(path_, summary_start, "Statistics count for channel " + std::to_string(ch) + " that the summary does not define");
      summary_.topics[it->second].count = count;
      counted += count;
    }
    // Without statistics (or with messages outside chunks, which no index covers) the records are walked.
    if (!have_stats || (summary_.messages > 0 && indexed.empty()) || counted != summary_.messages) {
      for (auto& t : summary_.topics) t.count = 0;
      summary_.messages = 0;
      return false;
    }
    std::stable_sort(indexed.begin(), indexed.end(), [](const Span& a, const Span& b) { return a.start_time < b.start_time; });
    chunks_ = std::move(indexed);
    return true;
  }

  // Every record from the header on: schemas, channels, chunks and runs of top-level messages, and the
  // counts, up to a DataEnd, the footer or the last complete record of a cut file.
  void linear_scan() {
    const auto bytes = file_.bytes();
    ByteReader r(bytes.subspan(data_begin_), path_, data_begin_);
    Record rec;
    bool cut = false;
    std::uint64_t run_begin = 0, run_end = 0;
    std::int64_t run_start = 0;
    bool in_run = false;
    const auto close_run = [&] {
      if (in_run) chunks_.push_back({run_begin, run_end, false, run_start});
      in_run = false;
    };
    bool first = true;
    const auto count = [&](std::uint32_t topic, std::int64_t t) {
      ++summary_.topics[topic].count;
      ++summary_.messages;
      summary_.start_ns = first ? t : std::min(summary_.start_ns, t);
      summary_.end_ns = first ? t : std::max(summary_.end_ns, t);
      first = false;
    };
    bool ended = false;
    while (!ended && next_record(r, rec, cut)) {
      switch (rec.op) {
        case kSchema: add_schema(rec); break;
        case kChannel: add_channel(rec); break;
        case kMessage: {
          ByteReader m(rec.content, path_, rec.offset + kRecordPrefix);
          const auto topic = topic_of(m.read<std::uint16_t>("Message channel_id"), rec.offset);
          m.skip(4, "Message sequence");
          const auto t = static_cast<std::int64_t>(m.read<std::uint64_t>("Message log_time"));
          count(topic, t);
          if (!in_run) {
            in_run = true;
            run_begin = rec.offset;
            run_start = t;
          }
          run_start = std::min(run_start, t);
          run_end = rec.offset + kRecordPrefix + rec.content.size();
          break;
        }
        case kChunk: {
          close_run();
          const Span chunk{rec.offset + kRecordPrefix, rec.offset + kRecordPrefix + rec.content.size(), true, 0};
          OpenChunk c;
          load(chunk, c, /*register_channels=*/true, /*filter=*/false);
          std::int64_t start = std::numeric_limits<std::int64_t>::max();
          for (const ChunkMessage& m : c.messages) {
            count(m.topic, m.log_time);
            start = std::min(start, m.log_time);
          }
          if (!c.messages.empty()) chunks_.push_back({chunk.begin, chunk.end, true, start});
          break;
        }
        case kDataEnd:
        case kFooter: ended = true; break;
        default: break;  // message indexes, attachments, metadata: not needed to read messages
      }
    }
    close_run();
    if (cut)
      summary_.warnings.push_back(path_ + ": cut off at byte " + std::to_string(r.offset()) +
                                  " inside a record; read up to the last complete record (" +
                                  std::to_string(summary_.messages) + " messages)");
    else if (!ended || !has_footer_)
      summary_.warnings.push_back(path_ + ": ends at byte " + std::to_string(bytes.size()) +
                                  " without a footer: the recording was not closed; read by a linear scan (" +
                                  std::to_string(summary_.messages) + " messages)");
    std::stable_sort(chunks_.begin(), chunks_.end(), [](const Span& a, const Span& b) { return a.start_time < b.start_time; });
  }

  void load(const Span& s, OpenChunk& out) { load(s, out, false, true); }

  void load(const Span& s, OpenChunk& out, bool register_channels, bool filter) {
    const auto bytes = file_.bytes();
    std::span<const std::byte> records;
    std::uint64_t base = s.begin;
    std::string where = path_;
    if (s.chunk) {
      ByteReader c(bytes.subspan(s.begin, s.end - s.begin), path_, s.begin);
      c.skip(16, "Chunk message times");
      const auto size = c.read<std::uint64_t>("Chunk uncompressed_size");
      const auto crc = c.read<std::uint32_t>("Chunk uncompressed_crc");
      const std::string compression(c.string32("Chunk compression"));
      const auto n = c.read<std::uint64_t>("Chunk records length");
      const std::uint64_t at = c.offset();
      const auto compressed = c.bytes(n, "Chunk records");
      try {
        if (compression.empty()) {
          records = compressed;
          if (size != n) throw std::runtime_error("uncompressed_size " + std::to_string(size) + " is not the records' length " + std::to_string(n));
        } else {
          if (size > kMaxChunkBytes) throw std::runtime_error("uncompressed_size " + std::to_string(size) + " is implausible (over 1 GiB)");
          if (compression == "zstd") decompress_zstd(compressed, size, out.storage);
          else if (compression == "lz4") decompress_lz4_frame(compressed, size, out.storage);
          else throw std::runtime_error("unknown compression '" + compression + "'");
          records = out.storage;
        }
      } catch (const std::runtime_error& e) {
        throw_at(path_, at, std::string("Chunk: ") + e.what());
      }
      if (crc != 0 && crc32(records) != crc) throw_at(path_, at, "Chunk CRC mismatch (the chunk is corrupt)");
      base = 0;
      where = path_ + " (chunk at byte " + std::to_string(s.begin - kRecordPrefix) + ", records offset)";
    } else {
      records = bytes.subspan(s.begin, s.end - s.begin);
    }
    ByteReader r(records, where, base);
    Record rec;
    bool cut = false;
    while (next_record(r, rec, cut)) {
      if (rec.op == kSchema && register_channels) add_schema(rec);
      else if (rec.op == kChannel && register_channels) add_channel(rec);
      else if (rec.op == kMessage) {
        ByteReader m(rec.content, where, rec.offset + kRecordPrefix);
        const auto channel = m.read<std::uint16_t>("Message channel_id");
        m.skip(4, "Message sequence");
        ChunkMessage cm;
        cm.log_time = static_cast<std::int64_t>(m.read<std::uint64_t>("Message log_time"));
        cm.publish_time = static_cast<std::int64_t>(m.read<std::uint64_t>("Message publish_time"));
        cm.topic = topic_of(channel, rec.offset);
        cm.data = m.bytes(m.remaining(), "Message data");
        if (!filter || wanted_[cm.topic]) out.messages.push_back(cm);
      }
    }
    if (cut) r.fail("a record runs past the end of the chunk");
  }

  struct Schema {
    std::string name, encoding, data;
  };
  MappedFile file_;
  std::string path_, profile_;
  std::uint64_t data_begin_ = 0;
  bool has_footer_ = false;
  BagSummary summary_;
  std::map<std::uint16_t, Schema> schemas_;
  std::unordered_map<std::uint16_t, std::uint32_t> channels_;
  std::vector<Span> chunks_;
  std::vector<bool> wanted_;
  ChunkMerger merger_;
};

}  // namespace

std::unique_ptr<BagReader> open_mcap(const std::string& path) { return std::make_unique<McapReader>(path); }

}  // namespace ndtloc::io
